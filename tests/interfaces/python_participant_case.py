"""Driven by test_python_participant.cpp: a Python solid on the Partita wire.

Modes: `run` plays an implicit solid (displacement = 0.5 * force + i) and checks the checkpoint
calls it was asked for; `typo` writes a misspelt field and expects initialize() to refuse it;
`early` fails before its handshake and reports it; `fuzz` checks the decoder on hostile frames;
`large` sends messages longer than a frame (2.4 MB), which go in several.
Protocol 2: `restart` is a restartable explicit solid (displacement = force + windows solved) that
saves and restores that count; `misuse` calls save_state() unasked, then advance() without the
asked-for state; `norestart` is not restartable and must refuse a restarted Welcome.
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


def restart():
    with pp.Participant.from_environment("solid") as p:
        p.declare_restartable()
        p.add_mesh("tube", 1, TUBE)
        p.write("displacement", [0.0] * 4)
        p.initialize()
        solved = 0.0
        if p.restarted():
            r = pp.StateReader(p.restored_state(), "participant `solid` state")
            window = r.get_u64()
            solved = r.get_double()
            r.expect_end()
            if window != p.window():
                raise pp.PartitaError("state of window %d, restarted at window %d"
                                      % (window, p.window()))
            print("restored window=%d solved=%g" % (window, solved))
        while p.ongoing():
            if p.requires_saving_state():
                w = pp.StateWriter()
                w.put_u64(p.window())
                w.put_double(solved)
                p.save_state(w.bytes())
            f = p.read("force")
            p.write("displacement", [f[i] + solved for i in range(4)])
            p.advance(p.window_size())
            solved += 1.0
        p.finalize()
    return 0


def misuse():
    with pp.Participant.from_environment("solid") as p:
        p.declare_restartable()
        p.add_mesh("tube", 1, TUBE)
        p.write("displacement", [0.0] * 4)
        p.initialize()
        try:
            p.save_state(b"x")
            return 7
        except pp.PartitaError as e:
            print(e)
        p.advance(p.window_size())
        assert p.requires_saving_state()
        try:
            p.advance(p.window_size())
        except pp.PartitaError as e:
            print(e)
            return 0
    return 8


def norestart():
    p = pp.Participant.from_environment("solid")
    p.add_mesh("tube", 1, TUBE)
    p.write("displacement", [0.0] * 4)
    try:
        p.initialize()
    except pp.PartitaError as e:
        print(e)
        p.close()
        return 0
    return 9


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
                  + pp._pack_str("f") + pp._pack_str("m") + struct.pack("<II", 1, 0)
                  + pp._pack_state(1, b"PSB1u" + bytes(8))),
        pp.encode(pp.ADVANCE, struct.pack("<dd", 0.1, 0.0) + struct.pack("<I", 1)
                  + pp._pack_field("a", 1, [1, 2]) + pp._pack_state(1, b"\x00\x01\x02")),
        pp.encode(pp.HELLO, pp._pack_str("solid") + pp._pack_str("t") + struct.pack("<I", 1)
                  + pp._pack_str("m") + struct.pack("<IQ", 1, 1) + pp._pack_f64s([0.5])
                  + struct.pack("<IQ", 0, 0) + struct.pack("<I", pp.CAN_SAVE_STATE)),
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
    # The state reader: every cut and flip of a blob raises PartitaError or reads.
    w = pp.StateWriter()
    w.put_u64(3)
    w.put_doubles([1.0, 2.0])
    w.put_string("x")
    blob = w.bytes()
    for n in range(len(blob)):
        try:
            r = pp.StateReader(blob[:n], "s")
            r.get_u64(), r.get_doubles(2), r.get_string(), r.expect_end()
            return 10
        except pp.PartitaError:
            rejected += 1
    for _ in range(2000):
        b = bytearray(blob)
        b[rng.randrange(len(b))] = rng.randrange(256)
        try:
            r = pp.StateReader(bytes(b), "s")
            r.get_u64(), r.get_doubles(), r.get_string(), r.expect_end()
        except pp.PartitaError:
            rejected += 1
    print("rejected=%d" % rejected)
    return 0 if rejected > 1000 else 6


def state():
    """Prints the hex of a sample blob, for comparison with the C++ StateWriter's."""
    w = pp.StateWriter()
    w.put_u64(42)
    w.put_double(0.1 + 0.2)
    w.put_doubles([1.0, -0.0, 5e-324, 1.0000000000000002])
    w.put_string("partita-tube-fluid")
    print(w.bytes().hex())
    try:
        r = pp.StateReader(w.bytes()[:40], "participant `fluid` state")
        r.get_u64(), r.get_double(), r.get_doubles(4)
    except pp.PartitaError as e:
        print(e)
    return 0


def early():
    p = pp.Participant.from_environment("solid")
    p.report_error("solid settings: Young's modulus E = -1 Pa must be positive")
    p.close()
    return 0


def large():
    """A mesh of 300000 points: Hello, Initial and Advance (2.4 MB each) go in frames of 1 MiB."""
    n = 300000
    with pp.Participant.from_environment("solid") as p:
        p.add_mesh("tube", 1, [float(i) for i in range(n)])
        p.write("displacement", [0.5] * n)
        p.initialize()
        while p.ongoing():
            p.write("displacement", p.read("force"))
            p.advance(p.window_size())
        p.finalize()
    return 0


if __name__ == "__main__":
    sys.exit({"run": run, "typo": typo, "early": early, "fuzz": fuzz, "restart": restart,
              "misuse": misuse, "norestart": norestart, "state": state,
              "large": large}[sys.argv[1]]())
