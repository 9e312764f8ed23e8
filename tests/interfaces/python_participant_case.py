"""Driven by test_python_participant.cpp: a Python solid on the Partita wire.

Modes: `run` plays an implicit solid (displacement = 0.5 * force + i) and checks the checkpoint
calls it was asked for; `typo` writes a misspelt field and expects initialize() to refuse it;
`early` fails before its handshake and reports it; `fuzz` checks the decoder on hostile frames.
"""
import sys

import partita_participant as pp

TUBE = [0.0, 1.0, 2.0, 3.0]


def run():
    saves = restores = commits = 0
    with pp.Participant.from_environment("solid") as p:
        p.add_mesh("tube", 1, TUBE)
        p.write("displacement", [0.0] * 4)
        p.initialize()
        assert [s[0] for s in p.reads()] == ["force"], p.reads()
        while p.ongoing():
            if p.requires_writing_checkpoint():
                saves += 1
            f = p.read("force")
            p.write("displacement", [0.5 * f[i] + i for i in range(4)])
            p.advance(p.window_size())
            if p.requires_reading_checkpoint():
                restores += 1
            elif p.window_complete():
                commits += 1
        p.finalize()
    print("saves=%d restores=%d commits=%d" % (saves, restores, commits))
    return 0 if (saves, restores, commits) == (3, 3, 3) else 3


def typo():
    p = pp.Participant.from_environment("solid")
    p.add_mesh("tube", 1, TUBE)
    p.write("displacment", [0.0] * 4)
    try:
        p.initialize()
    except pp.PartitaError as e:
        print(e)
        p.close()
        return 0 if "did you mean `displacement`?" in str(e) else 4
    return 5


def fuzz():
    """Every truncation and random byte flips of valid frames: only ProtocolError may escape."""
    import random
    import struct
    samples = [
        pp.encode(pp.STEP, struct.pack("<IQId", 5, 3, 1, 0.3) + struct.pack("<I", 2)
                  + pp._pack_field("a", 1, [1, 2, 3]) + pp._pack_field("b", 2, [1, 2, 3, 4])),
        pp.encode(pp.WELCOME, struct.pack("<ddQI", 0.1, 1, 10, 1) + struct.pack("<I", 1)
                  + pp._pack_str("f") + pp._pack_str("m") + struct.pack("<II", 1, 0)),
        pp.encode(pp.ERROR, struct.pack("<I", 9) + pp._pack_str("boom")),
        pp.encode(pp.BYE, b""),
    ]
    rng = random.Random(20261212)
    rejected = 0
    for s in samples:
        pp.decode(s)
        cuts = [s[:n] for n in range(len(s))]
        cuts += [s[:8] + struct.pack("<Q", n - 16) + s[16:n] for n in range(16, len(s))]
        flips = []
        for _ in range(1000):
            b = bytearray(s)
            for _ in range(rng.randint(1, 3)):
                b[rng.randrange(16 if len(b) > 16 else 0, len(b))] = rng.randrange(256)
            flips.append(bytes(b))
        for frame in cuts + flips:
            try:
                pp.decode(frame)
            except pp.ProtocolError:
                rejected += 1
    print("rejected=%d" % rejected)
    return 0 if rejected > 1000 else 6


def early():
    p = pp.Participant.from_environment("solid")
    p.report_error("solid settings: Young's modulus E = -1 Pa must be positive")
    p.close()
    return 0


if __name__ == "__main__":
    sys.exit({"run": run, "typo": typo, "early": early, "fuzz": fuzz}[sys.argv[1]]())
