"""Participant side of the Partita wire protocol (../PROTOCOL.md), in pure Python.

Needs pyzmq (Debian: python3-zmq); numpy is used when present (read() then returns numpy
arrays), otherwise plain lists. Install it with pip from the source tree (pyproject.toml beside
this file; pyzmq from Debian is used as it is):

    python3 -m pip install --no-deps --no-build-isolation ./interfaces/python
 Same call order as the C++ partita::Participant:

    p = Participant.from_environment("solid")      # PARTITA_ENDPOINT, PARTITA_TOKEN, PARTITA_TIMEOUT
    p.add_mesh("tube", 1, coords)                  # each interface point set, point-major
    p.write("displacement", d0)                    # initial values of every written field
    p.declare_restartable()                        # optional: this program can save/restore
    p.initialize()                                 # handshake; first Step arrives
    if p.restarted(): deserialize(p.restored_state())   # continue from a checkpoint
    while p.ongoing():
        if p.requires_saving_state(): p.save_state(serialize())  # bytes, state at window start
        if p.requires_writing_checkpoint(): save_state()
        f = p.read("force"); d = solve(p.window_size(), f); p.write("displacement", d)
        p.advance(p.window_size())
        if p.requires_reading_checkpoint(): restore_state()
        elif p.window_complete(): commit()
    p.finalize()

On a solver failure call p.report_error("why") before exiting; using the participant as a context
manager (`with Participant(...) as p:`) does that for any exception leaving the block.

StateWriter / StateReader write and check the same blob format as the C++ state.hpp ("PSB1"), so a
Python participant's restart state is as well checked as a C++ one's.
"""

import array
import math
import os
import struct
import sys
import time as _time

import zmq

try:
    import numpy as _np
except ImportError:  # numpy is optional
    _np = None

# The Partita release this module belongs to (pyproject.toml reads it; tests/interfaces checks it
# against the C++ project's version). The wire protocol's own version is VERSION below.
__version__ = "0.1.0"

MAGIC = 0x41545250  # bytes "PRTA"
VERSION = 3  # wire protocol version (PROTOCOL.md, header)
HEADER_BYTES = 16
DEFAULT_MAX_MESSAGE_BYTES = 1 << 30  # 1 GiB, as the C++ side
FRAME_BYTES = 1 << 20  # largest frame the coupler accepts; longer messages go in several
LINGER_MS = 1000  # time a last Error/Finalize may take to leave at close

HELLO, WELCOME, INITIAL, ADVANCE, STEP, FINALIZE, BYE, ERROR = range(1, 9)
TYPE_NAMES = {1: "Hello", 2: "Welcome", 3: "Initial", 4: "Advance", 5: "Step", 6: "Finalize",
              7: "Bye", 8: "Error"}

ONGOING, WINDOW_COMPLETE, WRITE_CHECKPOINT, READ_CHECKPOINT, SAVE_STATE = 1, 2, 4, 8, 16
KNOWN_FLAGS = ONGOING | WINDOW_COMPLETE | WRITE_CHECKPOINT | READ_CHECKPOINT | SAVE_STATE
CAN_SAVE_STATE = 1  # Hello capability bit: this participant answers SAVE_STATE (restartable)

ERROR_CODES = {1: "BadMagic", 2: "VersionMismatch", 3: "BadToken", 4: "UnknownType",
               5: "Truncated", 6: "Oversized", 7: "Unexpected", 8: "FieldMismatch",
               9: "CouplingFailed", 10: "ParticipantFailed", 11: "Malformed"}
CODE = {name: code for code, name in ERROR_CODES.items()}


class PartitaError(Exception):
    """A user error: wrong field name or size, calls out of order."""


class CommunicationError(PartitaError):
    """The coupler refused us, stopped the run, timed out or sent something undecodable."""


class ProtocolError(CommunicationError):
    def __init__(self, code, text):
        super().__init__(text)
        self.code = code


# --- codec -----------------------------------------------------------------------------------

def _pack_str(s):
    b = s.encode("utf-8")
    return struct.pack("<I", len(b)) + b


def _pack_f64s(values):
    if _np is not None:
        return _np.ascontiguousarray(values, dtype="<f8").tobytes()
    a = array.array("d", values)
    if sys.byteorder == "big":
        a.byteswap()
    return a.tobytes()


def _pack_field(name, components, values):
    data = _pack_f64s(values)
    count = len(data) // 8
    return _pack_str(name) + struct.pack("<IQ", components, count) + data


def _pack_state(flag, state):
    """The u32 flag | u64 byte count | bytes section ending Welcome and Advance (protocol 2)."""
    state = bytes(state)
    if flag not in (0, 1) or (flag == 0 and state):
        raise ValueError("state flag %r with %d bytes: the flag is 0 or 1, and 0 carries no state"
                         % (flag, len(state)))
    return struct.pack("<IQ", flag, len(state)) + state


