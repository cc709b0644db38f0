"""The framed TCP protocol between the robot PC and the eV+ server program (drivers/viper/README.md).

Every frame is::

    u16 length   bytes after this field (type + seq + body), 5 .. MAX_FRAME_BYTES
    u8  type     the message type (MSG_* below; PC -> controller < 0x40 <= controller -> PC)
    u32 seq      the sender's frame counter: 1 for the first frame of a connection, +1 each
    ...          the body, laid out per type (big-endian, IEEE-754 floats)

all big-endian. Joint values on the wire are in the controller's units, degrees and
degrees per second (what eV+ ``DECOMPOSE`` and ``#PPOINT`` use); the node converts to radians.
A receiver answers a bad frame with an ``ERROR`` frame naming what was wrong (:class:`WireError`
carries its code) and acts on nothing in it. Pure encoding and decoding; no sockets here.
"""

from __future__ import annotations

import math
import struct
from dataclasses import dataclass

import numpy as np

PROTOCOL_VERSION = 1
MAX_FRAME_BYTES = 128
"""The longest frame after its length field [bytes]: one eV+ string (128 characters), so that
the server program reads a whole frame into one string (a TRAJ_POINTS carries 4 points)."""
N_JOINTS = 6

# PC -> controller
MSG_HELLO = 0x01
MSG_HEARTBEAT = 0x02
MSG_TRAJ_BEGIN = 0x03
MSG_TRAJ_POINTS = 0x04
MSG_TRAJ_START = 0x05
MSG_STOP = 0x06
MSG_SET_SIGNALS = 0x07
MSG_RESET_FAULT = 0x08
# controller -> PC
MSG_HELLO_ACK = 0x41
MSG_CTRL_HEARTBEAT = 0x42
MSG_FEEDBACK = 0x43
MSG_TRAJ_EVENT = 0x44
MSG_ACK = 0x45
MSG_ERROR = 0x46

MESSAGE_NAMES: dict[int, str] = {
    MSG_HELLO: "HELLO",
    MSG_HEARTBEAT: "HEARTBEAT",
    MSG_TRAJ_BEGIN: "TRAJ_BEGIN",
    MSG_TRAJ_POINTS: "TRAJ_POINTS",
    MSG_TRAJ_START: "TRAJ_START",
    MSG_STOP: "STOP",
    MSG_SET_SIGNALS: "SET_SIGNALS",
    MSG_RESET_FAULT: "RESET_FAULT",
    MSG_HELLO_ACK: "HELLO_ACK",
    MSG_CTRL_HEARTBEAT: "CTRL_HEARTBEAT",
    MSG_FEEDBACK: "FEEDBACK",
    MSG_TRAJ_EVENT: "TRAJ_EVENT",
    MSG_ACK: "ACK",
    MSG_ERROR: "ERROR",
}
PC_MESSAGES = frozenset(t for t in MESSAGE_NAMES if t < 0x40)
CONTROLLER_MESSAGES = frozenset(t for t in MESSAGE_NAMES if t >= 0x40)

# status bits of FEEDBACK
STATUS_POWER = 1 << 0
STATUS_ESTOP = 1 << 1
STATUS_AUTO = 1 << 2
STATUS_MOVING = 1 << 3
STATUS_FAULT = 1 << 4

# fault codes (FEEDBACK, TRAJ_EVENT); a joint-limit fault adds the joint number (1-6)
FAULT_NONE = 0
FAULT_ESTOP = 1
FAULT_POWER_OFF = 2
FAULT_FOLLOWING = 3
FAULT_PC_LINK = 4
FAULT_SEQUENCE = 5
FAULT_UNDERRUN = 6
FAULT_JOINT_LIMIT = 0x100
FAULT_TEXT: dict[int, str] = {
    FAULT_NONE: "no fault",
    FAULT_ESTOP: "the emergency stop is pressed",
    FAULT_POWER_OFF: "high power is off",
    FAULT_FOLLOWING: "a joint's following error exceeded its limit",
    FAULT_PC_LINK: "the controller lost the PC's heartbeat",
    FAULT_SEQUENCE: "the controller saw a gap in the PC's frame sequence",
    FAULT_UNDERRUN: "the trajectory buffer ran empty",
}

# events of TRAJ_EVENT
EVENT_STARTED = 1
EVENT_DONE = 2
EVENT_STOPPED = 3
EVENT_ABORTED = 4
EVENT_NAMES = {EVENT_STARTED: "started", EVENT_DONE: "done", EVENT_STOPPED: "stopped", EVENT_ABORTED: "aborted"}

