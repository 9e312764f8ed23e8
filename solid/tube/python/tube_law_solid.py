#!/usr/bin/python3
"""A tube-law wall written in Python: a participant from outside the C++ code base.

It needs nothing from Partita but its wire protocol (interfaces/PROTOCOL.md, implemented in
interfaces/python/partita_participant.py) and pyzmq. Physics as solid/tube (tube law, no wall
inertia; Degroote et al. 2008):
    A = A0 ((p0 - 2 c^2) / (p - 2 c^2))^2,   c^2 = E h / (2 rho_f r0),   A0 = pi r0^2
Use it in a case with  participants.solid.program = "<path to this file>".
Restartable (protocol 2): it saves its committed area at the start of a checkpoint window, in the
format of the C++ wall's blob with its own tag, and refuses a blob of another program or window.
"""
import math
import os
import sys
import tomllib

try:  # the package (pip install ./interfaces/python), else the copy in this source tree
    import partita_participant  # noqa: F401
except ModuleNotFoundError:
    sys.path.insert(0, os.path.join(os.path.dirname(__file__), "..", "..", "..", "interfaces",
                                    "python"))
from partita_participant import Participant, PartitaError, StateReader, StateWriter  # noqa: E402

STATE_FORMAT = "tube_law_solid.py state 1"

KEYS = {"model", "length", "cells", "r0", "young_modulus", "wall_thickness", "fluid_density", "p0"}


def save_state(window, area):
    """The restart blob: the committed area at the start of `window`."""
    w = StateWriter()
    w.put_string(STATE_FORMAT)
    w.put_u64(window)
    w.put_doubles(area)
    return w.bytes()


def load_state(blob, window, cells):
    """The committed area saved by save_state(); PartitaError naming any mismatch."""
    what = "tube_law_solid.py restart state"
    r = StateReader(blob, what)
    fmt = r.get_string()
    if fmt != STATE_FORMAT:
        raise PartitaError(f"{what}: written as `{fmt}`, expected `{STATE_FORMAT}` (a checkpoint "
                           f"of another participant program or version)")
    saved = r.get_u64()
    if saved != window:
        raise PartitaError(f"{what}: saved at the start of window {saved}, but the coupler "
                           f"restarts at window {window} (a checkpoint file mixed up with "
                           f"another?)")
    area = r.get_doubles(cells)
    r.expect_end()
    return area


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
        committed = [a0] * n
        p.write("area", committed)
        p.declare_restartable()
        p.initialize()
        if p.restarted():
            committed = load_state(p.restored_state(), p.window(), n)
        while p.ongoing():
            if p.requires_saving_state():
                p.save_state(save_state(p.window(), committed))
            pending = area(list(p.read("pressure")))  # no memory: checkpoints are no-ops
            p.write("area", pending)
            p.advance(p.window_size())
            if p.window_complete() and not p.requires_reading_checkpoint():
                committed = pending
        p.finalize()
    return 0


if __name__ == "__main__":
    try:
        sys.exit(main())
    except Exception as e:  # reported to the coupler by the context manager already
        print(f"tube_law_solid.py: {e}", file=sys.stderr)
        sys.exit(1)
