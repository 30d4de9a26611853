"""Shared helpers of the bench/ scripts: the model assembled in Python (independently of the Rust
code), its state-space realisation for python-control, the ISO 2631-1 Wk weighting and the ISO 8608
ground spectrum, the head objectives, timing, the environment report and the cushionopt binary.

Model. catalog/weerapong2021.toml is read with tomllib: every link adds its 2x2 element to C and K;
a link to `ground` adds to the diagonal and to the ground-input vectors k_g, c_g (force on the
masses = k_g*y0 + c_g*dy0/dt).

State space with the ground displacement y0 as input. The input also enters through c_g*dy0/dt, so
the velocity state is shifted, z = dy/dt - M^-1 c_g y0, which removes the derivative of the input:

    d/dt [y]   [    0        I   ] [y]   [          M^-1 c_g           ]
         [z] = [ -M^-1 K  -M^-1 C] [z] + [ M^-1 k_g - M^-1 C M^-1 c_g ] y0,     out = y[dof], D = 0.

check_state_space() compares it with a direct solve of (-w^2 M + jw C + K) Y = k_g + jw c_g.
"""

import contextlib
import os
import platform
import subprocess
import sys
import time
import tomllib
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parent.parent
MODEL_FILE = ROOT / "catalog" / "weerapong2021.toml"
BINARY = ROOT / "target" / "release" / "cushionopt"


# --------------------------------------------------------------------------------------------------
# Model


class Model:
    """M, C, K, k_g, c_g of the TOML model, with the cushion link's element kept apart so that a
    cushion (k2, c2) can be put in cheaply: C = C0 + c2*E, K = K0 + k2*E."""

    def __init__(self, path=MODEL_FILE):
        with open(path, "rb") as f:
            doc = tomllib.load(f)
        self.doc = doc
        self.ids = [m["id"] for m in doc["mass"]]
        index = {dof: i for i, dof in enumerate(self.ids)}
        n = len(self.ids)
        self.M = np.diag([float(m["mass_kg"]) for m in doc["mass"]])
        C0 = np.zeros((n, n))
        K0 = np.zeros((n, n))
        kg = np.zeros(n)
        cg = np.zeros(n)
        E = np.zeros((n, n))
        self.cushion_link = doc["model"]["cushion_link"]
        for link in doc["link"]:
            k = float(link["stiffness_n_per_m"])
            c = float(link["damping_n_s_per_m"])
            ends = [link["from"], link["to"]]
            if link["id"] == self.cushion_link:
                if "ground" in ends:
                    raise SystemExit("bench: a cushion link to ground is not supported here")
                self.cushion = (k, c)
                i, j = index[ends[0]], index[ends[1]]
                E[i, i] += 1.0
                E[j, j] += 1.0
                E[i, j] -= 1.0
                E[j, i] -= 1.0
                continue
            if "ground" in ends:
                other = ends[1] if ends[0] == "ground" else ends[0]
                i = index[other]
                K0[i, i] += k
                C0[i, i] += c
                kg[i] += k
                cg[i] += c
            else:
                i, j = index[ends[0]], index[ends[1]]
                for mat, v in ((K0, k), (C0, c)):
                    mat[i, i] += v
                    mat[j, j] += v
                    mat[i, j] -= v
                    mat[j, i] -= v
        self.C0, self.K0, self.E, self.kg, self.cg = C0, K0, E, kg, cg
        self.ground_amplitude_m = float(doc["model"].get("ground_amplitude_m", 0.005))

    def index(self, dof):
        return self.ids.index(dof)

    def matrices(self, k2=None, c2=None):
        """M, C, K, k_g, c_g with cushion stiffness k2 and damping c2 (default: the file's)."""
        k2 = self.cushion[0] if k2 is None else float(k2)
        c2 = self.cushion[1] if c2 is None else float(c2)
        return self.M, self.C0 + c2 * self.E, self.K0 + k2 * self.E, self.kg, self.cg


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


def state_space(control, model, out_dof="head", k2=None, c2=None):
    """python-control StateSpace, ground displacement -> displacement of out_dof."""
    M, C, K, kg, cg = model.matrices(k2, c2)
    return control.ss(*state_space_matrices(M, C, K, kg, cg, model.index(out_dof)))