# codes of ERROR
ERR_LENGTH = 1
ERR_MALFORMED = 2
ERR_UNKNOWN_TYPE = 3
ERR_SEQUENCE = 4
ERR_STATE = 5
ERR_TRAJECTORY = 6
ERROR_NAMES = {
    ERR_LENGTH: "bad_length",
    ERR_MALFORMED: "malformed",
    ERR_UNKNOWN_TYPE: "unknown_type",
    ERR_SEQUENCE: "sequence_gap",
    ERR_STATE: "bad_state",
    ERR_TRAJECTORY: "bad_trajectory",
}

# stop reasons of STOP
STOP_REQUESTED = 1
STOP_COMMANDER_LOST = 2
STOP_SHUTDOWN = 3
STOP_LINK = 4

_HEAD = struct.Struct(">HBI")
HEAD_BYTES = _HEAD.size  # 7
_J = f"{N_JOINTS}f"
_HELLO = struct.Struct(">Hf")
_HELLO_ACK_HEAD = struct.Struct(">HBffH")
_LIMIT = struct.Struct(">fff")
_TRAJ_BEGIN = struct.Struct(">IIf")
_TRAJ_POINTS_HEAD = struct.Struct(">IIH")
_POINT = struct.Struct(">" + _J)
_TRAJ_START = struct.Struct(">I")
_STOP = struct.Struct(">H")
_FEEDBACK = struct.Struct(">dHHII" + _J + _J + "II")
_TRAJ_EVENT = struct.Struct(">IBH")
_ACK = struct.Struct(">BI")
_ERROR_HEAD = struct.Struct(">HIBH")
MAX_POINTS_PER_FRAME = (MAX_FRAME_BYTES - 5 - _TRAJ_POINTS_HEAD.size) // _POINT.size


class WireError(ValueError):
    """A frame that breaks the protocol; ``code`` is one of the ``ERR_*`` codes, ``fatal``
    when the byte stream cannot be framed any more (a bad length: the connection must close)."""

    def __init__(self, code: int, message: str, seq: int = 0, msg_type: int = 0, fatal: bool = False) -> None:
        super().__init__(message)
        self.code = code
        self.seq = seq
        self.msg_type = msg_type
        self.fatal = fatal

    @property
    def name(self) -> str:
        return ERROR_NAMES.get(self.code, str(self.code))


@dataclass(frozen=True)
class Frame:
    """One decoded frame: its type, sequence number and raw body."""

    msg_type: int
    seq: int
    body: bytes

    @property
    def name(self) -> str:
        return MESSAGE_NAMES.get(self.msg_type, f"0x{self.msg_type:02x}")


def encode_frame(msg_type: int, seq: int, body: bytes = b"") -> bytes:
    """The bytes of one frame."""
    n = 5 + len(body)
    if n > MAX_FRAME_BYTES:
        raise WireError(ERR_LENGTH, f"a frame of {n} bytes is longer than {MAX_FRAME_BYTES}")
    return _HEAD.pack(n, msg_type, seq) + body


class FrameReader:
    """Cuts a byte stream into frames and checks their sequence numbers.

    :meth:`feed` the bytes as they arrive, then :meth:`frames` yields the complete ones;
    a frame with an unknown type for this side (``accept``), or a sequence number other than
    the expected one, raises :class:`WireError` (after which reading goes on with the next
    frame: the expected number continues from the one received)."""

    def __init__(self, accept: frozenset[int]) -> None:
        self._buf = bytearray()
        self._accept = accept
        self.expected_seq = 1

    def feed(self, data: bytes) -> None:
        self._buf += data

    def next_frame(self) -> Frame | None:
        """The next complete frame, or None until more bytes come; raises :class:`WireError`."""
        if len(self._buf) < 2:
            return None
        (n,) = struct.unpack_from(">H", self._buf)
        if not 5 <= n <= MAX_FRAME_BYTES:
            raise WireError(
                ERR_LENGTH, f"frame length {n} is outside [5, {MAX_FRAME_BYTES}] bytes; the stream is lost", fatal=True
            )
        if len(self._buf) < 2 + n:
            return None
        _, t, seq = _HEAD.unpack_from(self._buf)
        body = bytes(self._buf[HEAD_BYTES : 2 + n])
        del self._buf[: 2 + n]
        expected, self.expected_seq = self.expected_seq, (seq + 1) & 0xFFFFFFFF
        if t not in self._accept:
            raise WireError(
                ERR_UNKNOWN_TYPE,
                f"unknown message type 0x{t:02x} (frame {seq}); accepted: 0x{min(self._accept):02x}"
                f"-0x{max(self._accept):02x}",
                seq,
                t,
            )
        if seq != expected:
            raise WireError(ERR_SEQUENCE, f"sequence gap: expected frame {expected}, got {seq}", seq, t)
        return Frame(t, seq, body)