def encode(mtype, body):
    return struct.pack("<IHHQ", MAGIC, VERSION, mtype, len(body)) + body


class _Reader:
    """Bounds-checked reads of one body; every error names the message and the offset."""

    def __init__(self, frame, mtype, max_bytes):
        self.buf = memoryview(frame)
        self.pos = HEADER_BYTES
        self.mtype = mtype
        self.max = max_bytes

    def fail(self, code, text):
        raise ProtocolError(code, "%s message: %s" % (TYPE_NAMES[self.mtype], text))

    def take(self, n, what):
        left = len(self.buf) - self.pos
        if n > left:
            self.fail(CODE["Truncated"], "%s needs %d bytes at byte %d but only %d are left"
                      % (what, n, self.pos, left))
        at = self.pos
        self.pos += n
        return self.buf[at:at + n]

    def claim(self, n, unit, what, unit_name):
        left = len(self.buf) - self.pos
        if n > (self.max - HEADER_BYTES) // unit:
            self.fail(CODE["Oversized"], "%s claims %d %s, more than the message size limit of %d "
                      "bytes allows" % (what, n, unit_name, self.max))
        if n > left // unit:
            self.fail(CODE["Truncated"], "%s claims %d %s but only %d bytes are left at byte %d"
                      % (what, n, unit_name, left, self.pos))

    def u32(self, what):
        return struct.unpack("<I", self.take(4, what))[0]

    def u64(self, what):
        return struct.unpack("<Q", self.take(8, what))[0]

    def f64(self, what):
        return struct.unpack("<d", self.take(8, what))[0]

    def string(self, what):
        n = self.u32(what)
        self.claim(n, 1, what, "bytes")
        raw = bytes(self.take(n, what))
        try:
            return raw.decode("utf-8")
        except UnicodeDecodeError:
            self.fail(CODE["Malformed"], "%s is not valid UTF-8" % what)

    def blob(self, what):
        n = self.u64(what)
        self.claim(n, 1, what, "bytes")
        return bytes(self.take(n, what))

    def state(self, what):
        flag = self.u32(what)
        if flag > 1:
            self.fail(CODE["Malformed"], "%s is %d (accepted: 0, 1)" % (what, flag))
        state = self.blob("state byte count")
        if flag == 0 and state:
            self.fail(CODE["Malformed"], "%s is 0 but a state of %d bytes follows"
                      % (what, len(state)))
        return flag, state

    def count(self, min_bytes, what):
        n = self.u32(what)
        self.claim(n, min_bytes, what, "elements")
        return n

    def f64s(self, n, what):
        self.claim(n, 8, what, "doubles")
        raw = self.take(8 * n, what)
        if _np is not None:
            return _np.frombuffer(raw, dtype="<f8").astype(float)
        a = array.array("d")
        a.frombytes(bytes(raw))
        if sys.byteorder == "big":
            a.byteswap()
        return a.tolist()

    def field(self, index):
        name = self.string("field #%d name" % index)
        components = self.u32("field `%s` components" % name)
        n = self.u64("field `%s` value count" % name)
        if components == 0:
            self.fail(CODE["Malformed"], "field `%s`: components is 0" % name)
        if n % components:
            self.fail(CODE["Malformed"], "field `%s`: value count %d is not a multiple of %d "
                      "components" % (name, n, components))
        return name, components, self.f64s(n, "field `%s` value count" % name)

    def fields(self):
        n = self.count(16, "field count")
        return [self.field(i + 1) for i in range(n)]

    def specs(self, what):
        n = self.count(12, what + " count")
        out = []
        for i in range(n):
            name = self.string("%s #%d name" % (what, i + 1))
            mesh = self.string("%s `%s` mesh" % (what, name))
            components = self.u32("%s `%s` components" % (what, name))
            if components == 0:
                self.fail(CODE["Malformed"], "%s `%s`: components is 0" % (what, name))
            out.append((name, mesh, components))
        return out