def direct_response(M, C, K, kg, cg, out_index, omega):
    """Displacement of DOF out_index per unit ground displacement, (-w^2 M + jw C + K) Y = k_g + jw c_g."""
    Z = -omega[:, None, None] ** 2 * M + 1j * omega[:, None, None] * C + K
    rhs = (kg + 1j * omega[:, None] * cg)[:, :, None]
    return np.linalg.solve(Z, rhs)[:, out_index, 0]


def check_state_space(control, model, out_dof="head", k2=None, c2=None, limit=1e-10):
    """Largest relative difference of the StateSpace from the direct solve at 7 frequencies; exits
    if it exceeds `limit` (nothing is timed on a wrong model)."""
    sys_ss = state_space(control, model, out_dof, k2, c2)
    w = 2 * np.pi * np.array([0.1, 1.0, 2.0, 5.0, 10.0, 31.6, 100.0])
    h_direct = direct_response(*model.matrices(k2, c2), model.index(out_dof), w)
    h_ss = np.array([complex(sys_ss(1j * x)) for x in w])
    d = float(np.max(np.abs(h_ss - h_direct) / np.abs(h_direct)))
    if not d < limit:
        sys.exit(f"state-space realisation disagrees with the direct solve ({d:.2e}): not timing a wrong model")
    return d


@contextlib.contextmanager
def slycot_hidden(hide=True):
    """With hide=True, `from slycot import ...` fails inside the block, so python-control takes its
    numpy fallback (it imports slycot at every StateSpace evaluation)."""
    if not hide:
        yield
        return
    saved = sys.modules.get("slycot", None)
    had = "slycot" in sys.modules
    sys.modules["slycot"] = None
    try:
        yield
    finally:
        if had:
            sys.modules["slycot"] = saved
        else:
            del sys.modules["slycot"]


def has_slycot():
    try:
        import slycot  # noqa: F401
    except ImportError:
        return False
    return True


def slycot_report():
    try:
        import slycot
    except ImportError:
        return False, ("absent: StateSpace frequency_response is a Python loop of numpy.linalg.solve "
                       "(bash bench/setup.sh --with-slycot adds it)")
    return True, (f"present ({getattr(slycot, '__version__', '?')}): StateSpace frequency_response uses "
                  f"TB05AD (Laub's method, one Hessenberg reduction, then one call per frequency); "
                  f"the fallback without it is timed too")


VARIANT_NAMES = {"slycot": "python-control, slycot TB05AD", "numpy-loop": "python-control, no slycot"}


def python_variants(only=None):
    """["slycot", "numpy-loop"] (slycot first if installed), optionally restricted to `only`."""
    v = (["slycot"] if has_slycot() else []) + ["numpy-loop"]
    if only:
        v = [x for x in v if x in only]
    return v


# --------------------------------------------------------------------------------------------------
# Standards: ISO 2631-1 Wk and ISO 8608 roughness

WK = dict(f1=0.4, f2=100.0, q1=1 / np.sqrt(2), f3=12.5, f4=12.5, q4=0.63, f5=2.37, q5=0.91, f6=3.35, q6=0.91)
# ISO 2631-1 Table 3, Wk at nominal band centres (rounded to 3 figures).
WK_TABLE = {1.0: 0.482, 2.0: 0.531, 4.0: 0.967, 8.0: 1.036, 16.0: 0.768, 31.5: 0.405, 63.0: 0.186}


def wk(f_hz):
    """Complex ISO 2631-1 Wk at frequencies f_hz (the analogue filter of Annex A)."""
    p = WK
    s = 2j * np.pi * np.asarray(f_hz, dtype=float)
    w1, w2, w3, w4, w5, w6 = (2 * np.pi * p[k] for k in ("f1", "f2", "f3", "f4", "f5", "f6"))
    hh = s**2 / (s**2 + w1 * s / p["q1"] + w1**2)
    hl = w2**2 / (s**2 + w2 * s / p["q1"] + w2**2)
    ht = (1 + s / w3) / (1 + s / (p["q4"] * w4) + s**2 / w4**2)
    hs = (1 + s / (p["q5"] * w5) + s**2 / w5**2) / (1 + s / (p["q6"] * w6) + s**2 / w6**2) * (w5 / w6) ** 2
    return hh * hl * ht * hs


def check_wk():
    """Largest relative difference of |Wk| from the standard's table; exits above 0.5 %."""
    f = np.array(list(WK_TABLE))
    d = float(np.max(np.abs(np.abs(wk(f)) - np.array(list(WK_TABLE.values()))) / np.array(list(WK_TABLE.values()))))
    if not d < 5e-3:
        sys.exit(f"Wk disagrees with ISO 2631-1 Table 3 by {d:.1e}")
    return d


