"""Writes examples/ride.csv, the small measured-like record behind README's exposure example and
docs/exposure-ride.png: one minute at 400 Hz (a common logger rate; cushionopt interpolates it to
1200 Hz before weighting) of a seat pad's vertical (with gravity) and fore-aft acceleration in
m/s², written with 5 significant digits as a logger would. The signal is the bench's measured-like
model (bench/exposure_vs_scipy.py, `measured_like`): road noise through the body's resonances and
two door-threshold shocks.

Run: bench/.venv/bin/python bench/make_ride_record.py
"""

import sys
from pathlib import Path

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parent))
from exposure_vs_scipy import measured_like  # noqa: E402

ROOT = Path(__file__).resolve().parent.parent


def main():
    t, columns = measured_like(400.0, 60.0, seed=21)
    keep = {k: v for k, v in columns.items() if k in ("seat_z_m_s2", "seat_x_m_s2")}
    data = np.column_stack([t] + list(keep.values()))
    path = ROOT / "examples" / "ride.csv"
    np.savetxt(path, data, delimiter=",", header="time_s," + ",".join(keep), comments="",
               fmt=["%.4f"] + ["%.5g"] * len(keep))
    print(f"{path}: {len(t)} rows, {path.stat().st_size} bytes")


if __name__ == "__main__":
    main()
