#!/usr/bin/python3
"""A rigid body as the partner of partita-fluid2d in a coupled run (tests/fluid_participant).

It declares the fluid's own interface points (waits for <run>/fluid.interface.csv, which the
fluid writes before its handshake) and moves all of them alike.

Settings (participants.body.settings):
  mode        "prescribed": displacement d(t) = amplitude (1 - cos(2 pi frequency t)) and its
                            velocity, at the end of each window (starts at rest at the reference);
              "spring":     m x'' + k x = F_fluid (F_fluid the sum of the fluid's point forces, the
                            window average), the trapezoidal rule on one window:
                              m (v1 - v0) / W = F - k (x0 + x1) / 2,   x1 = x0 + W (v0 + v1) / 2,
                            from rest at x = x0 (x measured from the spring's equilibrium);
                            writes displacement = x - x0, measured from the start, so the fluid
                            body must be centred at x0 (its reference is where the body starts:
                            before the first window the fluid is at rest at its reference);
              "force":      writes a constant `force` per point (on the fluid), reads `velocity`.
  amplitude   [ax, ay] m;  frequency  Hz          (prescribed)
  mass        kg/m;  stiffness  N/m^2;  x0  [x, y] m   (spring)
  force       [fx, fy] N/m per point                 (force)
  writes      fields written (default: ["velocity", "displacement"], force mode ["force"])
  components  per point of what it writes (default 2; 1 only to test the fluid's refusal)
  nan_at      point index whose first written value is NaN from window 1 on (to test the
              refusal); -1 = never
  fluid       name of the fluid participant, whose <run>/<fluid>.interface.csv gives the points
              (default "fluid")
"""
import math
import os
import sys
import time
import tomllib

try:  # the package (pip install ./interfaces/python), else the copy in this source tree
    import partita_participant  # noqa: F401
except ModuleNotFoundError:
    sys.path.insert(0, os.path.join(os.path.dirname(__file__), "..", "..", "interfaces", "python"))
from partita_participant import Participant, StateReader, StateWriter  # noqa: E402

KEYS = {"mode", "amplitude", "frequency", "mass", "stiffness", "x0", "force", "writes",
        "components", "nan_at", "fluid"}


def fluid_points(name, timeout=120.0):
    path = os.path.join(os.environ.get("PARTITA_RUN_DIR", "."), name + ".interface.csv")
    deadline = time.monotonic() + timeout
    while not os.path.exists(path):
        if time.monotonic() > deadline:
            raise RuntimeError(f"{path} did not appear within {timeout} s")
        time.sleep(0.02)
    with open(path) as f:
        next(f)
        return [[float(x) for x in line.split(",")[:2]] for line in f if line.strip()]


def main():
    name = os.environ.get("PARTITA_NAME", "body")
    with Participant.from_environment(name) as p:
        with open(os.environ["PARTITA_SETTINGS"], "rb") as f:
            s = tomllib.load(f)
        unknown = set(s) - KEYS
        if unknown:
            raise ValueError(f"unknown keys {sorted(unknown)}; accepted: {sorted(KEYS)}")
        mode = s.get("mode", "prescribed")
        if mode not in ("prescribed", "spring", "force"):
            raise ValueError(f"mode = {mode!r}: accepted prescribed, spring, force")
        pts = fluid_points(s.get("fluid", "fluid"))
        n = len(pts)
        ncomp = int(s.get("components", 2))
        writes = s.get("writes", ["force"] if mode == "force" else ["velocity", "displacement"])
        nan_at = int(s.get("nan_at", -1))
        p.add_mesh("interface", 2, [c for xy in pts for c in xy])
        for w in writes:
            p.write(w, [0.0] * (ncomp * n))
        p.declare_restartable()
        p.initialize()
        # State at the start of the window: x, v (spring).
        x0 = [float(c) for c in s.get("x0", [0.0, 0.0])]
        x = list(x0)
        v = [0.0, 0.0]
        if p.restarted():
            r = StateReader(p.restored_state(), "rigid_body.py state")
            x = r.get_doubles(2)
            v = r.get_doubles(2)
            r.expect_end()
        saved = (x[:], v[:])
        while p.ongoing():
            if p.requires_saving_state():
                w = StateWriter()
                w.put_doubles(x)
                w.put_doubles(v)
                p.save_state(w.bytes())
            if p.requires_writing_checkpoint():
                saved = (x[:], v[:])
            W = p.window_size()
            t1 = p.time() + W
            if mode == "prescribed":
                a = s["amplitude"]
                om = 2.0 * math.pi * s["frequency"]
                d1 = [ai * (1.0 - math.cos(om * t1)) for ai in a]
                v1 = [ai * om * math.sin(om * t1) for ai in a]
            elif mode == "spring":
                fl = p.read("force")
                F = [sum(fl[0::2]), sum(fl[1::2])]
                m, k = float(s["mass"]), float(s["stiffness"])
                d1, v1 = [0.0, 0.0], [0.0, 0.0]
                for c in range(2):
                    # m (v1 - v0)/W = F - k (x0 + x1)/2 with x1 = x0 + W (v0 + v1)/2
                    rhs = m * v[c] + W * (F[c] - k * x[c] - 0.25 * k * W * v[c])
                    v1[c] = rhs / (m + 0.25 * k * W * W)
                    d1[c] = x[c] + 0.5 * W * (v[c] + v1[c])
            if mode == "force":
                p.read("velocity")
                out = {"force": list(s["force"]) * n}
            else:
                # spring: x1 = d1 is the position from the equilibrium, written from the start x0
                disp = d1 if mode == "prescribed" else [d1[c] - x0[c] for c in range(2)]
                out = {"velocity": v1 * n, "displacement": disp * n}
            for w in writes:
                vals = out[w] if ncomp == 2 else out[w][0::2]
                if nan_at >= 0 and p.window() >= 1:
                    vals = list(vals)
                    vals[ncomp * nan_at] = float("nan")
                p.write(w, vals)
            p.advance(W)
            if p.requires_reading_checkpoint():
                x, v = saved[0][:], saved[1][:]
            elif mode == "spring":
                x, v = d1, v1
        p.finalize()
    return 0


if __name__ == "__main__":
    sys.exit(main())
