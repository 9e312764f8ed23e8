#!/usr/bin/python3
"""tools/fsi_stats.py on synthetic run folders with known frequency, means and amplitudes.

    /usr/bin/python3 tests/tools/test_fsi_stats.py --source REPO

u_y(A) = 1e-3 + 0.035 sin(2 pi 5.5 t), u_x(A) = -3e-3 + 2.7e-3 cos(2 pi 11 t), drag = 460 +
28 cos(2 pi 11 t), lift = 2 + 150 sin(2 pi 5.5 t + 0.3), sampled every 1e-4 s over 2 s: the
script must return them to the sampling's accuracy (an extremum between samples is missed by
at most 1 - cos(pi f dt) ~ 1.5e-5 relative at 11 Hz; the crossing interpolation is linear).
The reference comes from a synthetic turek_hron.toml through PARTITA_SHARED. Also: exit status
2 naming the problem for a missing file and for a run with fewer than two whole periods.

`--force stress` (the flag's force from the traction in interface.h5 on its moved outline): a
rectangle outline under a uniform traction (q, p) and a uniform stretch e in x must give the
force (q, p) times the stretched perimeter 2 (L (1 + e) + H) to round-off (the projection of a
linear displacement onto straight segments is exact); on the periodic run a flag stress lift of
80 sin(...) in place of its forcing lift of 100 sin(...) must give a lift amplitude of 130.
"""
import argparse
import csv
import math
import os
import pathlib
import shutil
import subprocess
import sys
import tempfile

import h5py
import numpy as np

ap = argparse.ArgumentParser()
ap.add_argument("--source", required=True)
a = ap.parse_args()
script = pathlib.Path(a.source) / "tools" / "fsi_stats.py"
failures = []


def check(cond, what):
    print(("ok   " if cond else "FAIL ") + what)
    if not cond:
        failures.append(what)


CASE = ("[participants.fluid.settings]\n[[participants.fluid.settings.body]]\nshape = \"circle\"\n"
        "[[participants.fluid.settings.body]]\nshape = \"polygon\"\ncoupling = \"velocity\"\n")


def rectangle(n, length=0.35, height=0.02, x0=0.25, y0=0.19):
    """n points per side of a closed rectangle outline, counter-clockwise."""
    s = np.arange(n) / n
    sides = [np.c_[x0 + length * s, y0 + 0 * s], np.c_[x0 + length + 0 * s, y0 + height * s],
             np.c_[x0 + length * (1 - s), y0 + height + 0 * s], np.c_[x0 + 0 * s, y0 + height * (1 - s)]]
    return np.vstack(sides)


