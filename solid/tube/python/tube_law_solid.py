#!/usr/bin/python3
"""A tube-law wall written in Python: a participant from outside the C++ code base.

It needs nothing from Partita but its wire protocol (interfaces/PROTOCOL.md, implemented in
interfaces/python/partita_participant.py) and pyzmq. Physics as solid/tube (tube law, no wall
inertia; Degroote et al. 2008):
    A = A0 ((p0 - 2 c^2) / (p - 2 c^2))^2,   c^2 = E h / (2 rho_f r0),   A0 = pi r0^2
Use it in a case with  participants.solid.program = "<path to this file>".
"""
import math
import os
import sys
import tomllib

here = os.path.dirname(os.path.abspath(__file__))
sys.path.insert(0, os.path.join(here, "..", "..", "..", "interfaces", "python"))
from partita_participant import Participant  # noqa: E402

KEYS = {"model", "length", "cells", "r0", "young_modulus", "wall_thickness", "fluid_density", "p0"}


def main():
    name = os.environ.get("PARTITA_NAME", "solid")
    with Participant.from_environment(name) as p:
        with open(os.environ["PARTITA_SETTINGS"], "rb") as f:
            s = tomllib.load(f)
        unknown = set(s) - KEYS
        if unknown:
            raise ValueError(f"{os.environ['PARTITA_SETTINGS']}: unknown keys {sorted(unknown)}; "
                             f"accepted: {sorted(KEYS)}")
        if s.get("model", "tube-law") != "tube-law":
            raise ValueError("tube_law_solid.py implements model = \"tube-law\" only")
        n, length = int(s["cells"]), float(s["length"])
        r0, e = float(s["r0"]), float(s["young_modulus"])
        h, rho, p0 = float(s.get("wall_thickness", 1.0)), float(s.get("fluid_density", 1.0)), \
            float(s.get("p0", 0.0))
        c2 = e * h / (2.0 * rho * r0)
        a0 = math.pi * r0 * r0

        def area(pressure):
            out = []
            for i, pi in enumerate(pressure):
                if pi >= 2.0 * c2:
                    raise ValueError(f"pressure exceeds the tube law's range: p = {pi:g} at cell {i}"
                                     f" is not below 2 c^2 = {2 * c2:g}")
                out.append(a0 * ((p0 - 2.0 * c2) / (pi - 2.0 * c2)) ** 2)
            return out

        p.add_mesh("tube", 1, [(i + 0.5) * length / n for i in range(n)])
        p.write("area", [a0] * n)
        p.initialize()
        while p.ongoing():
            p.write("area", area(list(p.read("pressure"))))  # stateless: checkpoints are no-ops
            p.advance(p.window_size())
        p.finalize()
    return 0


if __name__ == "__main__":
    try:
        sys.exit(main())
    except Exception as e:  # reported to the coupler by the context manager already
        print(f"tube_law_solid.py: {e}", file=sys.stderr)
        sys.exit(1)
