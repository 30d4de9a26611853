#!/usr/bin/env python3
"""Time python-control's frequency_response against cushionopt on the same machine, in the same run.

The model (catalog/weerapong2021.toml) is read with tomllib and assembled in Python, independently of
the Rust code, and realised as a state space with the ground displacement as input and head
displacement as output (bench/common.py describes both). The realisation is checked against a
direct solve of (-w^2 M + jw C + K) Y = k_g + jw c_g before any timing.

Usage (after `bash bench/setup.sh`):
    env -u OPENBLAS_CORETYPE -u OPENBLAS_L2_SIZE bench/.venv/bin/python bench/frf_vs_python_control.py
Options: --points N (default 100000), --py-repeats (3), --rust-repeats (5), --build (rebuild first),
--no-build. With slycot installed (bench/setup.sh --with-slycot) python-control is timed with and without it.
"""

import argparse
import csv
import os
import shutil
import subprocess
import sys
import tempfile
from pathlib import Path

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parent))
import common  # noqa: E402
from common import BINARY, ROOT, best_of, direct_response  # noqa: E402

FMIN_HZ, FMAX_HZ = 0.1, 100.0
OUTPUT_DOF = "head"
AGREEMENT_LIMIT = 1e-9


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
    common.add_build_arguments(ap)
    args = ap.parse_args()

    import control

    has_slycot, _ = common.print_environment()

    # --- Model, assembled here from the TOML file (bench/common.py).
    model = common.Model()
    doc, ids = model.doc, model.ids
    M, C, K, kg, cg = model.matrices()
    out_index = ids.index(OUTPUT_DOF)
    k2, c2 = model.cushion
    print(f"\n== Model {doc['model']['id']}: {len(ids)} DOF, cushion link k2={k2:g} N/m, "
          f"c2={c2:g} N*s/m (vector-vicair), ground -> {OUTPUT_DOF}")
    assert np.allclose(C, C.T) and np.allclose(K, K.T)
    sys_ss = common.state_space(control, model, OUTPUT_DOF)

    # --- Check the state-space form against the direct solve before timing anything.
    check = common.check_state_space(control, model, OUTPUT_DOF)
    print(f"state space vs direct numpy solve at 7 frequencies: max relative difference {check:.2e}")

    # --- python-control. With slycot installed, StateSpace evaluation uses TB05AD; python-control
    # falls back to a Python loop of numpy.linalg.solve when `from slycot import tb05ad` fails, so
    # both are timed in this run (sys.modules['slycot'] = None makes that import fail).
    f_hz = np.logspace(np.log10(FMIN_HZ), np.log10(FMAX_HZ), args.points)
    omega = 2 * np.pi * f_hz
    py = {}
    variants = (["slycot"] if has_slycot else []) + ["numpy-loop"]
    for variant in variants:
        with common.slycot_hidden(variant == "numpy-loop"):
            t, t_all, resp = best_of(args.py_repeats, lambda: control.frequency_response(sys_ss, omega))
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
    common.ensure_binary(args)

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