def write_interface(folder, t, traction, stretch):
    """interface.h5 as the coupler writes it: traction (per time, uniform) on a 4-per-side fluid
    outline, a displacement stretching x by `stretch` (per time) on a 9-per-side solid outline."""
    xf, xs = rectangle(4), rectangle(9)
    with h5py.File(folder / "interface.h5", "w") as h5:
        h5["time"] = np.asarray(t)[:, None]
        h5["mesh/fluid"], h5["mesh/solid"] = xf, xs
        h5["fields/traction"] = np.tile(traction, (1, len(xf)))
        d = np.zeros((len(t), len(xs), 2))
        d[:, :, 0] = np.asarray(stretch)[:, None] * (xs[:, 0] - 0.25)[None, :]
        h5["fields/displacement"] = d.reshape(len(t), -1)
    (folder / "case.toml").write_text(CASE)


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
        w.writerow(["window", "time", "body1_fx", "body1_fy", "body2_fx", "body2_fy", "fx", "fy"])
        for k in range(n + 1):
            t = k * dt
            fx = 460 + 28 * math.cos(2 * math.pi * 11 * t)
            fy = 2 + 150 * math.sin(2 * math.pi * 5.5 * t + 0.3)
            flag_fy = 100 * math.sin(2 * math.pi * 5.5 * t + 0.3)
            w.writerow([k, t, fx - 60, fy - flag_fy, 60, flag_fy, fx, fy])
    # The flag's stress force: 80 sin(...) up, 60 N/m along x, on an outline that does not move.
    t = np.arange(n + 1) * dt
    perimeter = 2 * (0.35 + 0.02)
    fy = 80 * np.sin(2 * np.pi * 5.5 * t + 0.3) / perimeter
    write_interface(folder, t, np.c_[np.full_like(t, 60 / perimeter), fy], np.zeros_like(t))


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
    r = subprocess.run([sys.executable, str(script), str(tmp / "run"), "--test", "FSI3", "--from",
                        "0.2", "--to", "1.0"], capture_output=True, text=True, env=env)
    last = float(r.stdout.split(" s;")[0].split(" to ")[-1]) if r.returncode == 0 else 99.0
    check(r.returncode == 0 and last <= 1.0 and last > 1.0 - 1 / 5.5,
          f"--to 1.0: the last whole period ends by t = 1 s ({last:g}; {r.stderr.strip()})")
    r = subprocess.run([sys.executable, str(script), str(tmp / "run"), "--test", "FSI3", "--force",
                        "stress", "--csv", str(tmp / "stress.csv")],
                       capture_output=True, text=True, env=env)
    check(r.returncode == 0, f"--force stress: exit 0 ({r.stderr.strip()})")
    if r.returncode == 0:
        rows = {row["quantity"]: row for row in csv.DictReader(open(tmp / "stress.csv"))}
        for q, want in [("lift_amplitude", 130.0), ("drag_mean", 460.0), ("uy_A_amplitude", 0.035)]:
            v = float(rows[q]["value"])
            check(abs(v / want - 1) < 1e-4, f"--force stress: {q} {v:.6g} = {want:g}")
    sys.path.insert(0, str(script.parent))
    import fsi_stats  # noqa: E402
    one = tmp / "stretched"
    one.mkdir()
    with open(one / "fluid.forces.csv", "w") as f:
        f.write("window,time,body1_fx,body1_fy,body2_fx,body2_fy,fx,fy\n"
                "0,0.1,1,2,5,5,6,7\n1,0.2,1,2,5,5,6,7\n")
    write_interface(one, [0.1, 0.2], np.array([[3.0, -4.0], [3.0, -4.0]]), [0.0, 0.1])
    got = fsi_stats.stress_forces(one)
    for k, e in enumerate([0.0, 0.1]):
        per = 2 * (0.35 * (1 + e) + 0.02)
        err = max(abs(got["fx"][k] - (1 + 3 * per)), abs(got["fy"][k] - (2 - 4 * per)))
        check(err < 1e-12, f"stress force on an outline stretched by {e}: error {err:.1e}")
    shutil.copytree(tmp / "run", tmp / "no_record")
    (tmp / "no_record" / "interface.h5").unlink()
    r = subprocess.run([sys.executable, str(script), str(tmp / "no_record"), "--test", "FSI3", "--force",
                        "stress"], capture_output=True, text=True, env=env)
    check(r.returncode == 2 and "interface.h5" in r.stderr,
          f"--force stress without interface.h5: exit 2 ({r.stderr.strip()})")
    r = subprocess.run([sys.executable, str(script), str(tmp / "nothing"), "--test", "FSI3"],
                       capture_output=True, text=True, env=env)
    check(r.returncode == 2 and "no file" in r.stderr, f"missing run: exit 2 ({r.stderr.strip()})")
    write_run(tmp / "short", 0.3)
    r = subprocess.run([sys.executable, str(script), str(tmp / "short"), "--test", "FSI3"],
                       capture_output=True, text=True, env=env)
    check(r.returncode == 2 and "fewer than two whole periods" in r.stderr,
          f"short run: exit 2 ({r.stderr.strip()})")

print(f"{9 + 3 + 4 + 3 + 1 - len(failures)} passed, {len(failures)} failed")
sys.exit(1 if failures else 0)
