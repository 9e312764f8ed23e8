#!/usr/bin/python3
"""Grid-convergence trend of Turek-Hron FSI runs: values, errors, observed order, extrapolation.

    /usr/bin/python3 tools/grid_trend.py --test FSI1|FSI2|FSI3 H1=RUN1 H2=RUN2 H3=RUN3 [...]
                                         [--from T0] [--average T] [--csv OUT.csv]

Each argument pairs a grid spacing H (m, any order) with an `fsi run` folder of that grid. FSI1
is steady: each quantity is its mean over the last `--average` seconds (default 1 s) of the run,
and the run's drift over that span (max - min, relative) is printed beside it so an unsettled run
shows. FSI2/FSI3 are periodic: the values of tools/fsi_stats.py (mean, amplitude of u_y(A),
u_x(A), drag, lift; the u_y(A) frequency) over the last whole period after T0.

For the three finest grids h1 < h2 < h3 with values f1, f2, f3 (Roache 1998, "Verification and
Validation in Computational Science and Engineering", ch. 5; the grid convergence index of
Celik et al. 2008, J. Fluids Eng. 130, 078001, with the ratio of spacings r21 = h2/h1,
r32 = h3/h2): the observed order p solves

    p = |ln|e32/e21| + q(p)| / ln r21,   q(p) = ln((r21^p - s) / (r32^p - s)),  s = sign(e32/e21),

e21 = f2 - f1, e32 = f3 - f2 (for r21 = r32, q = 0 and p = ln|e32/e21| / ln r); the extrapolated
value f_ext = (r21^p f1 - f2) / (r21^p - 1), and GCI_fine = 1.25 |(f1 - f2)/f1| / (r21^p - 1).
Oscillatory convergence (s < 0) or no convergence (|e32| < |e21|) is printed as such and no
extrapolation is made: the table then says the trend is not yet monotone, not a number.
Exit status 0, or 2 with a message naming what is wrong.
"""
import argparse
import math
import pathlib
import sys

import numpy as np

sys.path.insert(0, str(pathlib.Path(__file__).resolve().parent))
import fsi_stats  # noqa: E402  (tools/fsi_stats.py: reference, columns, periodic)

STEADY = (("ux_A", "A_ux"), ("uy_A", "A_uy"), ("drag", "fx"), ("lift", "fy"))


def fail(msg):
    print(f"grid_trend.py: {msg}", file=sys.stderr)
    sys.exit(2)


def steady_values(run, average, force):
    s = fsi_stats.columns(run / "solid.points.csv", ["time", "A_ux", "A_uy"])
    f = fsi_stats.forces(run, force)
    out = {}
    for key, col in STEADY:
        src = s if col.startswith("A_") else f
        t, y = src["time"], src[col]
        m = t >= t[-1] - average
        if m.sum() < 2:
            fail(f"{run}: fewer than two samples in the last {average:g} s")
        drift = (y[m].max() - y[m].min()) / max(abs(y[m].mean()), 1e-300)
        out[key] = (float(y[m].mean()), float(drift))
    return out, float(s["time"][-1])


def periodic_values(run, t0, force):
    vals, _ = fsi_stats.periodic_values(run, t0, force)
    t_end = float(fsi_stats.columns(run / "solid.points.csv", ["time"])["time"][-1])
    return {k: (v, float("nan")) for k, v in vals.items()}, t_end


