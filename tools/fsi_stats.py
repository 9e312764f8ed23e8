#!/usr/bin/python3
"""Periodic statistics of a Turek-Hron FSI2/FSI3 run against the benchmark's values.

    /usr/bin/python3 tools/fsi_stats.py RUN_DIR --test FSI3 [--from T0] [--csv OUT.csv]

RUN_DIR is an `fsi run` folder of cases/turek_hron_fsi2 or fsi3: solid.points.csv (window, time,
A_ux, A_uy) and fluid.forces.csv (the fluid's force on cylinder + flag in its `fx`, `fy`).
From T0 (default: the second half of the run) the upward crossings of u_y(A)'s mid-value give
the whole periods; the frequency is periods / (t_last - t_first) over them, and the mean and
amplitude of u_y(A), u_x(A), drag and lift are the reference's (max+min)/2 and (max-min)/2 over
the last whole period. The reference is [results.<TEST>] of turek_hron.toml in the shared
reference folder ($PARTITA_SHARED/reference, or ../shared/reference beside the repository):
Turek & Hron 2006, LNCSE 53, doi:10.1007/3-540-34596-5_15. Exit status 0, or 2 with a message
naming what is wrong (missing files or columns, fewer than two whole periods in the window).
"""
import argparse
import csv
import os
import pathlib
import sys
import tomllib

import numpy as np

HERE = pathlib.Path(__file__).resolve().parent
QUANTITIES = (("uy_A", "u_y(A)", "m"), ("ux_A", "u_x(A)", "m"), ("drag", "drag", "N/m"),
              ("lift", "lift", "N/m"))


def fail(msg):
    print(f"fsi_stats.py: {msg}", file=sys.stderr)
    sys.exit(2)


def reference(test):
    shared = pathlib.Path(os.environ.get("PARTITA_SHARED", HERE.parent.parent / "shared"))
    path = shared / "reference" / "turek_hron.toml"
    try:
        ref = tomllib.loads(path.read_text())["results"][test]
    except (OSError, KeyError, tomllib.TOMLDecodeError) as e:
        fail(f"cannot read [results.{test}] of {path} ({e}); set PARTITA_SHARED to the folder "
             "that holds reference/turek_hron.toml")
    return ref, path


def columns(path, names):
    if not path.is_file():
        fail(f"no file {path}: RUN_DIR must be the run folder of a Turek-Hron FSI case")
    with open(path, newline="") as f:
        rows = list(csv.DictReader(f))
    if not rows:
        fail(f"{path} has no rows")
    out = {}
    for n in names:
        if n not in rows[0]:
            fail(f"{path} has no column `{n}` (columns: {', '.join(rows[0])})")
        out[n] = np.array([float(r[n]) for r in rows])
    if not all(np.all(np.isfinite(v)) for v in out.values()):
        fail(f"{path} holds non-finite values")
    return out


def write_csv(path, rows):
    """rows (a list of dicts with the same keys) as a CSV file with a header."""
    with open(path, "w", newline="") as fh:
        w = csv.DictWriter(fh, fieldnames=list(rows[0]))
        w.writeheader()
        w.writerows(rows)


def periodic(t, y, t0):
    """Upward crossings of y's mid-value after t0: (crossing times, mid-value)."""
    m = t >= t0
    t, y = t[m], y[m]
    mid = 0.5 * (y.max() + y.min())
    up = np.where((y[:-1] < mid) & (y[1:] >= mid))[0]
    tc = t[up] + (mid - y[up]) * (t[up + 1] - t[up]) / (y[up + 1] - y[up])
    return tc


def periodic_values(run_dir, t0=None):
    """{quantity: value} of a periodic run over the last whole period of u_y(A) after t0 (default
    the run's second half), the u_y frequency over every whole period; with the crossing times.
    Fails (exit 2) with fewer than two whole periods."""
    s = columns(run_dir / "solid.points.csv", ["time", "A_ux", "A_uy"])
    f = columns(run_dir / "fluid.forces.csv", ["time", "fx", "fy"])
    t = s["time"]
    t0 = t0 if t0 is not None else 0.5 * t[-1]
    tc = periodic(t, s["A_uy"], t0)
    if len(tc) < 3:
        fail(f"fewer than two whole periods of u_y(A) after t = {t0:g} s (run ends at "
             f"{t[-1]:g} s); run longer or give --from")
    last = (t >= tc[-2]) & (t <= tc[-1])
    lastf = (f["time"] >= tc[-2]) & (f["time"] <= tc[-1])
    series = {"uy_A": s["A_uy"][last], "ux_A": s["A_ux"][last], "drag": f["fx"][lastf],
              "lift": f["fy"][lastf]}
    out = {"uy_A_frequency": (len(tc) - 1) / (tc[-1] - tc[0])}
    for key, _, _ in QUANTITIES:
        y = series[key]
        out[f"{key}_mean"] = 0.5 * (y.max() + y.min())
        out[f"{key}_amplitude"] = 0.5 * (y.max() - y.min())
    return out, tc


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("run_dir", type=pathlib.Path)
    ap.add_argument("--test", required=True, choices=["FSI2", "FSI3"])
    ap.add_argument("--from", dest="t0", type=float, default=None)
    ap.add_argument("--csv", type=pathlib.Path, default=None)
    a = ap.parse_args()
    ref, ref_path = reference(a.test)
    values, tc = periodic_values(a.run_dir, a.t0)
    units = {"uy_A_frequency": "Hz"}
    for key, _, unit in QUANTITIES:
        units[f"{key}_mean"] = units[f"{key}_amplitude"] = unit
    rows = [(name, v, ref.get(name), units[name]) for name, v in values.items()]
    print(f"{a.test}, {a.run_dir}: {len(tc) - 1} whole periods of u_y(A) from t = {tc[0]:.4f} "
          f"to {tc[-1]:.4f} s; reference {ref_path}")
    print(f"{'quantity':>20} {'this run':>13} {'reference':>13} {'error':>9}")
    out = []
    for name, v, r, unit in rows:
        err = (v - r) / abs(r) if r else float("nan")
        print(f"{name:>20} {v:13.6g} {r if r is not None else float('nan'):13.6g} "
              f"{100 * err:+8.2f} %  {unit}")
        out.append({"quantity": name, "value": v, "reference": r, "relative_error": err,
                    "unit": unit})
    if a.csv:
        write_csv(a.csv, out)


if __name__ == "__main__":
    main()