def decode(frame, max_message_bytes=DEFAULT_MAX_MESSAGE_BYTES):
    """Decodes one frame into (type, dict); raises ProtocolError naming what is wrong."""
    frame = bytes(frame)
    if len(frame) > max_message_bytes:
        raise ProtocolError(CODE["Oversized"], "frame of %d bytes exceeds the message size limit "
                            "of %d bytes" % (len(frame), max_message_bytes))
    if frame[:4] != struct.pack("<I", MAGIC)[:len(frame[:4])]:
        raise ProtocolError(CODE["BadMagic"], "bad magic: not a Partita message")
    if len(frame) < HEADER_BYTES:
        raise ProtocolError(CODE["Truncated"], "frame of %d bytes is shorter than the 16-byte "
                            "header" % len(frame))
    _, version, mtype, body = struct.unpack_from("<IHHQ", frame, 0)
    if version != VERSION:
        raise ProtocolError(CODE["VersionMismatch"], "peer speaks Partita wire version %d, this "
                            "side speaks version %d" % (version, VERSION))
    if mtype not in TYPE_NAMES:
        raise ProtocolError(CODE["UnknownType"], "unknown message type %d" % mtype)
    have = len(frame) - HEADER_BYTES
    if body > max_message_bytes - HEADER_BYTES:
        raise ProtocolError(CODE["Oversized"], "header claims a body of %d bytes, more than the "
                            "message size limit allows" % body)
    if body != have:
        code = CODE["Truncated"] if body > have else CODE["Malformed"]
        raise ProtocolError(code, "%s message: header claims a body of %d bytes but the frame "
                            "holds %d" % (TYPE_NAMES[mtype], body, have))
    r = _Reader(frame, mtype, max_message_bytes)
    if mtype == WELCOME:
        m = {"window_size": r.f64("window size"), "end_time": r.f64("end time"),
             "windows": r.u64("window count"), "implicit": r.u32("implicit flag")}
        m["reads"] = r.specs("read")
        m["writes"] = r.specs("write")
        m["restarted"], m["state"] = r.state("restarted flag")
    elif mtype == STEP:
        m = {"flags": r.u32("flags"), "window": r.u64("window"),
             "iteration": r.u32("iteration"), "time": r.f64("time"), "fields": r.fields()}
    elif mtype in (BYE, FINALIZE):
        m = {}
    elif mtype == ERROR:
        m = {"code": r.u32("error code"), "text": r.string("error text")}
    elif mtype == HELLO:
        m = {"participant": r.string("participant name"), "token": r.string("token"),
             "meshes": []}
        for i in range(r.count(28, "mesh count")):
            name = r.string("mesh #%d name" % (i + 1))
            dim = r.u32("mesh `%s` dim" % name)
            n = r.u64("mesh `%s` coordinate count" % name)
            if dim not in (1, 2, 3) or n % dim:
                r.fail(CODE["Malformed"], "mesh `%s`: dim %d with %d coordinates" % (name, dim, n))
            coords = r.f64s(n, "mesh `%s` coordinates" % name)
            cv = r.u32("mesh `%s` cell vertices" % name)
            k = r.u64("mesh `%s` cell index count" % name)
            if cv not in (0, 2, 3) or (cv == 0 and k) or (cv and k % cv):
                r.fail(CODE["Malformed"], "mesh `%s`: %d cell vertices with %d indices"
                       % (name, cv, k))
            r.claim(k, 4, "mesh `%s` cell index count" % name, "indices")
            cells = [r.u32("mesh `%s` cell index" % name) for _ in range(k)]
            if any(c >= n // dim for c in cells):
                r.fail(CODE["Malformed"], "mesh `%s`: a cell index is not one of its %d points"
                       % (name, n // dim))
            m["meshes"].append((name, dim, coords, cv, cells))
        m["capabilities"] = r.u32("capabilities")
    elif mtype == INITIAL:
        m = {"fields": r.fields()}
    else:  # ADVANCE
        m = {"dt": r.f64("dt"), "compute_seconds": r.f64("compute seconds"), "fields": r.fields()}
        m["has_state"], m["state"] = r.state("has_state flag")
    if r.pos != len(frame):
        r.fail(CODE["Malformed"], "%d trailing bytes after the last element" % (len(frame) - r.pos))
    return mtype, m


# --- participant -----------------------------------------------------------------------------

def _did_you_mean(word, names):
    import difflib
    near = difflib.get_close_matches(word, names, n=1)
    return " (did you mean `%s`?)" % near[0] if near else ""


def _quoted(names):
    return ", ".join("`%s`" % n for n in names) if names else "none"


class Participant:
    CREATED, JOINING, RUNNING, FINISHED, FAILED = range(5)

    def __init__(self, name, endpoint, token, timeout_seconds=600.0,
                 max_message_bytes=DEFAULT_MAX_MESSAGE_BYTES):
        if not name:
            raise PartitaError("Participant: the participant name is empty")
        if not endpoint:
            raise PartitaError("participant `%s`: the coupler endpoint is empty" % name)
        if not (timeout_seconds > 0 and math.isfinite(timeout_seconds)):
            raise PartitaError("participant `%s`: timeout of %r s; expected a positive number of "
                               "seconds" % (name, timeout_seconds))
        self.name, self.endpoint, self.token = name, endpoint, token
        self.timeout_seconds = float(timeout_seconds)
        self.max_message_bytes = max_message_bytes
        self._ctx = zmq.Context()
        self._sock = self._ctx.socket(zmq.DEALER)
        self._sock.setsockopt(zmq.LINGER, LINGER_MS)
        self._sock.setsockopt(zmq.MAXMSGSIZE, max_message_bytes)
        self._sock.connect(endpoint)
        self._state = self.CREATED
        self._failure = ""
        self._mesh_order, self._meshes = [], {}  # name -> (dim, coords list)
        self._cells = {}  # name -> (vertices per cell, indices), optional
        self._welcome = None
        self._written, self._received = {}, {}
        self._step = {"flags": 0, "window": 0, "iteration": 0, "time": 0.0}
        self._step_arrived = _time.monotonic()
        self._restartable = False
        self._saved = None  # save_state() bytes for the next Advance

    @classmethod
    def from_environment(cls, name):
        def need(var):
            v = os.environ.get(var, "")
            if not v:
                raise PartitaError("environment variable %s is not set: participant `%s` is meant "
                                   "to be started by `fsi run`, which sets PARTITA_ENDPOINT and "
                                   "PARTITA_TOKEN (set them by hand to start it yourself)"
                                   % (var, name))
            return v
        timeout = 600.0
        raw = os.environ.get("PARTITA_TIMEOUT", "")
        if raw:
            try:
                timeout = float(raw)
            except ValueError:
                timeout = -1.0
            if not (timeout > 0 and math.isfinite(timeout)):
                raise PartitaError("environment variable PARTITA_TIMEOUT is `%s`; expected a "
                                   "positive number of seconds, e.g. 600" % raw)
        return cls(name, need("PARTITA_ENDPOINT"), need("PARTITA_TOKEN"), timeout)

    # -- context manager: any exception leaving the block is reported to the coupler --

    def __enter__(self):
        return self

    def __exit__(self, exc_type, exc, tb):
        if exc is not None and self._state in (self.JOINING, self.RUNNING):
            self.report_error("participant `%s` failed: %s: %s"
                              % (self.name, exc_type.__name__, exc))
        self.close()
        return False

    def close(self):
        if self._state in (self.JOINING, self.RUNNING):
            self.report_error("participant `%s` stopped before finalize() (during window %d, "
                              "iteration %d)" % (self.name, self._step["window"],
                                                 self._step["iteration"]))
        self._sock.close()
        self._ctx.term()

    # -- failure handling --

    def _who(self):
        return "participant `%s`" % self.name

    def _send_error_quietly(self, code, text):
        try:
            self._send(encode(ERROR, struct.pack("<I", code) + _pack_str(text)))
        except Exception:  # the local exception carries the reason
            pass

    def _fail(self, exc_type, text, tell_coupler, code=CODE["Unexpected"]):
        if tell_coupler:
            self._send_error_quietly(code, text)
        self._state, self._failure = self.FAILED, text
        raise exc_type(text)

    def _require_usable(self, call):
        if self._state == self.FAILED:
            raise CommunicationError("%s: %s() after an earlier failure: %s"
                                     % (self._who(), call, self._failure))
        if self._state == self.FINISHED:
            raise PartitaError("%s: %s() after finalize(); the run is over" % (self._who(), call))

    def _require_running(self, call):
        self._require_usable(call)
        if self._state != self.RUNNING:
            raise PartitaError("%s: %s() before initialize(); call initialize() first"
                               % (self._who(), call))

    # -- transport --

    def _send(self, frame):
        # A message longer than FRAME_BYTES goes in frames of FRAME_BYTES, the last shorter
        # (PROTOCOL.md section 1): the coupler accepts no larger frame.
        if len(frame) <= FRAME_BYTES:
            self._sock.send(frame, copy=False)
            return
        view = memoryview(frame)
        for at in range(0, len(frame), FRAME_BYTES):
            self._sock.send(view[at:at + FRAME_BYTES], copy=True)

    def _receive(self, request, awaited):
        deadline = _time.monotonic() + self.timeout_seconds
        while True:
            left_ms = int(math.ceil((deadline - _time.monotonic()) * 1000))
            if left_ms <= 0:
                self._fail(CommunicationError,
                           "%s: no reply from the coupler at %s within %g s while waiting for %s "
                           "(the reply to %s); is the coupler running? (PARTITA_TIMEOUT sets this "
                           "limit)" % (self._who(), self.endpoint, self.timeout_seconds, awaited,
                                       request), True)
            if self._sock.poll(left_ms, zmq.POLLIN):
                break
        frames = self._sock.recv_multipart(copy=True)
        if len(frames) != 1:
            self._fail(CommunicationError, "%s: the coupler sent a message of %d frames (the "
                       "protocol uses one)" % (self._who(), len(frames)), True, CODE["Malformed"])
        try:
            mtype, m = decode(frames[0], self.max_message_bytes)
        except ProtocolError as e:
            self._fail(CommunicationError, "%s: undecodable reply from the coupler while waiting "
                       "for %s: %s" % (self._who(), awaited, e), True, e.code)
        if mtype == ERROR:
            self._fail(CommunicationError, "%s: the coupler stopped the run (%s): %s"
                       % (self._who(), ERROR_CODES.get(m["code"], "unknown"), m["text"]), False)
        if TYPE_NAMES[mtype] != awaited:
            self._fail(CommunicationError, "%s: the coupler answered %s with %s, expected %s"
                       % (self._who(), request, TYPE_NAMES[mtype], awaited), True)
        return m

    # -- checks --

    def _spec(self, specs, name):
        for s in specs:
            if s[0] == name:
                return s
        return None

    def _size(self, spec):
        dim, coords = self._meshes[spec[1]]
        return len(coords) // dim * spec[2]

    def _write_problem(self, field, size):
        names = [s[0] for s in self._welcome["writes"]]
        spec = self._spec(self._welcome["writes"], field)
        if spec is None:
            return ("%s: write() of field `%s`, which this participant does not write; it writes "
                    "%s%s" % (self._who(), field, _quoted(names), _did_you_mean(field, names)))
        want = self._size(spec)
        if size != want:
            dim, coords = self._meshes[spec[1]]
            return ("%s: write() of field `%s` with %d values; expected %d (%d points of mesh `%s` "
                    "x %d components)" % (self._who(), field, size, want, len(coords) // dim,
                                          spec[1], spec[2]))
        return ""

    def _apply_step(self, s):
        w = self._welcome
        problem = ""
        if s["flags"] & ~KNOWN_FLAGS:
            problem = "reserved Step flag bits set (flags %d)" % s["flags"]
        elif s["flags"] & SAVE_STATE and not self._restartable:
            problem = "SaveState flag to a participant that did not declare itself restartable"
        elif s["flags"] & SAVE_STATE and not s["flags"] & ONGOING:
            problem = "SaveState flag on a Step without Ongoing (no Advance follows to carry it)"
        elif s["flags"] & SAVE_STATE and (s["iteration"] != 0 or s["flags"] & READ_CHECKPOINT):
            problem = ("SaveState flag on iteration %d of window %d; it belongs on a window's first "
                       "Step (iteration 0, no ReadCheckpoint), where the participant holds the "
                       "state at the start of the window" % (s["iteration"], s["window"]))
        elif s["flags"] & (WRITE_CHECKPOINT | READ_CHECKPOINT) and not w["implicit"]:
            problem = "checkpoint flags in an explicit coupling (the Welcome said implicit = 0)"
        elif s["flags"] & READ_CHECKPOINT and s["flags"] & WINDOW_COMPLETE:
            problem = "Step both completes the window and asks to read the checkpoint"
        fields = {}
        for name, components, values in s["fields"]:
            if problem:
                break
            spec = self._spec(w["reads"], name)
            if spec is None:
                problem = "Step carries field `%s`, which this participant does not read" % name
            elif name in fields:
                problem = "Step carries field `%s` twice" % name
            elif components != spec[2] or len(values) != self._size(spec):
                problem = ("Step carries field `%s` with %d values of %d components; expected %d "
                           "of %d" % (name, len(values), components, self._size(spec), spec[2]))
            else:
                fields[name] = values
        if not problem and s["flags"] & ONGOING:
            for spec in w["reads"]:
                if spec[0] not in fields:
                    problem = "Step for window %d lacks read field `%s`" % (s["window"], spec[0])
                    break
        if problem:
            self._fail(CommunicationError, "%s: protocol violation by the coupler: %s"
                       % (self._who(), problem), True, CODE["FieldMismatch"])
        self._received.update(fields)
        del s["fields"]
        self._step = s
        self._step_arrived = _time.monotonic()

    def _fields_body(self):
        parts = [struct.pack("<I", len(self._welcome["writes"]))]
        for name, _, components in self._welcome["writes"]:
            parts.append(_pack_field(name, components, self._written[name]))
        return b"".join(parts)

    # -- API --

    def add_mesh(self, name, dim, coords):
        self._require_usable("add_mesh")
        if self._state != self.CREATED:
            raise PartitaError("%s: add_mesh(`%s`) after initialize(); declare every mesh before "
                               "initialize()" % (self._who(), name))
        if not name:
            raise PartitaError("%s: add_mesh() with an empty mesh name" % self._who())
        if name in self._meshes:
            raise PartitaError("%s: mesh `%s` declared twice" % (self._who(), name))
        if dim not in (1, 2, 3):
            raise PartitaError("%s: mesh `%s` has dim %r (accepted: 1, 2, 3)"
                               % (self._who(), name, dim))
        coords = [float(c) for c in coords]
        if not coords or len(coords) % dim:
            raise PartitaError("%s: mesh `%s` has %d coordinates; expected a positive multiple of "
                               "dim %d (point-major: x0 y0 x1 y1 ...)"
                               % (self._who(), name, len(coords), dim))
        for i, c in enumerate(coords):
            if not math.isfinite(c):
                raise PartitaError("%s: mesh `%s` coordinate %d (point %d) is not finite"
                                   % (self._who(), name, i, i // dim))
        self._meshes[name] = (dim, coords)
        self._mesh_order.append(name)

    def set_mesh_cells(self, name, vertices_per_cell, indices):
        """Optional, after add_mesh(name), before initialize(): the mesh's cells (segments of 2
        indices for a 2D mesh, triangles of 3 for a 3D one), for the coupler's projection mapping."""
        self._require_usable("set_mesh_cells")
        if self._state != self.CREATED:
            raise PartitaError("%s: set_mesh_cells(`%s`) after initialize(); give the cells before "
                               "initialize()" % (self._who(), name))
        if name not in self._meshes:
            raise PartitaError("%s: set_mesh_cells(`%s`) before add_mesh() of that mesh; declare "
                               "the mesh first" % (self._who(), name))
        dim, coords = self._meshes[name]
        if (vertices_per_cell, dim) not in ((2, 2), (3, 3)):
            raise PartitaError("%s: mesh `%s` of dim %d takes cells of %d vertices, not %r"
                               % (self._who(), name, dim, dim, vertices_per_cell))
        indices = [int(i) for i in indices]
        if not indices or len(indices) % vertices_per_cell:
            raise PartitaError("%s: mesh `%s` cells: %d indices, expected a positive multiple of %d"
                               % (self._who(), name, len(indices), vertices_per_cell))
        points = len(coords) // dim
        for i, c in enumerate(indices):
            if not 0 <= c < points:
                raise PartitaError("%s: mesh `%s` cell index #%d is %d, but the mesh has %d points "
                                   "(indices start at 0)" % (self._who(), name, i, c, points))
        self._cells[name] = (vertices_per_cell, indices)

    def initialize(self):
        self._require_usable("initialize")
        if self._state != self.CREATED:
            raise PartitaError("%s: initialize() called twice" % self._who())
        if not self._meshes:
            raise PartitaError("%s: initialize() before any add_mesh(); declare the interface "
                               "meshes" % self._who())
        body = [_pack_str(self.name), _pack_str(self.token),
                struct.pack("<I", len(self._mesh_order))]
        for name in self._mesh_order:
            dim, coords = self._meshes[name]
            cv, cells = self._cells.get(name, (0, []))
            body.append(_pack_str(name) + struct.pack("<IQ", dim, len(coords)) + _pack_f64s(coords)
                        + struct.pack("<IQ", cv, len(cells))
                        + struct.pack("<%dI" % len(cells), *cells))
        body.append(struct.pack("<I", CAN_SAVE_STATE if self._restartable else 0))
        self._send(encode(HELLO, b"".join(body)))
        self._state = self.JOINING
        w = self._receive("Hello", "Welcome")
        self._welcome = w
        problems = []
        if not (w["window_size"] > 0 and math.isfinite(w["window_size"])):
            problems.append("window size %g s is not a positive number" % w["window_size"])
        for name, mesh, _ in w["reads"] + w["writes"]:
            if mesh not in self._meshes:
                problems.append("field `%s` lives on mesh `%s`, which this participant did not "
                                "declare (declared: %s)%s" % (name, mesh, _quoted(self._mesh_order),
                                                              _did_you_mean(mesh, self._mesh_order)))
        if w["restarted"] and not self._restartable:
            problems.append("it restarts this participant from a checkpoint, but the participant "
                            "did not call declare_restartable()")
        if problems:
            self._fail(PartitaError, "%s: the coupler's Welcome does not fit this participant: %s"
                       % (self._who(), "; ".join(problems)), True, CODE["FieldMismatch"])
        for field, values in sorted(self._written.items()):
            problem = self._write_problem(field, len(values))
            if problem:
                self._fail(PartitaError, problem, True, CODE["FieldMismatch"])
        names = [s[0] for s in w["writes"]]
        for spec in w["writes"]:
            if spec[0] not in self._written:
                self._fail(PartitaError,
                           "%s: field `%s` has not been written before initialize(); call "
                           "write(\"%s\", values) with %d initial values first (this participant "
                           "writes %s)" % (self._who(), spec[0], spec[0], self._size(spec),
                                           _quoted(names)), True, CODE["FieldMismatch"])
        self._send(encode(INITIAL, self._fields_body()))
        self._apply_step(self._receive("Initial", "Step"))
        self._state = self.RUNNING

    def ongoing(self):
        return self._state == self.RUNNING and bool(self._step["flags"] & ONGOING)

    def window_complete(self):
        return bool(self._step["flags"] & WINDOW_COMPLETE)

    def requires_writing_checkpoint(self):
        return bool(self._step["flags"] & WRITE_CHECKPOINT)

    def requires_reading_checkpoint(self):
        return bool(self._step["flags"] & READ_CHECKPOINT)

    def window_size(self):
        return self._welcome["window_size"] if self._welcome else 0.0

    def time(self):
        return self._step["time"]

    def window(self):
        return self._step["window"]

    def iteration(self):
        return self._step["iteration"]

    def reads(self):
        return list(self._welcome["reads"]) if self._welcome else []

    def writes(self):
        return list(self._welcome["writes"]) if self._welcome else []

    def write(self, field, values):
        self._require_usable("write")
        values = _np.array(values, dtype=float).ravel() if _np is not None else \
            [float(v) for v in values]
        if self._state == self.RUNNING:
            problem = self._write_problem(field, len(values))
            if problem:
                raise PartitaError(problem)
        elif not field:
            raise PartitaError("%s: write() with an empty field name" % self._who())
        self._written[field] = values

    def read(self, field):
        """A copy of the field's values from the last Step (numpy array if numpy is present)."""
        self._require_running("read")
        if field not in self._received:
            names = [s[0] for s in self._welcome["reads"]]
            raise PartitaError("%s: read() of field `%s`, which this participant does not read; "
                               "it reads %s%s" % (self._who(), field, _quoted(names),
                                                  _did_you_mean(field, names)))
        v = self._received[field]
        return v.copy() if _np is not None else list(v)

    def advance(self, dt):
        self._require_running("advance")
        if not self._step["flags"] & ONGOING:
            raise PartitaError("%s: advance() after the last window (ongoing() is false); call "
                               "finalize()" % self._who())
        w = self._welcome["window_size"]
        if not math.isfinite(dt) or abs(dt - w) > 1e-9 * w:
            raise PartitaError("%s: advance(%g s) but the coupling window is %g s; advance by "
                               "window_size() (the protocol has no subcycling)"
                               % (self._who(), dt, w))
        state = b""
        if self._step["flags"] & SAVE_STATE:
            if self._saved is None:
                self._fail(PartitaError, "%s: advance() in window %d without save_state(): the "
                           "coupler asked for a restart checkpoint (requires_saving_state()); call "
                           "save_state(blob) first" % (self._who(), self._step["window"]), True,
                           CODE["ParticipantFailed"])
            state, self._saved = self._saved, None
        compute = _time.monotonic() - self._step_arrived
        self._send(encode(ADVANCE, struct.pack("<dd", dt, compute) + self._fields_body()
                          + _pack_state(1 if self._step["flags"] & SAVE_STATE else 0, state)))
        self._apply_step(self._receive("Advance", "Step"))

    # -- restart (protocol 2) --

    def declare_restartable(self):
        """Before initialize(): this program can save and restore its state (Hello capability)."""
        self._require_usable("declare_restartable")
        if self._state != self.CREATED:
            raise PartitaError("%s: declare_restartable() after initialize(); call it before"
                               % self._who())
        self._restartable = True

    def requires_saving_state(self):
        """The coupler wants a restart checkpoint: call save_state() before the next advance()."""
        return self._state == self.RUNNING and bool(self._step["flags"] & SAVE_STATE)

    def save_state(self, blob):
        """Hands the state at the START of window window() (bytes-like) to the next Advance."""
        self._require_running("save_state")
        if not self._step["flags"] & SAVE_STATE:
            raise PartitaError("%s: save_state() in window %d, iteration %d but the coupler did not "
                               "ask for it; call it only when requires_saving_state()"
                               % (self._who(), self._step["window"], self._step["iteration"]))
        self._saved = bytes(blob)

    def restarted(self):
        """After initialize(): this run continues from a checkpoint (see restored_state())."""
        return self._state != self.CREATED and self._welcome is not None and \
            bool(self._welcome["restarted"])

    def restored_state(self):
        """The bytes this participant saved at the checkpoint the run restarts from."""
        self._require_running("restored_state")
        if not self._welcome["restarted"]:
            raise PartitaError("%s: restored_state() in a run that did not restart (restarted() is "
                               "false); there is no saved state" % self._who())
        return self._welcome["state"]

    def finalize(self):
        self._require_running("finalize")
        if self._step["flags"] & ONGOING:
            self._fail(PartitaError, "%s: finalize() during window %d while the coupler expects "
                       "more windows; call advance() until ongoing() is false, or report_error() "
                       "to stop the run" % (self._who(), self._step["window"]), True,
                       CODE["ParticipantFailed"])
        self._send(encode(FINALIZE, b""))
        self._receive("Finalize", "Bye")
        self._state = self.FINISHED

    def report_error(self, text):
        """Tells the coupler this participant failed, so the run stops with `text`. Never raises."""
        if self._state in (self.FAILED, self.FINISHED):
            return
        if self._state == self.CREATED:
            # The coupler only believes an Error from a peer that proved the token: introduce
            # ourselves first (no meshes), then report.
            try:
                self._send(encode(HELLO, _pack_str(self.name) + _pack_str(self.token)
                                  + struct.pack("<II", 0, 0)))  # no meshes, no capabilities
            except Exception:
                pass
        self._send_error_quietly(CODE["ParticipantFailed"], str(text))
        self._state, self._failure = self.FAILED, "report_error(): %s" % text


# --- restart state blobs (the format of the C++ partita/interfaces/state.hpp) ----------------

_STATE_MAGIC = b"PSB1"
_TAG_NAMES = {ord("d"): "a double", ord("u"): "an unsigned integer", ord("v"): "a list of doubles",
              ord("s"): "a string"}


class StateWriter:
    """Entries in order: put_double, put_u64, put_doubles, put_string; bytes() is the blob."""

    def __init__(self):
        self._parts = [_STATE_MAGIC]

    def put_double(self, v):
        self._parts.append(b"d" + struct.pack("<d", float(v)))

    def put_u64(self, v):
        self._parts.append(b"u" + struct.pack("<Q", int(v)))

    def put_doubles(self, values):
        data = _pack_f64s(values)
        self._parts.append(b"v" + struct.pack("<Q", len(data) // 8) + data)

    def put_string(self, s):
        b = s.encode("utf-8")
        self._parts.append(b"s" + struct.pack("<Q", len(b)) + b)

    def bytes(self):
        return b"".join(self._parts)


class StateReader:
    """Reads a StateWriter blob back; any mismatch raises PartitaError naming the entry."""

    def __init__(self, blob, what):
        self._b, self._what, self._pos, self._entry = bytes(blob), what, 0, 0
        if self._b[:4] != _STATE_MAGIC:
            self._fail("expected the state blob to start with the magic \"PSB1\"; found %s (not a "
                       "blob written by partita::StateWriter)"
                       % ("%d bytes in all" % len(self._b) if len(self._b) < 4 else "other bytes"))
        self._pos = 4

    def _fail(self, why):
        raise PartitaError("%s: entry #%d at byte %d: %s" % (self._what, self._entry, self._pos, why))

    def _tag(self, want):
        if self._pos >= len(self._b):
            self._fail("expected %s; the blob ends here (truncated, or saved by another version of "
                       "the program)" % _TAG_NAMES[want])
        got = self._b[self._pos]
        if got != want:
            self._fail("expected %s; found %s (garbled, or saved by another version of the "
                       "program)" % (_TAG_NAMES[want], _TAG_NAMES.get(got, "an unknown tag")))
        self._pos += 1

    def _raw(self, n, what):
        left = len(self._b) - self._pos
        if left < n:
            self._fail("expected %s (%d bytes); only %d are left (truncated blob)" % (what, n, left))
        out = self._b[self._pos:self._pos + n]
        self._pos += n
        return out

    def _count(self, unit, unit_name):
        n = struct.unpack("<Q", self._raw(8, "the length"))[0]
        left = len(self._b) - self._pos
        if n > left // unit:
            self._fail("a length of %d %s but only %d bytes are left (truncated or garbled blob)"
                       % (n, unit_name, left))
        return n

    def get_double(self):
        self._tag(ord("d"))
        v = struct.unpack("<d", self._raw(8, "the double's 8 bytes"))[0]
        self._entry += 1
        return v

    def get_u64(self):
        self._tag(ord("u"))
        v = struct.unpack("<Q", self._raw(8, "the integer's 8 bytes"))[0]
        self._entry += 1
        return v

    def get_doubles(self, expected_count=None):
        """A list of doubles; with expected_count, a list of another length is refused."""
        at = self._pos
        self._tag(ord("v"))
        if expected_count is not None:
            n = struct.unpack("<Q", self._raw(8, "the list's length"))[0]
            if n != expected_count:
                self._pos = at
                self._fail("expected a list of %d doubles; found %d (saved by a run with another "
                           "size?)" % (expected_count, n))
            raw = self._raw(8 * n, "the list's values")
        else:
            n = self._count(8, "doubles")
            raw = self._raw(8 * n, "the list's values")
        a = array.array("d")
        a.frombytes(raw)
        if sys.byteorder == "big":
            a.byteswap()
        self._entry += 1
        return a.tolist()

    def get_string(self):
        self._tag(ord("s"))
        n = self._count(1, "bytes of text")
        raw = self._raw(n, "the string's bytes")
        self._entry += 1
        try:
            return raw.decode("utf-8")
        except UnicodeDecodeError:
            self._entry -= 1
            self._fail("the string is not valid UTF-8 (garbled blob)")

    def at_end(self):
        return self._pos == len(self._b)

    def expect_end(self):
        if not self.at_end():
            self._fail("expected the end of the blob; %d bytes are left (written by another "
                       "version of the program?)" % (len(self._b) - self._pos))
