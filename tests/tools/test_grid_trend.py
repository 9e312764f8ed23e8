#!/usr/bin/python3
"""tools/grid_trend.py on synthetic FSI1 run folders with a known order of convergence.

    /usr/bin/python3 tests/tools/test_grid_trend.py --source REPO

Each quantity q(h) = q_ref (1 + c h^p) with p = 1 for u_x(A), 2 for u_y(A) and drag, and an
oscillating sign for lift (q_ref (1 + (-1)^k c h), k the grid's index), on the spacings 0.01,
0.005 and 0.0025 (ratio 2) and on 0.012, 0.005, 0.0025 (ratios 2.4 and 2, where the fixed point
of Celik et al.'s equation has work to do). The script must return p to 1e-6 (the values are
exact: the only error is the fixed point's, iterated to 1e-12) and the reference as the
extrapolated value to 1e-9 relative; it must call the oscillating one "oscillatory" and
extrapolate nothing. Also: exit status 2 naming the problem for two grids only and for an
argument without H=.
"""
import argparse
import csv
import os
import pathlib
import subprocess
import sys
import tempfile

ap = argparse.ArgumentParser()
ap.add_argument("--source", required=True)
a = ap.parse_args()
script = pathlib.Path(a.source) / "tools" / "grid_trend.py"
failures = []
REF = {"ux_A": 2.27e-5, "uy_A": 8.2e-4, "drag": 14.3, "lift": 0.76}
ORDER = {"ux_A": 1.0, "uy_A": 2.0, "drag": 2.0}


def check(cond, what):
    print(("ok   " if cond else "FAIL ") + what)
    if not cond:
        failures.append(what)


def write_run(folder, h, k):
    folder.mkdir(parents=True)
    q = {key: REF[key] * (1 + 30.0 * h ** ORDER[key]) for key in ORDER}
    q["lift"] = REF["lift"] * (1 + (-1) ** k * 5.0 * h)
    with open(folder / "solid.points.csv", "w", newline="") as f:
        w = csv.writer(f)
        w.writerow(["window", "time", "A_ux", "A_uy"])
        for n in range(201):
            w.writerow([n, 0.01 * n, q["ux_A"], q["uy_A"]])
    with open(folder / "fluid.forces.csv", "w", newline="") as f:
        w = csv.writer(f)
        w.writerow(["window", "time", "fx", "fy"])
        for n in range(201):
            w.writerow([n, 0.01 * n, q["drag"], q["lift"]])


with tempfile.TemporaryDirectory() as tmp:
    tmp = pathlib.Path(tmp)
    (tmp / "shared" / "reference").mkdir(parents=True)
    (tmp / "shared" / "reference" / "turek_hron.toml").write_text(
        "[results.FSI1]\n" + "".join(f"{k} = {v!r}\n" for k, v in REF.items()))
    env = dict(os.environ, PARTITA_SHARED=str(tmp / "shared"))
    for label, spacings in (("ratio 2", (0.01, 0.005, 0.0025)), ("ratios 2.4, 2", (0.012, 0.005, 0.0025))):
        args = []
        for k, h in enumerate(spacings):
            run = tmp / label.replace(" ", "_").replace(",", "") / f"g{k}"
            write_run(run, h, k)
            args.append(f"{h}={run}")
        out = tmp / f"{label.replace(' ', '_').replace(',', '')}.csv"
        r = subprocess.run([sys.executable, str(script), "--test", "FSI1", *args, "--csv", str(out)],
                           capture_output=True, text=True, env=env)
        check(r.returncode == 0, f"{label}: exit 0 ({r.stderr.strip()})")
        if r.returncode != 0:
            continue
        ext = {row["quantity"]: row for row in csv.DictReader(open(out)) if row["run"] == "extrapolated"}
        for key, p in ORDER.items():
            got = float(ext[key]["order"])
            check(abs(got - p) < 1e-6, f"{label}: {key} observed order {got:.9f} = {p}")
            rel = abs(float(ext[key]["value"]) - REF[key]) / REF[key]
            check(rel < 1e-9, f"{label}: {key} extrapolated to the reference ({rel:.1e})")
        check(ext["lift"]["order"].startswith("oscillatory") and ext["lift"]["value"] == "nan",
              f"{label}: lift called oscillatory, not extrapolated ({ext['lift']['order']})")
    r = subprocess.run([sys.executable, str(script), "--test", "FSI1", f"0.01={tmp}/x", f"0.005={tmp}/y"],
                       capture_output=True, text=True, env=env)
    check(r.returncode == 2 and "at least three" in r.stderr, f"two grids: exit 2 ({r.stderr.strip()})")
    r = subprocess.run([sys.executable, str(script), "--test", "FSI1", f"{tmp}/x", "a", "b"],
                       capture_output=True, text=True, env=env)
    check(r.returncode == 2 and "is not H=RUN_DIR" in r.stderr, f"no H=: exit 2 ({r.stderr.strip()})")

print(f"{len(failures)} failed")
sys.exit(1 if failures else 0)
