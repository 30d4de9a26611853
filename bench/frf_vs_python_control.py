#!/usr/bin/env python3
"""Time python-control's frequency_response against cushionopt on the same machine, in the same run.

The model (catalog/weerapong2021.toml) is read with tomllib and assembled here, independently of the
Rust code: every link adds its 2x2 element to C and K; a link to `ground` adds to the diagonal and to
the ground-input vectors k_g, c_g (force on the masses = k_g*y0 + c_g*dy0/dt).

State space with the ground displacement y0 as input. The input also enters through c_g*dy0/dt, so
the velocity state is shifted, z = dy/dt - M^-1 c_g y0, which removes the derivative of the input:

    d/dt [y]   [    0        I   ] [y]   [          M^-1 c_g           ]
         [z] = [ -M^-1 K  -M^-1 C] [z] + [ M^-1 k_g - M^-1 C M^-1 c_g ] y0,     head = y[head], D = 0.

This is checked against a direct solve of (-w^2 M + jw C + K) Y = k_g + jw c_g before any timing.

Usage (after `bash bench/setup.sh`):
    env -u OPENBLAS_CORETYPE -u OPENBLAS_L2_SIZE bench/.venv/bin/python bench/frf_vs_python_control.py
Options: --points N (default 100000), --py-repeats (3), --rust-repeats (5), --build (rebuild first),
--no-build. With slycot installed (bench/setup.sh --with-slycot) python-control is timed with and without it.
"""

import argparse
import csv
import os
import platform
import shutil
import subprocess
import sys
import tempfile
import time
import tomllib
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parent.parent
MODEL_FILE = ROOT / "catalog" / "weerapong2021.toml"
BINARY = ROOT / "target" / "release" / "cushionopt"
FMIN_HZ, FMAX_HZ = 0.1, 100.0
OUTPUT_DOF = "head"
AGREEMENT_LIMIT = 1e-9


def assemble(path):
    """M, C, K, k_g, c_g and the DOF ids, from the model description file."""
    with open(path, "rb") as f:
        doc = tomllib.load(f)
    ids = [m["id"] for m in doc["mass"]]
    index = {dof: i for i, dof in enumerate(ids)}
    n = len(ids)
    M = np.diag([float(m["mass_kg"]) for m in doc["mass"]])
    C = np.zeros((n, n))
    K = np.zeros((n, n))
    kg = np.zeros(n)
    cg = np.zeros(n)
    for link in doc["link"]:
        k = float(link["stiffness_n_per_m"])
        c = float(link["damping_n_s_per_m"])
        ends = [link["from"], link["to"]]
        if "ground" in ends:
            other = ends[1] if ends[0] == "ground" else ends[0]
            i = index[other]
            K[i, i] += k
            C[i, i] += c
            kg[i] += k
            cg[i] += c
        else:
            i, j = index[ends[0]], index[ends[1]]
            for mat, v in ((K, k), (C, c)):
                mat[i, i] += v
                mat[j, j] += v
                mat[i, j] -= v
                mat[j, i] -= v
    return doc, ids, M, C, K, kg, cg


def state_space_matrices(M, C, K, kg, cg, out_index):
    n = M.shape[0]
    Minv = np.linalg.inv(M)
    A = np.block([[np.zeros((n, n)), np.eye(n)], [-Minv @ K, -Minv @ C]])
    b1 = Minv @ cg
    b2 = Minv @ kg - Minv @ C @ b1
    B = np.concatenate([b1, b2]).reshape(2 * n, 1)
    Cout = np.zeros((1, 2 * n))
    Cout[0, out_index] = 1.0
    D = np.zeros((1, 1))
    return A, B, Cout, D


def direct_response(M, C, K, kg, cg, out_index, omega):
    """Head displacement per unit ground displacement from (-w^2 M + jw C + K) Y = k_g + jw c_g."""
    Z = -omega[:, None, None] ** 2 * M + 1j * omega[:, None, None] * C + K
    rhs = (kg + 1j * omega[:, None] * cg)[:, :, None]
    return np.linalg.solve(Z, rhs)[:, out_index, 0]


def best_of(repeats, fn):
    times = []
    result = None
    for _ in range(repeats):
        t0 = time.perf_counter()
        result = fn()
        times.append(time.perf_counter() - t0)
    return min(times), times, result


def blas_report():
    try:
        from threadpoolctl import threadpool_info
    except ImportError:
        return "threadpoolctl not installed: BLAS kernel unknown"
    parts = []
    for lib in threadpool_info():
        if lib.get("user_api") != "blas":
            continue
        parts.append(
            f"{lib.get('internal_api')} {lib.get('version')} "
            f"(kernel {lib.get('architecture')}, {lib.get('num_threads')} threads)"
        )
    return "; ".join(parts) if parts else "no BLAS library reported by threadpoolctl"


