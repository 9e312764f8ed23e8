#!/usr/bin/python3
"""Periodic statistics of a Turek-Hron FSI2/FSI3 run against the benchmark's values.

    /usr/bin/python3 tools/fsi_stats.py RUN_DIR --test FSI3 [--from T0] [--to T1]
                                        [--force forcing|stress] [--csv OUT.csv]

RUN_DIR is an `fsi run` folder of cases/turek_hron_fsi2 or fsi3: solid.points.csv (window, time,
A_ux, A_uy) and fluid.forces.csv (the fluid's force on cylinder + flag in its `fx`, `fy`).
From T0 (default: the second half of the run) the upward crossings of u_y(A)'s mid-value give
the whole periods; the frequency is periods / (t_last - t_first) over them, and the mean and
amplitude of u_y(A), u_x(A), drag and lift are the reference's (max+min)/2 and (max-min)/2 over
the last whole period. The reference is [results.<TEST>] of turek_hron.toml in the shared
reference folder ($PARTITA_SHARED/reference, or ../shared/reference beside the repository):
Turek & Hron 2006, LNCSE 53, doi:10.1007/3-540-34596-5_15. Exit status 0, or 2 with a message
naming what is wrong (missing files or columns, fewer than two whole periods in the window).

Two estimates of the force on the coupled body (the flag), both from the same run:
- `--force forcing` (default): fluid.forces.csv as the fluid wrote it, the force of the
  delta-function forcing plus the inertia of the fluid inside the body (docs/fluid_ns2d.md);
- `--force stress`: the same drag and lift with the flag's part replaced by the traction the fluid
  sent to the solid (the coupler's interface.h5, fields/traction on the fluid's outline points)
  integrated over the outline's current arc lengths, the outline moved by the solid's
  displacement (fields/displacement) projected from the two nearest solid interface points.
  That is the force the solid is driven by (less what the consistent traction mapping does not
  conserve). Where the two disagree, the gap is the force estimate's own error (BENCHMARKS.md).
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


class StatsError(Exception):
    """What is wrong with a run folder or the reference (the command lines exit 2 with it)."""


def fail(msg):
    raise StatsError(msg)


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


def coupled_body(run_dir):
    """1-based index of the fluid's [[body]] that is coupled (has a `coupling` key) in the run's
    case.toml, as in fluid.forces.csv's body<k>_fx columns."""
    path = run_dir / "case.toml"
    try:
        bodies = tomllib.loads(path.read_text())["participants"]["fluid"]["settings"]["body"]
    except (OSError, KeyError, tomllib.TOMLDecodeError) as e:
        fail(f"cannot read the fluid's [[participants.fluid.settings.body]] from {path} ({e})")
    coupled = [k + 1 for k, b in enumerate(bodies) if "coupling" in b]
    if len(coupled) != 1:
        fail(f"{path}: {len(coupled)} coupled fluid bodies; --force stress needs exactly one")
    return coupled[0]


def outline_weights(xy):
    """Arc length per outline point, half of each neighbouring chord (fluid/ns2d/src/stress.cpp)."""
    chord = np.linalg.norm(np.roll(xy, -1, axis=0) - xy, axis=1)
    return 0.5 * (chord + np.roll(chord, 1))