ISO8608_GD_N0 = {c: 16e-6 * 4**i for i, c in enumerate("ABCDEFGH")}  # m^3, geometric means
ISO8608_N0 = 0.1  # cycles/m


def ground_psd(f_hz, speed_m_s=1.0, road_class="C"):
    """Temporal one-sided ground displacement PSD (m^2/Hz): G(f) = Gd(n0) (f/(v n0))^-2 / v."""
    f = np.asarray(f_hz, dtype=float)
    return ISO8608_GD_N0[road_class] * (f / (speed_m_s * ISO8608_N0)) ** -2 / speed_m_s


class HeadObjectives:
    """head-peak and head-weighted of a ground->head transmissibility sampled at `points`
    log-spaced frequencies over fmin..fmax; head-weighted by the trapezoid rule in ln f."""

    def __init__(self, fmin_hz=0.5, fmax_hz=80.0, points=2000, speed_m_s=1.0, road_class="C"):
        self.f_hz = np.logspace(np.log10(fmin_hz), np.log10(fmax_hz), points)
        self.omega = 2 * np.pi * self.f_hz
        self.ln_f = np.log(self.f_hz)
        # |Wk|^2 (2 pi f)^4 G(f), times f for the change of variable df = f d(ln f).
        self.kernel = np.abs(wk(self.f_hz)) ** 2 * self.omega**4 * ground_psd(self.f_hz, speed_m_s, road_class)
        self.kernel_ln = self.kernel * self.f_hz

    def head_peak(self, h):
        return float(np.max(np.abs(h)))

    def head_weighted(self, h, rule="trapezoid"):
        g = self.kernel_ln * np.abs(h) ** 2
        if rule == "trapezoid":
            return float(np.sqrt(np.trapezoid(g, self.ln_f)))
        if rule == "simpson":
            from scipy.integrate import simpson
            return float(np.sqrt(simpson(g, x=self.ln_f)))
        raise ValueError(rule)

    def response(self, control, model, k2, c2):
        """python-control: build the StateSpace with cushion (k2, c2), then frequency_response."""
        sys_ss = state_space(control, model, "head", k2, c2)
        resp = control.frequency_response(sys_ss, self.omega)
        return np.asarray(resp.complex).reshape(-1)


# --------------------------------------------------------------------------------------------------
# Timing, environment, binary


def best_of(repeats, fn):
    times = []
    result = None
    for _ in range(repeats):
        t0 = time.perf_counter()
        result = fn()
        times.append(time.perf_counter() - t0)
    return min(times), times, result


def run_process(cmd, stdout_path=None):
    """Run cmd from ROOT, stdout to a file (or /dev/null); exits with its stderr on failure."""
    with open(stdout_path or os.devnull, "wb") as out:
        p = subprocess.run(cmd, stdout=out, stderr=subprocess.PIPE, cwd=ROOT)
    if p.returncode != 0:
        sys.exit(f"`{' '.join(map(str, cmd))}` failed with exit {p.returncode}:\n{p.stderr.decode(errors='replace')}")


def time_process(cmd, repeats, stdout_path=None):
    """Best-of wall time of the whole process (start, work, output to a file or /dev/null)."""
    return best_of(repeats, lambda: run_process(cmd, stdout_path))


def loadavg():
    return " ".join(f"{x:.2f}" for x in os.getloadavg())


def cpu_model():
    try:
        for line in Path("/proc/cpuinfo").read_text().splitlines():
            if line.startswith("model name"):
                return line.split(":", 1)[1].strip()
    except OSError:
        pass
    return "unknown"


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


def warn_openblas_env():
    for var in ("OPENBLAS_CORETYPE", "OPENBLAS_L2_SIZE"):
        if var in os.environ:
            print(f"note: {var}={os.environ[var]} is set; numpy timings may be slowed by it "
                  f"(run with env -u OPENBLAS_CORETYPE -u OPENBLAS_L2_SIZE)", file=sys.stderr)


