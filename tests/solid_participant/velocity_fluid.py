#!/usr/bin/python3
"""A stand-in "fluid" for the finite-element solid's IFEM mode: it prescribes the velocity at the
solid's nodes, v = acceleration * t_{n+1} (a rigid translation with constant acceleration, from
rest), and takes the interaction force the solid returns.

Settings (participants.fluid.settings):
  points_file   CSV "x,y" per solid node, in the solid's order (written by the test)
  acceleration  [ax, ay], m/s^2
"""
import os
import sys
import tomllib

try:  # the package (pip install ./interfaces/python), else the copy in this source tree
    import partita_participant  # noqa: F401
except ModuleNotFoundError:
    sys.path.insert(0, os.path.join(os.path.dirname(__file__), "..", "..", "interfaces", "python"))
from partita_participant import Participant  # noqa: E402

KEYS = {"points_file", "acceleration"}


def main():
    name = os.environ.get("PARTITA_NAME", "fluid")
    with Participant.from_environment(name) as p:
        with open(os.environ["PARTITA_SETTINGS"], "rb") as f:
            s = tomllib.load(f)
        unknown = set(s) - KEYS
        if unknown:
            raise ValueError(f"unknown keys {sorted(unknown)}; accepted: {sorted(KEYS)}")
        with open(s["points_file"]) as f:
            points = [[float(x) for x in line.split(",")] for line in f if line.strip()]
        ax, ay = s["acceleration"]
        p.add_mesh("solid", 2, [c for xy in points for c in xy])
        p.write("velocity", [0.0, 0.0] * len(points))
        p.initialize()
        while p.ongoing():
            t1 = p.time() + p.window_size()
            p.read("force")
            p.write("velocity", [ax * t1, ay * t1] * len(points))
            p.advance(p.window_size())
        p.finalize()
    return 0


if __name__ == "__main__":
    sys.exit(main())