def stress_forces(run_dir):
    """{time, fx, fy}: drag and lift with the coupled body's forcing force replaced by its stress
    force (module docstring), on the rows of fluid.forces.csv that interface.h5 also holds."""
    try:
        import h5py
    except ImportError:
        fail("--force stress reads interface.h5 with h5py: use Debian's /usr/bin/python3 "
             "(apt-get install python3-h5py)")
    k = coupled_body(run_dir)
    f = columns(run_dir / "fluid.forces.csv", ["time", "fx", "fy", f"body{k}_fx", f"body{k}_fy"])
    path = run_dir / "interface.h5"
    try:
        with h5py.File(path, "r") as h5:
            t = h5["time"][:, 0]
            traction, disp = h5["fields/traction"][:], h5["fields/displacement"][:]
            xf, xs = h5["mesh/fluid"][:], h5["mesh/solid"][:]
    except (OSError, KeyError) as e:
        fail(f"cannot read time, fields/traction, fields/displacement, mesh/fluid and mesh/solid "
             f"from {path} ({e})")
    if traction.shape[1] != 2 * len(xf) or disp.shape[1] != 2 * len(xs):
        fail(f"{path}: traction must be on mesh/fluid and displacement on mesh/solid (2D)")
    # The solid's displacement at each fluid point: projected on the segment between its two
    # nearest solid interface points (the coupler's nearest projection on straight edges).
    near = np.argsort(((xf[:, None, :] - xs[None, :, :]) ** 2).sum(-1), axis=1)[:, :2]
    a, b = xs[near[:, 0]], xs[near[:, 1]]
    s = np.clip(((xf - a) * (b - a)).sum(1) / ((b - a) ** 2).sum(1), 0.0, 1.0)[None, :, None]
    d = disp.reshape(len(t), -1, 2)
    moved = xf[None] + d[:, near[:, 0]] * (1.0 - s) + d[:, near[:, 1]] * s
    w = np.stack([outline_weights(x) for x in moved])
    tr = traction.reshape(len(t), -1, 2)
    flag = (tr * w[:, :, None]).sum(1)
    # Rows in both files (a restart may leave forces.csv with rows the record lacks, or back).
    idx = np.clip(np.searchsorted(t, f["time"]), 1, len(t) - 1)
    idx -= np.abs(t[idx - 1] - f["time"]) < np.abs(t[idx] - f["time"])  # the nearest time
    both = np.abs(t[idx] - f["time"]) < 1e-9 * max(1.0, abs(t[-1]))
    if both.sum() < 2:
        fail(f"{path} and fluid.forces.csv share fewer than two window times")
    i = idx[both]
    return {"time": f["time"][both],
            "fx": f["fx"][both] - f[f"body{k}_fx"][both] + flag[i, 0],
            "fy": f["fy"][both] - f[f"body{k}_fy"][both] + flag[i, 1]}


def forces(run_dir, force="forcing"):
    """{time, fx, fy} of the estimate `force` (forcing or stress; module docstring)."""
    if force == "stress":
        return stress_forces(run_dir)
    return columns(run_dir / "fluid.forces.csv", ["time", "fx", "fy"])


def periodic(t, y, t0, t1=None):
    """Upward crossings of y's mid-value between t0 and t1 (default: the end)."""
    m = (t >= t0) & (t <= (t1 if t1 is not None else t[-1]))
    t, y = t[m], y[m]
    mid = 0.5 * (y.max() + y.min())
    up = np.where((y[:-1] < mid) & (y[1:] >= mid))[0]
    tc = t[up] + (mid - y[up]) * (t[up + 1] - t[up]) / (y[up + 1] - y[up])
    return tc


def periodic_values(run_dir, t0=None, force="forcing", t1=None):
    """{quantity: value} of a periodic run over the last whole period of u_y(A) after t0 (default
    the run's second half), the u_y frequency over every whole period; with the crossing times.
    Drag and lift from the estimate `force` (forcing or stress). Fails (exit 2) with fewer than
    two whole periods. With t1, only the periods that end by t1 count (the run may go on)."""
    s = columns(run_dir / "solid.points.csv", ["time", "A_ux", "A_uy"])
    f = forces(run_dir, force)
    t = s["time"]
    t0 = t0 if t0 is not None else 0.5 * t[-1]
    tc = periodic(t, s["A_uy"], t0, t1)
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
    ap.add_argument("--to", dest="t1", type=float, default=None,
                    help="count only the periods that end by this time")
    ap.add_argument("--force", choices=["forcing", "stress"], default="forcing")
    ap.add_argument("--csv", type=pathlib.Path, default=None)
    a = ap.parse_args()
    ref, ref_path = reference(a.test)
    values, tc = periodic_values(a.run_dir, a.t0, a.force, a.t1)
    units = {"uy_A_frequency": "Hz"}
    for key, _, unit in QUANTITIES:
        units[f"{key}_mean"] = units[f"{key}_amplitude"] = unit
    rows = [(name, v, ref.get(name), units[name]) for name, v in values.items()]
    print(f"{a.test}, {a.run_dir}: {len(tc) - 1} whole periods of u_y(A) from t = {tc[0]:.4f} "
          f"to {tc[-1]:.4f} s; drag and lift: {a.force} estimate; reference {ref_path}")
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
    try:
        main()
    except StatsError as e:
        print(f"fsi_stats.py: {e}", file=sys.stderr)
        sys.exit(2)
