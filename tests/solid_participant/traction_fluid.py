#!/usr/bin/python3
"""A stand-in "fluid" for the finite-element solid's Dirichlet-Neumann tests: it applies a known
traction on the solid's interface points instead of solving a flow.

Settings (participants.fluid.settings):
  points_file     CSV "x,y" per interface point, in the solid's order (the test writes it from
                  the same mesh), so both declare identical points; "" (the case's default):
                  wait for the solid's own <run>/solid.interface.csv (x, y, weight, nx, ny)
  mode            "constant": t = traction in every window;
                  "spring":   t = traction - stiffness (u - u_ref(t_{n+1})), u the solid's
                  displacement of this iteration and u_ref a row of reference_file (the solid's
                  standalone response to the constant traction), so the coupled fixed point is
                  exactly the standalone response while every iteration depends on u
  traction        [tx, ty], Pa
  stiffness       Pa/m
  reference_file  CSV, row n = u_ref at the end of window n (point-major x0 y0 x1 y1 ...)
  components      of the traction it writes (default 2; 1 only to test the solid's refusal)
  field           the name it writes: "traction" (default) or "force" (then `traction` holds
                  the nodal force, N/m, every point gets, for participant.reads = "force")
"""
import os
import sys
import time
import tomllib

try:  # the package (pip install ./interfaces/python), else the copy in this source tree
    import partita_participant  # noqa: F401
except ModuleNotFoundError:
    sys.path.insert(0, os.path.join(os.path.dirname(__file__), "..", "..", "interfaces", "python"))
from partita_participant import Participant, StateWriter  # noqa: E402

KEYS = {"points_file", "mode", "traction", "stiffness", "reference_file", "components", "field"}


def read_rows(path):
    with open(path) as f:
        return [[float(x) for x in line.split(",")] for line in f if line.strip()]


def solid_points(timeout=120.0):
    """The points partita-solid declares, from the file it writes before its handshake."""
    path = os.path.join(os.environ.get("PARTITA_RUN_DIR", "."), "solid.interface.csv")
    deadline = time.monotonic() + timeout
    while not os.path.exists(path):
        if time.monotonic() > deadline:
            raise RuntimeError(f"{path} did not appear within {timeout} s: is the solid "
                               "partita-solid, named `solid` in the case?")
        time.sleep(0.05)
    with open(path) as f:
        next(f)  # header
        return [[float(x) for x in line.split(",")[:2]] for line in f if line.strip()]


def main():
    name = os.environ.get("PARTITA_NAME", "fluid")
    with Participant.from_environment(name) as p:
        with open(os.environ["PARTITA_SETTINGS"], "rb") as f:
            s = tomllib.load(f)
        unknown = set(s) - KEYS
        if unknown:
            raise ValueError(f"unknown keys {sorted(unknown)}; accepted: {sorted(KEYS)}")
        points = read_rows(s["points_file"]) if s.get("points_file") else solid_points()
        n = len(points)
        coords = [c for xy in points for c in xy]
        tx, ty = s["traction"]
        base = ([tx, ty] if s.get("components", 2) == 2 else [ty]) * n
        mode = s.get("mode", "constant")
        k = float(s.get("stiffness", 0.0))
        ref = read_rows(s["reference_file"]) if mode == "spring" else None
        field = s.get("field", "traction")
        p.add_mesh("interface", 2, coords)
        p.write(field, base)
        p.declare_restartable()  # stateless: its restart state is only the window it was saved at
        p.initialize()
        while p.ongoing():
            if p.requires_saving_state():
                w = StateWriter()
                w.put_u64(p.window())
                p.save_state(w.bytes())
            if mode == "spring":
                u = p.read("displacement")
                r = ref[p.window()]
                t = [base[i] - k * (u[i] - r[i]) for i in range(len(base))]
            else:
                t = base
            p.write(field, t)
            p.advance(p.window_size())
        p.finalize()
    return 0


if __name__ == "__main__":
    sys.exit(main())