def slycot_report():
    try:
        import slycot  # noqa: F401
    except ImportError:
        return False, ("absent: StateSpace frequency_response is a Python loop of numpy.linalg.solve "
                       "(bash bench/setup.sh --with-slycot adds it)")
    return True, (f"present ({getattr(slycot, '__version__', '?')}): StateSpace frequency_response uses "
                  f"TB05AD (Laub's method, one Hessenberg reduction, then one call per frequency); "
                  f"the fallback without it is timed too")


def read_cushionopt_csv(path):
    with open(path, newline="") as f:
        reader = csv.reader(f)
        header = next(reader)
        rows = np.array([[float(x) for x in row] for row in reader])
    col = {name: i for i, name in enumerate(header)}
    missing = {"frequency_hz", f"{OUTPUT_DOF}_magnitude", f"{OUTPUT_DOF}_phase_deg"} - col.keys()
    if missing:
        sys.exit(f"cushionopt CSV lacks columns {sorted(missing)}; header was {header}")
    return (
        rows[:, col["frequency_hz"]],
        rows[:, col[f"{OUTPUT_DOF}_magnitude"]],
        rows[:, col[f"{OUTPUT_DOF}_phase_deg"]],
    )


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--points", type=int, default=100_000)
    ap.add_argument("--py-repeats", type=int, default=3)
    ap.add_argument("--rust-repeats", type=int, default=5)
    ap.add_argument("--no-build", action="store_true", help="fail instead of building a missing binary")
    ap.add_argument("--build", action="store_true",
                    help="run `cargo build --release` even if the binary exists (recommended: a stale binary "
                         "times old code)")
    args = ap.parse_args()

    import control
    import scipy

    for var in ("OPENBLAS_CORETYPE", "OPENBLAS_L2_SIZE"):
        if var in os.environ:
            print(f"note: {var}={os.environ[var]} is set; numpy timings may be slowed by it "
                  f"(run with env -u OPENBLAS_CORETYPE -u OPENBLAS_L2_SIZE)", file=sys.stderr)

    has_slycot, slycot_text = slycot_report()
    cpu = "unknown"
    try:
        for line in Path("/proc/cpuinfo").read_text().splitlines():
            if line.startswith("model name"):
                cpu = line.split(":", 1)[1].strip()
                break
    except OSError:
        pass

    print("== Environment")
    print(f"machine        : {cpu}, {os.cpu_count()} logical CPUs, {platform.platform()}")
    print(f"python         : {platform.python_version()}")
    print(f"python-control : {control.__version__}   numpy {np.__version__}   scipy {scipy.__version__}")
    print(f"slycot         : {slycot_text}")
    print(f"BLAS           : {blas_report()}")
    print(f"load average   : {' '.join(f'{x:.2f}' for x in os.getloadavg())}")
    print(f"OPENBLAS_CORETYPE={os.environ.get('OPENBLAS_CORETYPE', '(unset)')} "
          f"OPENBLAS_L2_SIZE={os.environ.get('OPENBLAS_L2_SIZE', '(unset)')}")

    # --- Model, assembled here from the TOML file.
    doc, ids, M, C, K, kg, cg = assemble(MODEL_FILE)
    out_index = ids.index(OUTPUT_DOF)
    cushion = next(l for l in doc["link"] if l["id"] == doc["model"]["cushion_link"])
    print(f"\n== Model {doc['model']['id']}: {len(ids)} DOF, cushion link k2={cushion['stiffness_n_per_m']:g} N/m, "
          f"c2={cushion['damping_n_s_per_m']:g} N*s/m (vector-vicair), ground -> {OUTPUT_DOF}")
    assert np.allclose(C, C.T) and np.allclose(K, K.T)

    A, B, Cout, D = state_space_matrices(M, C, K, kg, cg, out_index)
    sys_ss = control.ss(A, B, Cout, D)

    # --- Check the state-space form against the direct solve before timing anything.
    w_check = 2 * np.pi * np.array([0.1, 1.0, 2.0, 5.0, 10.0, 31.6, 100.0])
    h_direct = direct_response(M, C, K, kg, cg, out_index, w_check)
    h_ss = np.array([complex(sys_ss(1j * w)) for w in w_check])
    check = np.max(np.abs(h_ss - h_direct) / np.abs(h_direct))
    print(f"state space vs direct numpy solve at {len(w_check)} frequencies: max relative difference {check:.2e}")
    if not check < 1e-10:
        sys.exit("state-space realisation disagrees with the direct solve: not timing a wrong model")

    # --- python-control. With slycot installed, StateSpace evaluation uses TB05AD; python-control
    # falls back to a Python loop of numpy.linalg.solve when `from slycot import tb05ad` fails, so
    # both are timed in this run (sys.modules['slycot'] = None makes that import fail).
    f_hz = np.logspace(np.log10(FMIN_HZ), np.log10(FMAX_HZ), args.points)
    omega = 2 * np.pi * f_hz
    py = {}
    variants = (["slycot"] if has_slycot else []) + ["numpy-loop"]
    for variant in variants:
        saved = sys.modules.get("slycot")
        if variant == "numpy-loop":
            sys.modules["slycot"] = None
        try:
            t, t_all, resp = best_of(args.py_repeats, lambda: control.frequency_response(sys_ss, omega))
        finally:
            if saved is not None:
                sys.modules["slycot"] = saved
            elif variant == "numpy-loop":
                del sys.modules["slycot"]
        how = ("TB05AD via slycot" if variant == "slycot"
               else "no slycot: Python loop of numpy.linalg.solve")
        print(f"\n== python-control frequency_response ({how}): {args.points} log-spaced points, "
              f"{FMIN_HZ}-{FMAX_HZ} Hz, best of {args.py_repeats}")
        print(f"runs (s)       : {', '.join(f'{x:.3f}' for x in t_all)}")
        print(f"best           : {t:.3f} s  ({t / args.points * 1e6:.2f} us per frequency)")
        py[variant] = dict(time=t, mag=np.abs(np.asarray(resp.complex).reshape(-1)))
    ref = variants[0]
    mag_py = py[ref]["mag"]
    if len(py) == 2:
        d = np.max(np.abs(py["slycot"]["mag"] - py["numpy-loop"]["mag"]) / py["numpy-loop"]["mag"])
        print(f"slycot vs numpy loop: max relative difference of |H| {d:.1e}")

    # Context only (not the comparison asked for): the same response as one batched numpy solve.
    t_np, _, h_np = best_of(args.py_repeats, lambda: direct_response(M, C, K, kg, cg, out_index, omega))
    np_vs_py = np.max(np.abs(np.abs(h_np) - mag_py) / mag_py)
    print(f"context        : one batched numpy.linalg.solve over all points takes {t_np:.3f} s "
          f"(max rel. diff. of magnitude vs python-control {np_vs_py:.1e})")

    # Context only: python-control's time above covers no output; writing the same four columns
    # as CSV (shortest round-trip floats, as cushionopt does) from Python costs this much on top.
    ph_deg = np.degrees(np.unwrap(np.angle(np.asarray(resp.complex).reshape(-1))))
    amp = mag_py * float(doc["model"]["ground_amplitude_m"])

    def write_py_csv():
        with open(os.devnull, "w") as out:
            out.write("frequency_hz,head_magnitude,head_phase_deg,head_amplitude_m\n")
            out.write("".join(f"{a!r},{b!r},{c!r},{d!r}\n" for a, b, c, d in
                              zip(f_hz.tolist(), mag_py.tolist(), ph_deg.tolist(), amp.tolist())))

    t_pycsv, _, _ = best_of(args.py_repeats, write_py_csv)
    print(f"context        : writing the same CSV from Python (repr floats) adds {t_pycsv:.3f} s")

    # --- cushionopt, as a whole process.
    if args.build or not BINARY.exists():
        if args.no_build:
            sys.exit(f"{BINARY} is missing; run `cargo build --release`")
        print(f"\ncargo build --release ({'asked for' if args.build else 'binary missing'})", flush=True)
        subprocess.run(["cargo", "build", "--release"], cwd=ROOT, check=True)
    built = BINARY.stat().st_mtime
    newer = sorted(str(p.relative_to(ROOT)) for p in (ROOT / "src").rglob("*.rs") if p.stat().st_mtime > built)
    print(f"\nbinary         : {BINARY.relative_to(ROOT)}, built "
          f"{time.strftime('%Y-%m-%d %H:%M:%S', time.localtime(built))}")
    if newer:
        print(f"WARNING: {len(newer)} source file(s) are newer than the binary ({', '.join(newer[:5])}"
              f"{', ...' if len(newer) > 5 else ''}): the timings are of older code; rerun with --build")

    results = {}
    csv_bytes = {}
    tmpdir = Path(tempfile.mkdtemp(prefix="cushionopt-bench-"))
    try:
        for method in ("modal", "direct"):
            out_csv = tmpdir / f"frf-{method}.csv"
            cmd = [str(BINARY), "frf", "--fmin", str(FMIN_HZ), "--fmax", str(FMAX_HZ),
                   "--points", str(args.points), "--spacing", "log", "--format", "csv",
                   "--method", method]

            def run():
                with open(out_csv, "wb") as out:
                    subprocess.run(cmd, stdout=out, check=True, cwd=ROOT)

            t_rs, t_rs_all, _ = best_of(args.rust_repeats, run)
            f_rs, mag_rs, _phase = read_cushionopt_csv(out_csv)
            if len(f_rs) != args.points:
                sys.exit(f"cushionopt --method {method} wrote {len(f_rs)} rows, expected {args.points}")
            freq_diff = np.max(np.abs(f_rs - f_hz) / f_hz)
            agree = np.max(np.abs(mag_rs - mag_py) / mag_py)
            where = f_hz[np.argmax(np.abs(mag_rs - mag_py) / mag_py)]
            csv_bytes[method] = out_csv.read_bytes()
            results[method] = dict(time=t_rs, runs=t_rs_all, agree=agree, where=where,
                                   freq_diff=freq_diff, size=out_csv.stat().st_size)
            print(f"\n== cushionopt --method {method}: whole process incl. start and CSV writing, "
                  f"best of {args.rust_repeats}")
            print(f"command        : {' '.join(cmd[1:])} > FILE")
            print(f"runs (s)       : {', '.join(f'{t:.4f}' for t in t_rs_all)}")
            print(f"best           : {t_rs:.4f} s  (CSV {out_csv.stat().st_size / 1e6:.1f} MB)")
            print(f"frequencies    : max relative difference from numpy.logspace {freq_diff:.1e}")
            print(f"agreement      : max relative difference of |H| vs python-control {agree:.2e} "
                  f"(at {where:.4g} Hz)")
            if not agree <= AGREEMENT_LIMIT:
                print(f"!!!!! DISAGREEMENT: cushionopt --method {method} differs from python-control by "
                      f"{agree:.2e} > {AGREEMENT_LIMIT:g} !!!!!")
    finally:
        shutil.rmtree(tmpdir, ignore_errors=True)
    # Context: the same run with JSON output (serde_json formats floats with ryu).
    json_cmd = [str(BINARY), "frf", "--fmin", str(FMIN_HZ), "--fmax", str(FMAX_HZ), "--points", str(args.points),
                "--spacing", "log", "--format", "json", "--method", "modal"]
    t_json, _, _ = best_of(args.rust_repeats, lambda: subprocess.run(
        json_cmd, stdout=subprocess.DEVNULL, check=True, cwd=ROOT))
    print(f"\ncontext        : `frf ... --method modal --format json` > /dev/null takes {t_json:.4f} s "
          f"(best of {args.rust_repeats})")
    # Where the process's time goes, roughly: a run of 2 points is start-up, parsing and model set-up.
    t_start, _, _ = best_of(args.rust_repeats, lambda: subprocess.run(
        [str(BINARY), "frf", "--points", "2", "--format", "csv"], stdout=subprocess.DEVNULL, check=True, cwd=ROOT))
    print(f"process floor  : `frf --points 2 --format csv` takes {t_start * 1e3:.1f} ms (best of {args.rust_repeats})")
    if csv_bytes.get("modal") == csv_bytes.get("direct"):
        print("\nNOTE: the modal and direct CSVs are byte-identical: the modal path most likely fell back "
              "to the direct solve (its self-check failed), so `modal` timed the direct method")

    # --- Summary.
    print(f"\n== Summary, {args.points} points (target: cushionopt at least 100x faster than python-control)")
    print(f"load average at the end: {' '.join(f'{x:.2f}' for x in os.getloadavg())} "
          f"(on {os.cpu_count()} CPUs; other work on the machine slows both sides)")
    names = {"slycot": "python-control, slycot TB05AD", "numpy-loop": "python-control, no slycot"}
    short = {"slycot": "vs slycot", "numpy-loop": "vs no slycot"}
    print(f"{'':36}{'time (s)':>10}" + "".join(f"{short[v]:>15}" for v in variants) + f"{'max rel |H| diff':>18}")
    for v in variants:
        print(f"{names[v]:36}{py[v]['time']:>10.4f}")
    ok = True
    verdicts = []
    for method, r in results.items():
        ratios = [py[v]["time"] / r["time"] for v in variants]
        ok &= r["agree"] <= AGREEMENT_LIMIT
        label = f"cushionopt --method {method}"
        print(f"{label:36}{r['time']:>10.4f}" + "".join(f"{x:>14.1f}x" for x in ratios)
              + f"{r['agree']:>18.2e}")
        verdicts.append(f"{method}: {'MET' if min(ratios) >= 100 else 'NOT MET'} "
                        f"({min(ratios):.1f}x against the faster python-control)")
    print(f"(|H| differences are against {names[ref]})")
    print("100x target    : " + "; ".join(verdicts))
    print(f"python-control {control.__version__}, slycot {'present' if has_slycot else 'absent'}; "
          f"agreement {'within' if ok else 'OUTSIDE'} {AGREEMENT_LIMIT:g}")
    return 0 if ok else 1


if __name__ == "__main__":
    sys.exit(main())