def observed_order(h, f):
    """(p, f_ext, gci, verdict) from the three finest grids, h ascending."""
    (h1, h2, h3), (f1, f2, f3) = h[:3], f[:3]
    e21, e32 = f2 - f1, f3 - f2
    if e21 == 0.0 or e32 == 0.0:
        return None, None, None, "no change between two grids"
    s = math.copysign(1.0, e32 / e21)
    if s < 0:
        return None, None, None, "oscillatory (the differences change sign)"
    if abs(e32) <= abs(e21):
        return None, None, None, "not converging (the finer difference is not smaller)"
    r21, r32 = h2 / h1, h3 / h2
    p = math.log(abs(e32 / e21)) / math.log(r21)
    for _ in range(100):  # fixed point of Celik et al.'s equation; q = 0 for r21 = r32
        q = math.log((r21 ** p - s) / (r32 ** p - s))
        p_new = abs(math.log(abs(e32 / e21)) + q) / math.log(r21)
        if abs(p_new - p) < 1e-12:
            break
        p = p_new
    f_ext = (r21 ** p * f1 - f2) / (r21 ** p - 1.0)
    gci = 1.25 * abs((f1 - f2) / f1) / (r21 ** p - 1.0)
    return p, f_ext, gci, "monotone"


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("runs", nargs="+", help="H=RUN_DIR, H the grid spacing in m")
    ap.add_argument("--test", required=True, choices=["FSI1", "FSI2", "FSI3"])
    ap.add_argument("--from", dest="t0", type=float, default=None)
    ap.add_argument("--average", type=float, default=1.0)
    ap.add_argument("--force", choices=["forcing", "stress"], default="forcing",
                    help="drag and lift estimate (tools/fsi_stats.py)")
    ap.add_argument("--csv", type=pathlib.Path, default=None)
    a = ap.parse_args()
    grids = []
    for item in a.runs:
        h, sep, run = item.partition("=")
        try:
            hv = float(h)
        except ValueError:
            hv = float("nan")
        if not sep or not (hv > 0.0):
            fail(f"`{item}` is not H=RUN_DIR with H a positive grid spacing in m")
        grids.append((hv, pathlib.Path(run)))
    if len(grids) < 3:
        fail(f"{len(grids)} grid(s) given; the trend needs at least three")
    grids.sort(key=lambda g: g[0])
    if len({h for h, _ in grids}) != len(grids):
        fail("two runs have the same grid spacing")
    ref, ref_path = fsi_stats.reference(a.test)
    values = []
    for h, run in grids:
        vals, t_end = (steady_values(run, a.average, a.force) if a.test == "FSI1"
                       else periodic_values(run, a.t0, a.force))
        values.append((h, run, vals, t_end))
    keys = list(values[0][2])
    print(f"{a.test}: {len(grids)} grids; drag and lift: {a.force} estimate; reference {ref_path}")
    header = " ".join(f"{'h=' + format(h, '.4g'):>14}" for h, *_ in values)
    print(f"{'quantity':>18} {header} {'p':>6} {'extrapolated':>13} {'GCI':>7} "
          f"{'reference':>12}  trend")
    rows = []
    for k in keys:
        f = [v[2][k][0] for v in values]
        p, f_ext, gci, verdict = observed_order([v[0] for v in values], f)
        r = ref.get(k)
        cells = []
        for (h, run, vals, _), fv in zip(values, f):
            err = (fv - r) / abs(r) if r else float("nan")
            cells.append(f"{fv:9.4g}({100 * err:+.1f}%)")
            rows.append({"quantity": k, "h": h, "run": str(run), "value": fv,
                         "relative_error": err, "drift": vals[k][1], "order": ""})
        ext = f"{f_ext:13.5g}" if f_ext is not None else f"{'-':>13}"
        ps = f"{p:6.2f}" if p is not None else f"{'-':>6}"
        gs = f"{100 * gci:6.2f}%" if gci is not None else f"{'-':>7}"
        print(f"{k:>18} {' '.join(f'{c:>14}' for c in cells)} {ps} {ext} {gs} "
              f"{r if r is not None else float('nan'):12.5g}  {verdict}")
        rows.append({"quantity": k, "h": 0.0, "run": "extrapolated",
                     "value": f_ext if f_ext is not None else float("nan"),
                     "relative_error": ((f_ext - r) / abs(r)) if (f_ext is not None and r)
                     else float("nan"), "drift": "",
                     "order": p if p is not None else verdict})
    if a.test == "FSI1":
        print("drift over the averaging span (max - min, relative): " + "; ".join(
            f"h={h:.4g}: " + ", ".join(f"{k} {100 * vals[k][1]:.2f}%" for k in keys)
            + f" (t_end {t_end:g} s)" for h, _, vals, t_end in values))
    if a.csv:
        fsi_stats.write_csv(a.csv, rows)


if __name__ == "__main__":
    try:
        main()
    except fsi_stats.StatsError as e:
        print(f"grid_trend.py: {e}", file=sys.stderr)
        sys.exit(2)