def print_environment():
    """The == Environment block; returns (has_slycot, slycot_text)."""
    import control
    import scipy

    warn_openblas_env()
    sly, sly_text = slycot_report()
    print("== Environment")
    print(f"machine        : {cpu_model()}, {os.cpu_count()} logical CPUs, {platform.platform()}")
    print(f"python         : {platform.python_version()}")
    print(f"python-control : {control.__version__}   numpy {np.__version__}   scipy {scipy.__version__}")
    print(f"slycot         : {sly_text}")
    print(f"BLAS           : {blas_report()}")
    print(f"load average   : {loadavg()}")
    print(f"OPENBLAS_CORETYPE={os.environ.get('OPENBLAS_CORETYPE', '(unset)')} "
          f"OPENBLAS_L2_SIZE={os.environ.get('OPENBLAS_L2_SIZE', '(unset)')}")
    return sly, sly_text


def add_build_arguments(ap):
    ap.add_argument("--no-build", action="store_true", help="fail instead of building a missing binary")
    ap.add_argument("--build", action="store_true",
                    help="run `cargo build --release` even if the binary exists (recommended: a stale binary "
                         "times old code)")


def ensure_binary(args):
    """Build if asked (or missing), print the binary's build time, warn if src/ is newer. Returns
    the list of newer source files."""
    if args.build or not BINARY.exists():
        if args.no_build:
            sys.exit(f"{BINARY} is missing; run `cargo build --release`")
        print(f"\ncargo build --release ({'asked for' if args.build else 'binary missing'})", flush=True)
        subprocess.run(["cargo", "build", "--release"], cwd=ROOT, check=True)
    built = BINARY.stat().st_mtime
    newer = sorted(str(p.relative_to(ROOT)) for p in (ROOT / "src").rglob("*.rs") if p.stat().st_mtime > built)
    try:
        head = subprocess.run(["git", "rev-parse", "--short", "HEAD"], cwd=ROOT, capture_output=True,
                              text=True).stdout.strip()
        dirty = subprocess.run(["git", "status", "--porcelain", "--", "src", "Cargo.toml", "Cargo.lock"],
                               cwd=ROOT, capture_output=True, text=True).stdout.strip()
        rev = f"{head}{' + uncommitted changes in src/' if dirty else ''}" if head else "?"
    except OSError:
        rev = "?"
    print(f"\nbinary         : {BINARY.relative_to(ROOT)}, built "
          f"{time.strftime('%Y-%m-%d %H:%M:%S', time.localtime(built))}, tree at {rev}")
    if newer:
        print(f"WARNING: {len(newer)} source file(s) are newer than the binary ({', '.join(newer[:5])}"
              f"{', ...' if len(newer) > 5 else ''}): the timings are of older code; rerun with --build")
    return newer


def read_csv_columns(path):
    """Header and rows (lists of strings) of a CSV file."""
    import csv
    with open(path, newline="") as f:
        reader = csv.reader(f)
        header = next(reader)
        rows = list(reader)
    return header, rows


def write_cushion_csv(path, ids, k, c):
    """A catalogue CSV with columns id,stiffness_n_per_m,damping_n_s_per_m (shortest round-trip floats)."""
    with open(path, "w") as f:
        f.write("id,stiffness_n_per_m,damping_n_s_per_m\n")
        f.write("".join(f"{i},{a!r},{b!r}\n" for i, a, b in zip(ids, list(map(float, k)), list(map(float, c)))))


def cushionopt_rank(catalog_path, objectives, extra=(), out_path=None):
    """Run `cushionopt rank --catalog FILE --objective ... --format csv`; {id: {column: value}}."""
    import tempfile
    cmd = [str(BINARY), "rank", "--catalog", str(catalog_path)]
    for o in objectives:
        cmd += ["--objective", o]
    cmd += list(extra) + ["--format", "csv"]
    tmp = None
    if out_path is None:
        tmp = tempfile.NamedTemporaryFile(suffix=".csv", delete=False)
        tmp.close()
        out_path = tmp.name
    try:
        run_process(cmd, out_path)
        header, rows = read_csv_columns(out_path)
    finally:
        if tmp is not None:
            os.unlink(tmp.name)
    return rows_by_id(header, rows)


def rows_by_id(header, rows):
    col = {h: i for i, h in enumerate(header)}
    if "id" not in col:
        sys.exit(f"cushionopt rank CSV has no `id` column; header was {header}")
    return {r[col["id"]]: {h: r[i] for h, i in col.items()} for r in rows}


def objective_column(header_or_row, name):
    """The CSV column of objective `name`: `name` itself or `name_UNIT`."""
    keys = list(header_or_row)
    for k in keys:
        if k == name or k.startswith(name + "_"):
            return k
    sys.exit(f"no column for objective {name} among {keys}")
