#!/usr/bin/python3
"""Coupling iterations per window against the coupling tolerance, in FSI3's periodic state.

    /usr/bin/python3 bench/fsi3_coupling_tolerance.py SOURCE --end T [--build BUILD_DIR]
        [--out OUT_DIR] [--jobs 2] [--case cases/turek_hron_fsi3] [--skip 20]

SOURCE is a checkpoint (RUN_DIR/checkpoints/wN.h5, format 3) of a Turek-Hron FSI run of CASE
that has reached its oscillation, or such a run folder (its newest checkpoint). Every point is
`fsi run CASE --from SOURCE --set run.end_time=T` with one acceleration and one pair of relative
limits (displacement L, velocity 10 L; the case's are 1e-5 and 1e-4): IQN-ILS at L = 1e-3 ...
1e-7, Aitken and IQN-IMVJ at 1e-4 ... 1e-6. The tightest IQN-ILS point is the converged
reference. Per point (OUT/table.csv and a markdown table on stdout): mean and largest coupling
iterations per window over the windows after the first `--skip` (a branch whose acceleration
settings differ from the source's starts its acceleration fresh, docs/restart.md, and the first
windows rebuild it), the u_y(A) amplitude, the lift amplitude and the drag mean over the last
whole period of u_y(A) (tools/fsi_stats.py's definition), their difference from the reference
point, and the run's wall time. Runs that exist in OUT with a completed summary.json are reused.
"""
import argparse
import concurrent.futures as cf
import json
import pathlib
import subprocess
import sys

import numpy as np

HERE = pathlib.Path(__file__).resolve().parent.parent
sys.path.insert(0, str(HERE / "tools"))
import fsi_stats  # noqa: E402

POINTS = ([("iqn-ils", L) for L in (1e-3, 1e-4, 1e-5, 1e-6, 1e-7)] +
          [(k, L) for k in ("aitken", "iqn-imvj") for L in (1e-4, 1e-5, 1e-6)])


def run_point(a, kind, limit):
    run = a.out / f"{kind}-{limit:.0e}"
    summary = run / "summary.json"
    if summary.is_file() and json.loads(summary.read_text()).get("status") == "completed":
        return run
    if run.exists():
        subprocess.run(["rm", "-rf", str(run)], check=True)
    cmd = [str(a.build / "bin" / "fsi"), "run", str(a.case), "--from", str(a.source),
           "--set", f"run.end_time={a.end}", "--set", f"coupling.acceleration.kind=\"{kind}\"",
           "--set", f"coupling.convergence.0.limit={limit:g}",
           "--set", f"coupling.convergence.1.limit={10 * limit:g}",
           "--run-dir", str(run), "--quiet"]
    r = subprocess.run(cmd, capture_output=True, text=True)
    if r.returncode != 0:
        print(f"{kind} {limit:g}: exit {r.returncode}: {r.stderr.strip()[-400:]}", file=sys.stderr)
    return run


def measure(run, skip):
    s = json.loads((run / "summary.json").read_text())
    it = fsi_stats.columns(run / "coupling.csv", ["window", "iterations"])["iterations"]
    pts = fsi_stats.columns(run / "solid.points.csv", ["time", "A_uy"])
    f = fsi_stats.columns(run / "fluid.forces.csv", ["time", "fx", "fy"])
    tc = fsi_stats.periodic(pts["time"], pts["A_uy"], pts["time"][0])
    out = {"status": s.get("status"), "wall_seconds": s.get("wall_seconds"),
           "mean_iterations": float(np.mean(it[skip:])) if len(it) > skip else float("nan"),
           "max_iterations": int(np.max(it[skip:])) if len(it) > skip else -1,
           "uy_amplitude": float("nan"), "lift_amplitude": float("nan"),
           "drag_mean": float("nan")}
    if len(tc) >= 2:
        m = (pts["time"] >= tc[-2]) & (pts["time"] <= tc[-1])
        mf = (f["time"] >= tc[-2]) & (f["time"] <= tc[-1])
        out["uy_amplitude"] = 0.5 * float(np.ptp(pts["A_uy"][m]))
        out["lift_amplitude"] = 0.5 * float(np.ptp(f["fy"][mf]))
        out["drag_mean"] = 0.5 * float(f["fx"][mf].max() + f["fx"][mf].min())
    return out


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("source", type=pathlib.Path)
    ap.add_argument("--end", type=float, required=True)
    ap.add_argument("--build", type=pathlib.Path, default=HERE / "build")
    ap.add_argument("--case", type=pathlib.Path, default=HERE / "cases" / "turek_hron_fsi3")
    ap.add_argument("--out", type=pathlib.Path, default=None)
    ap.add_argument("--jobs", type=int, default=2)
    ap.add_argument("--skip", type=int, default=20)
    a = ap.parse_args()
    a.source = a.source.resolve()
    a.out = (a.out or a.case / "sweeps" / "coupling_tolerance").resolve()
    a.out.mkdir(parents=True, exist_ok=True)
    with cf.ThreadPoolExecutor(max_workers=a.jobs) as pool:
        runs = list(pool.map(lambda p: (p, run_point(a, *p)), POINTS))
    rows = []
    for (kind, limit), run in runs:
        try:
            m = measure(run, a.skip)
        except (OSError, ValueError, SystemExit) as e:
            m = {"status": f"failed ({e})"}
        rows.append({"acceleration": kind, "limit": limit, **m, "run": run.name})
    ref = next((r for r in rows if r["acceleration"] == "iqn-ils" and r["limit"] == 1e-7
                and r.get("status") == "completed"), None)
    for r in rows:
        for q in ("uy_amplitude", "lift_amplitude", "drag_mean"):
            r[f"{q}_vs_ref"] = (r.get(q, float("nan")) / ref[q] - 1.0) if ref else float("nan")
    fsi_stats.write_csv(a.out / "table.csv", rows)
    print(f"source {a.source}, to t = {a.end} s; iterations over windows after the first "
          f"{a.skip}; amplitudes over the last whole period; reference IQN-ILS at 1e-7")
    print("| acceleration | limit (d; v = 10 d) | iterations/window | max | u_y(A) amplitude (m) "
          "| vs ref | lift amplitude (N/m) | vs ref | drag mean vs ref | wall (s) | status |")
    print("|---|---|---|---|---|---|---|---|---|---|---|")
    for r in rows:
        print(f"| {r['acceleration']} | {r['limit']:.0e} | {r.get('mean_iterations', float('nan')):.2f} "
              f"| {r.get('max_iterations', '')} | {r.get('uy_amplitude', float('nan')):.5g} "
              f"| {100 * r['uy_amplitude_vs_ref']:+.2f} % | {r.get('lift_amplitude', float('nan')):.5g} "
              f"| {100 * r['lift_amplitude_vs_ref']:+.2f} % | {100 * r['drag_mean_vs_ref']:+.3f} % "
              f"| {r.get('wall_seconds') or float('nan'):.0f} | {r.get('status')} |")


if __name__ == "__main__":
    main()