def _unpack(s: struct.Struct, frame: Frame, exact: bool = True) -> tuple:
    if (len(frame.body) != s.size) if exact else (len(frame.body) < s.size):
        raise WireError(
            ERR_MALFORMED,
            f"{frame.name} frame {frame.seq} has a body of {len(frame.body)} bytes; it must have "
            f"{'' if exact else 'at least '}{s.size}",
            frame.seq,
            frame.msg_type,
        )
    return s.unpack_from(frame.body)


def _finite(values: tuple, frame: Frame) -> tuple:
    if not all(math.isfinite(v) for v in values if isinstance(v, float)):
        raise WireError(
            ERR_MALFORMED, f"{frame.name} frame {frame.seq} holds NaN or infinity", frame.seq, frame.msg_type
        )
    return values


# --- PC -> controller bodies ------------------------------------------------------------------
def hello(heartbeat_timeout_s: float) -> bytes:
    return _HELLO.pack(PROTOCOL_VERSION, heartbeat_timeout_s)


def decode_hello(frame: Frame) -> tuple[int, float]:
    """(protocol version, the PC's heartbeat timeout [s])."""
    version, timeout = _finite(_unpack(_HELLO, frame), frame)
    return version, timeout


def traj_begin(traj_no: int, n_points: int, period_s: float) -> bytes:
    return _TRAJ_BEGIN.pack(traj_no, n_points, period_s)


def decode_traj_begin(frame: Frame) -> tuple[int, int, float]:
    return _finite(_unpack(_TRAJ_BEGIN, frame), frame)


def traj_points(traj_no: int, first: int, q_deg: np.ndarray) -> bytes:
    """Points ``q_deg`` (K, 6) [deg] from index ``first`` of trajectory ``traj_no``."""
    q = np.ascontiguousarray(q_deg, dtype=">f4")
    return _TRAJ_POINTS_HEAD.pack(traj_no, first, len(q)) + q.tobytes()


def decode_traj_points(frame: Frame) -> tuple[int, int, np.ndarray]:
    traj_no, first, count = _unpack(_TRAJ_POINTS_HEAD, frame, exact=False)
    want = _TRAJ_POINTS_HEAD.size + count * _POINT.size
    if len(frame.body) != want:
        raise WireError(
            ERR_MALFORMED,
            f"TRAJ_POINTS frame {frame.seq} announces {count} points ({want} bytes) but has {len(frame.body)}",
            frame.seq,
            frame.msg_type,
        )
    q = np.frombuffer(frame.body, dtype=">f4", offset=_TRAJ_POINTS_HEAD.size).reshape(count, N_JOINTS)
    if not np.all(np.isfinite(q)):
        raise WireError(
            ERR_MALFORMED, f"TRAJ_POINTS frame {frame.seq} holds NaN or infinity", frame.seq, frame.msg_type
        )
    return traj_no, first, q.astype(float)


def traj_start(traj_no: int) -> bytes:
    return _TRAJ_START.pack(traj_no)


def decode_traj_start(frame: Frame) -> int:
    return _unpack(_TRAJ_START, frame)[0]


def stop(reason: int) -> bytes:
    return _STOP.pack(reason)


def decode_stop(frame: Frame) -> int:
    return _unpack(_STOP, frame)[0]


def set_signals(signals: list[int]) -> bytes:
    """eV+ ``SIGNAL`` arguments: +n turns output n on, -n turns it off."""
    return struct.pack(f">B{len(signals)}h", len(signals), *signals)


def decode_set_signals(frame: Frame) -> list[int]:
    if not frame.body or len(frame.body) != 1 + 2 * frame.body[0]:
        raise WireError(
            ERR_MALFORMED,
            f"SET_SIGNALS frame {frame.seq} has a body of {len(frame.body)} bytes; it must be 1 + 2 x its count",
            frame.seq,
            frame.msg_type,
        )
    return list(struct.unpack_from(f">{frame.body[0]}h", frame.body, 1))


