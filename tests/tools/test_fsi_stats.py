#!/usr/bin/python3
"""tools/fsi_stats.py on synthetic run folders with known frequency, means and amplitudes.

    /usr/bin/python3 tests/tools/test_fsi_stats.py --source REPO

u_y(A) = 1e-3 + 0.035 sin(2 pi 5.5 t), u_x(A) = -3e-3 + 2.7e-3 cos(2 pi 11 t), drag = 460 +
28 cos(2 pi 11 t), lift = 2 + 150 sin(2 pi 5.5 t + 0.3), sampled every 1e-4 s over 2 s: the
script must return them to the sampling's accuracy (an extremum between samples is missed by
at most 1 - cos(pi f dt) ~ 1.5e-5 relative at 11 Hz; the crossing interpolation is linear).
The reference comes from a synthetic turek_hron.toml through PARTITA_SHARED. Also: exit status
2 naming the problem for a missing file and for a run with fewer than two whole periods.
"""
import argparse
import csv
import math
import os
import pathlib
import subprocess
import sys
import tempfile

ap = argparse.ArgumentParser()
ap.add_argument("--source", required=True)
a = ap.parse_args()
script = pathlib.Path(a.source) / "tools" / "fsi_stats.py"
failures = []


def check(cond, what):
    print(("ok   " if cond else "FAIL ") + what)
    if not cond:
        failures.append(what)


def write_run(folder, t_end, dt=1e-4):
    folder.mkdir(parents=True)
    n = int(round(t_end / dt))
    with open(folder / "solid.points.csv", "w", newline="") as f:
        w = csv.writer(f)
        w.writerow(["window", "time", "A_ux", "A_uy"])
        for k in range(n + 1):
            t = k * dt
            w.writerow([k, t, -3e-3 + 2.7e-3 * math.cos(2 * math.pi * 11 * t),
                        1e-3 + 0.035 * math.sin(2 * math.pi * 5.5 * t)])
    with open(folder / "fluid.forces.csv", "w", newline="") as f:
        w = csv.writer(f)
        w.writerow(["window", "time", "body1_fx", "body1_fy", "fx", "fy"])
        for k in range(n + 1):
            t = k * dt
            fx = 460 + 28 * math.cos(2 * math.pi * 11 * t)
            fy = 2 + 150 * math.sin(2 * math.pi * 5.5 * t + 0.3)
            w.writerow([k, t, fx, fy, fx, fy])


with tempfile.TemporaryDirectory() as tmp:
    tmp = pathlib.Path(tmp)
    (tmp / "shared" / "reference").mkdir(parents=True)
    (tmp / "shared" / "reference" / "turek_hron.toml").write_text(
        "[results.FSI3]\nuy_A_mean = 1.0e-3\nuy_A_amplitude = 0.035\nuy_A_frequency = 5.5\n"
        "ux_A_mean = -3.0e-3\nux_A_amplitude = 2.7e-3\ndrag_mean = 460.0\n"
        "drag_amplitude = 28.0\nlift_mean = 2.0\nlift_amplitude = 150.0\n")
    env = dict(os.environ, PARTITA_SHARED=str(tmp / "shared"))
    write_run(tmp / "run", 2.0)
    r = subprocess.run([sys.executable, str(script), str(tmp / "run"), "--test", "FSI3", "--csv",
                        str(tmp / "out.csv")], capture_output=True, text=True, env=env)
    check(r.returncode == 0, f"exit 0 on a periodic run ({r.stderr.strip()})")
    if r.returncode == 0:
        rows = {row["quantity"]: row for row in csv.DictReader(open(tmp / "out.csv"))}
        for q, tol in [("uy_A_frequency", 1e-3), ("uy_A_mean", 1e-3), ("uy_A_amplitude", 1e-4),
                       ("ux_A_mean", 1e-3), ("ux_A_amplitude", 1e-3), ("drag_mean", 1e-4),
                       ("drag_amplitude", 1e-3), ("lift_mean", 1e-2), ("lift_amplitude", 1e-4)]:
            err = abs(float(rows[q]["relative_error"]))
            check(err < tol, f"{q}: relative error {err:.2e} < {tol:g}")
    r = subprocess.run([sys.executable, str(script), str(tmp / "nothing"), "--test", "FSI3"],
                       capture_output=True, text=True, env=env)
    check(r.returncode == 2 and "no file" in r.stderr, f"missing run: exit 2 ({r.stderr.strip()})")
    write_run(tmp / "short", 0.3)
    r = subprocess.run([sys.executable, str(script), str(tmp / "short"), "--test", "FSI3"],
                       capture_output=True, text=True, env=env)
    check(r.returncode == 2 and "fewer than two whole periods" in r.stderr,
          f"short run: exit 2 ({r.stderr.strip()})")

print(f"{9 + 3 - len(failures)} passed, {len(failures)} failed")
sys.exit(1 if failures else 0)