def empty(frame: Frame) -> None:
    if frame.body:
        raise WireError(
            ERR_MALFORMED, f"{frame.name} frame {frame.seq} must have no body, got {len(frame.body)} bytes", frame.seq
        )


# --- controller -> PC bodies ------------------------------------------------------------------
@dataclass(frozen=True)
class ControllerInfo:
    """HELLO_ACK: the controller's protocol version, trajectory period [s], feedback period [s],
    joint limits [deg, deg/s] and the most points a trajectory may have."""

    version: int
    period_s: float
    feedback_period_s: float
    lower_deg: tuple[float, ...]
    upper_deg: tuple[float, ...]
    velocity_deg_s: tuple[float, ...]
    max_points: int


def hello_ack(info: ControllerInfo) -> bytes:
    out = _HELLO_ACK_HEAD.pack(info.version, N_JOINTS, info.period_s, info.feedback_period_s, info.max_points)
    for lo, hi, v in zip(info.lower_deg, info.upper_deg, info.velocity_deg_s):
        out += _LIMIT.pack(lo, hi, v)
    return out


def decode_hello_ack(frame: Frame) -> ControllerInfo:
    version, n, period, fb, max_points = _finite(_unpack(_HELLO_ACK_HEAD, frame, exact=False), frame)
    if n != N_JOINTS or len(frame.body) != _HELLO_ACK_HEAD.size + n * _LIMIT.size:
        raise WireError(ERR_MALFORMED, f"HELLO_ACK frame {frame.seq} is not for {N_JOINTS} joints", frame.seq)
    lim = [_LIMIT.unpack_from(frame.body, _HELLO_ACK_HEAD.size + i * _LIMIT.size) for i in range(n)]
    _finite(tuple(x for row in lim for x in row), frame)
    return ControllerInfo(
        version, period, fb, tuple(r[0] for r in lim), tuple(r[1] for r in lim), tuple(r[2] for r in lim), max_points
    )


@dataclass(frozen=True)
class Feedback:
    """FEEDBACK: the controller's clock [s], status bits, fault code, the running trajectory
    and the index of its current point, joints [deg] and joint speeds [deg/s], digital inputs
    1001-1032 and outputs 0001-0032 as bit masks (bit 0 is signal 1001, resp. 0001)."""

    time_s: float
    status: int
    fault: int
    traj_no: int
    point: int
    q_deg: tuple[float, ...]
    qd_deg_s: tuple[float, ...]
    inputs: int
    outputs: int


def feedback(fb: Feedback) -> bytes:
    return _FEEDBACK.pack(
        fb.time_s, fb.status, fb.fault, fb.traj_no, fb.point, *fb.q_deg, *fb.qd_deg_s, fb.inputs, fb.outputs
    )


def decode_feedback(frame: Frame) -> Feedback:
    v = _finite(_unpack(_FEEDBACK, frame), frame)
    return Feedback(v[0], v[1], v[2], v[3], v[4], v[5:11], v[11:17], v[17], v[18])


def traj_event(traj_no: int, event: int, fault: int) -> bytes:
    return _TRAJ_EVENT.pack(traj_no, event, fault)


def decode_traj_event(frame: Frame) -> tuple[int, int, int]:
    return _unpack(_TRAJ_EVENT, frame)


def ack(msg_type: int, seq: int) -> bytes:
    return _ACK.pack(msg_type, seq)


def decode_ack(frame: Frame) -> tuple[int, int]:
    return _unpack(_ACK, frame)


def error(code: int, seq: int, msg_type: int, text: str) -> bytes:
    t = text.encode("ascii", "replace")[: MAX_FRAME_BYTES - 5 - _ERROR_HEAD.size]
    return _ERROR_HEAD.pack(code, seq, msg_type, len(t)) + t


def decode_error(frame: Frame) -> tuple[int, int, int, str]:
    """(code, the offending frame's seq, its type, the text)."""
    code, seq, t, n = _unpack(_ERROR_HEAD, frame, exact=False)
    return code, seq, t, frame.body[_ERROR_HEAD.size : _ERROR_HEAD.size + n].decode("ascii", "replace")


def fault_text(code: int) -> str:
    """The fault's description: a joint-limit fault names its joint."""
    if code & FAULT_JOINT_LIMIT:
        return f"joint {code & 0xFF} hit its limit"
    return FAULT_TEXT.get(code, f"fault code {code}")
