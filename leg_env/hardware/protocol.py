"""The rig's wire protocol, version 1: UDP datagrams of fixed little-endian structs.

Every datagram is ``header | payload | crc``:

* header (:data:`HEADER`, 16 bytes): magic ``b"LJRG"``, version (u8), message type (u8),
  payload length (u16), session id (u32), sequence number (u32);
* payload: the message type's struct (:data:`PAYLOADS`), its length fixed per type;
* crc (u32): ``zlib.crc32`` of header and payload;
* tag (:data:`TAG_BYTES`, only on a keyed link): HMAC-SHA256 of everything before it under the
  shared key (``link.key_file``), truncated to its first 16 bytes (128 bits).

One controller at a time holds a session (HELLO → WELCOME, or REFUSE with a reason); every
later packet carries its session id, and each sender numbers its packets 1, 2, 3, ... in the
session. A receiver drops, counts and never acts on a packet that is malformed (short, wrong
magic, unknown type, wrong length), has a wrong CRC, a wrong version, a wrong session, a
sequence number it has seen (duplicate), older than the newest it accepted (out of order) or
too far ahead of it (ahead: beyond :class:`SeqFilter`'s window, so that one forged packet
cannot move the numbering past the genuine sender's), a missing or wrong tag on a keyed link
(auth; checked first: nothing unauthenticated is parsed), or that is stale (a reading whose rig
time does not advance; a command answering a reading older than the rig's
``command_stale_ms``). The rules are :class:`Drop`; :func:`decode` applies the framing, CRC,
version and tag rules, :class:`SeqFilter` the sequence ones, and each end the rest (they need
its state).
``docs/hardware.md`` documents every field.
"""

from __future__ import annotations

import enum
import hashlib
import hmac
import math
import struct
import time
import zlib
from collections import Counter
from collections.abc import Callable
from typing import NamedTuple

from leg_env.terrain import Segment, Terrain

MAGIC = b"LJRG"
VERSION = 1
HEADER = struct.Struct("<4sBBHII")
"""magic, version, type, payload length, session id, sequence number (16 bytes)."""
CRC = struct.Struct("<I")
TAG_BYTES = 16
"""Bytes of the HMAC-SHA256 tag a keyed link appends (the first 128 of its 256 bits)."""
MAX_SEGMENTS = 32
"""Terrain segments a TERRAIN message holds (the generator makes at most 12)."""
NAME_BYTES = 32
TEXT_BYTES = 48


class MsgType(enum.IntEnum):
    """Message types. TERRAIN and PLACE are the emulator's only (a real rig refuses them)."""

    HELLO = 1  # controller → rig: ask for a session
    WELCOME = 2  # rig → controller: session granted
    REFUSE = 3  # rig → controller: no session, with a reason
    BYE = 4  # controller → rig: end the session (the rig turns the torques off)
    SENSOR = 5  # rig → controller, every tick
    COMMAND = 6  # controller → rig, answering a reading
    PING = 7  # controller → rig: echo request (link latency)
    PONG = 8  # rig → controller
    TERRAIN = 16  # controller → emulator: the terrain to lay along the arc
    PLACE = 17  # controller → emulator: put the leg at rest at a pose (the operator's job)
    ACK = 18  # emulator → controller: TERRAIN or PLACE done (status 0) or refused


class Mode(enum.IntEnum):
    """Drive mode of a command (and the rig's current mode in a reading)."""

    OFF = 0  # no torque
    DAMPING = 1  # the rig's own joint damping, τ = -k_d q̇, no torque from the controller
    TORQUE = 2  # the command's torques


class Fault(enum.IntFlag):
    """Fault bits of a reading."""

    NONE = 0
    DRIVER = 1  # motor driver fault
    OVER_TEMPERATURE = 2
    ESTOP = 4  # emergency stop pressed
    WATCHDOG = 8  # the rig's command watchdog tripped (it went to damping, then off)


STOP_FAULTS = Fault.DRIVER | Fault.OVER_TEMPERATURE | Fault.ESTOP
"""Faults that stop the robot (the watchdog bit only reports the rig's own reaction)."""


class RigFlag(enum.IntFlag):
    """What a WELCOME says about the rig."""

    NONE = 0
    EMULATED = 1  # an emulator: TERRAIN and PLACE work
    LOCKSTEP = 2  # one physics tick per command (emulator only)
    PLANAR = 4  # no boom: the two base encoders are linear x, z (m), not angles (rad)
    ROLL_MOUNT = 8  # the leg hangs on a passive roll hinge: its plane stays vertical


class RefuseReason(enum.IntEnum):
    BUSY = 1  # another controller holds the session
    VERSION = 2  # the HELLO's protocol version is not the rig's
    UNSUPPORTED = 3  # (ACK status) the rig does not do this message (a real rig: TERRAIN)
    INVALID = 4  # (ACK status) the message's values are out of range


class Drop(str, enum.Enum):
    """Why a received datagram was dropped (counted, never acted on)."""

    MALFORMED = "malformed"
    CRC = "crc"
    VERSION = "version"
    SESSION = "session"
    STALE = "stale"
    DUPLICATE = "duplicate"
    OUT_OF_ORDER = "out_of_order"
    FOREIGN = "foreign"  # from an address that is not the peer
    UNEXPECTED = "unexpected"  # well-formed, but not a type this end takes now
    AHEAD = "ahead"  # a sequence number beyond the window ahead of the newest accepted
    AUTH = "auth"  # keyed link: the HMAC tag is missing or wrong


class Hello(NamedTuple):
    nonce: int
    client: bytes


class Welcome(NamedTuple):
    nonce: int
    session: int
    rate_hz: int
    flags: int
    boom_radius: float
    pivot_height: float
    mount_angle: float


class Refuse(NamedTuple):
    nonce: int
    reason: int
    text: bytes


class Bye(NamedTuple):
    pass


NO_LATENCY = 0xFFFFFFFF
"""``latency_us`` of a reading whose answered command is unknown (the rig says none came)."""


class SensorMsg(NamedTuple):
    """One reading. Angles rad, velocities rad/s (m, m/s for PLANAR base encoders), torques
    N m, time s; ``boom_roll``: the roll hinge of a ROLL_MOUNT rig (0 on others). ``cmd_seq``:
    the command applied in the tick that ended with this reading (0: none); ``cmd_answer``:
    the reading that command answered; ``latency_us``: rig clock from sending that reading to
    the command's arrival (0xFFFFFFFF: none)."""

    rig_time: float
    cmd_seq: int
    cmd_answer: int
    latency_us: int
    boom_yaw: float
    boom_pitch: float
    q_hip: float
    q_knee: float
    d_boom_yaw: float
    d_boom_pitch: float
    dq_hip: float
    dq_knee: float
    tau_hip: float
    tau_knee: float
    boom_roll: float
    d_boom_roll: float
    contact: int
    faults: int
    mode: int
    flags: int


class CommandMsg(NamedTuple):
    mode: int
    tau_hip: float
    tau_knee: float
    answer: int  # the sequence number of the reading this command answers


class Ping(NamedTuple):
    ident: int
    client_time: float


class Pong(NamedTuple):
    ident: int
    client_time: float


class TerrainMsg(NamedTuple):
    name: bytes
    n_segments: int
    goal_lo: float
    goal_hi: float
    start: float
    segments: tuple[float, ...]  # MAX_SEGMENTS × (x0, z0, x1, z1), unused ones 0


def terrain_to_msg(terrain: Terrain) -> TerrainMsg:
    """The TERRAIN message of ``terrain``.

    Raises:
        ValueError: it has more segments than the message holds.
    """
    n = len(terrain.segments)
    if n > MAX_SEGMENTS:
        raise ValueError(
            f"terrain {terrain.name!r} has {n} segments; the TERRAIN message holds {MAX_SEGMENTS}"
        )
    segs = [v for s in terrain.segments for v in (s.x0, s.z0, s.x1, s.z1)]
    segs += [0.0] * (4 * MAX_SEGMENTS - len(segs))
    goal_lo, goal_hi = terrain.goal
    return TerrainMsg(
        text(terrain.name, NAME_BYTES), n, goal_lo, goal_hi, terrain.start, tuple(segs)
    )


def terrain_from_msg(m: TerrainMsg) -> Terrain:
    """The terrain a TERRAIN message carries.

    Raises:
        ValueError: a segment count out of range, or segments that make no terrain.
    """
    if not 1 <= m.n_segments <= MAX_SEGMENTS:
        raise ValueError(
            f"TERRAIN: n_segments must be in [1, {MAX_SEGMENTS}], found {m.n_segments}"
        )
    v = m.segments
    segs = tuple(
        Segment(v[4 * i], v[4 * i + 1], v[4 * i + 2], v[4 * i + 3]) for i in range(m.n_segments)
    )
    return Terrain(decoded_text(m.name), segs, (m.goal_lo, m.goal_hi), m.start)


class Place(NamedTuple):
    x: float
    z: float
    q_hip: float
    q_knee: float


class Ack(NamedTuple):
    acked_type: int
    status: int
    acked_seq: int


PAYLOADS: dict[MsgType, tuple[struct.Struct, type]] = {
    MsgType.HELLO: (struct.Struct(f"<I{NAME_BYTES}s"), Hello),
    MsgType.WELCOME: (struct.Struct("<IIHHddd"), Welcome),
    MsgType.REFUSE: (struct.Struct(f"<IH{TEXT_BYTES}s"), Refuse),
    MsgType.BYE: (struct.Struct("<"), Bye),
    MsgType.SENSOR: (struct.Struct("<dIII12dBBBB"), SensorMsg),
    MsgType.COMMAND: (struct.Struct("<B3xddI"), CommandMsg),
    MsgType.PING: (struct.Struct("<Qd"), Ping),
    MsgType.PONG: (struct.Struct("<Qd"), Pong),
    MsgType.TERRAIN: (struct.Struct(f"<{NAME_BYTES}sB7xddd{4 * MAX_SEGMENTS}d"), TerrainMsg),
    MsgType.PLACE: (struct.Struct("<4d"), Place),
    MsgType.ACK: (struct.Struct("<BBxxI"), Ack),
}
_TYPES = {int(t): t for t in MsgType}


class Packet(NamedTuple):
    """A decoded datagram that passed the framing checks (magic, CRC, version, length)."""

    type: MsgType
    session: int
    seq: int
    msg: NamedTuple


def _tag(key: bytes, body: bytes | memoryview) -> bytes:
    return hmac.new(key, body, hashlib.sha256).digest()[:TAG_BYTES]


def encode(
    msg_type: MsgType,
    session: int,
    seq: int,
    msg: NamedTuple,
    version: int = VERSION,
    key: bytes | None = None,
) -> bytes:
    """The datagram of ``msg``, tagged under ``key`` when given (``version`` other than
    :data:`VERSION` is for tests)."""
    fmt = PAYLOADS[msg_type][0]
    if msg_type is MsgType.TERRAIN:
        payload = fmt.pack(*msg[:5], *msg.segments)
    else:
        payload = fmt.pack(*msg)
    head = HEADER.pack(MAGIC, version, int(msg_type), len(payload), session, seq)
    body = head + payload
    body += CRC.pack(zlib.crc32(body))
    return body if key is None else body + _tag(key, body)


def _untag(data: bytes, key: bytes | None) -> bytes | None:
    """``data`` without its tag if the tag is right under ``key`` (``data`` itself if there is
    no key), else None."""
    if key is None:
        return data
    if len(data) < TAG_BYTES:
        return None
    body = memoryview(data)[:-TAG_BYTES]
    return bytes(body) if hmac.compare_digest(data[-TAG_BYTES:], _tag(key, body)) else None


def decode(data: bytes, key: bytes | None = None) -> Packet | Drop:
    """The packet in ``data``, or why it is dropped: AUTH (with ``key``: a missing or wrong
    tag, checked before anything else), MALFORMED, CRC or VERSION. Never raises."""
    data = _untag(data, key)
    if data is None:
        return Drop.AUTH
    n = len(data)
    if n < HEADER.size + CRC.size:
        return Drop.MALFORMED
    magic, version, type_code, length, session, seq = HEADER.unpack_from(data)
    if magic != MAGIC:
        return Drop.MALFORMED
    if CRC.unpack_from(data, n - CRC.size)[0] != zlib.crc32(memoryview(data)[: n - CRC.size]):
        return Drop.CRC
    if version != VERSION:
        return Drop.VERSION
    msg_type = _TYPES.get(type_code)
    if msg_type is None:
        return Drop.MALFORMED
    fmt, cls = PAYLOADS[msg_type]
    if length != fmt.size or n != HEADER.size + length + CRC.size:
        return Drop.MALFORMED
    values = fmt.unpack_from(data, HEADER.size)
    if msg_type is MsgType.TERRAIN:
        msg = cls(*values[:5], tuple(values[5:]))
    else:
        msg = cls(*values)
    floats = [v for v in values if isinstance(v, float)]
    if not all(math.isfinite(v) for v in floats):
        return Drop.MALFORMED
    return Packet(msg_type, session, seq, msg)


def hello_version(data: bytes, key: bytes | None = None) -> int | None:
    """The version field of a datagram that frames like a HELLO with a good CRC (and tag, with
    ``key``), so a rig can refuse an old or new controller with a reason instead of dropping it
    silently."""
    data = _untag(data, key)
    if data is None or len(data) < HEADER.size + CRC.size:
        return None
    magic, version, type_code, *_ = HEADER.unpack_from(data)
    n = len(data)
    crc_ok = CRC.unpack_from(data, n - CRC.size)[0] == zlib.crc32(data[: n - CRC.size])
    if magic != MAGIC or not crc_ok or type_code != MsgType.HELLO:
        return None
    return version


def text(value: str, size: int = TEXT_BYTES) -> bytes:
    """UTF-8 ``value`` cut to ``size`` bytes (struct pads with NULs)."""
    return value.encode()[:size]


def decoded_text(value: bytes) -> str:
    """The string of a NUL-padded text field (:func:`text`'s inverse; bad UTF-8 replaced)."""
    return value.rstrip(b"\0").decode(errors="replace")


class SeqFilter:
    """Per-sender sequence check: accepts a number newer than every one accepted and at most
    ``window + per_s * (s since the last accepted)`` ahead of the newest; a number beyond that
    is dropped (AHEAD) without moving the newest, so a forged far-ahead packet cannot make the
    genuine sender's next ones look old, while a genuine sender that lost a burst (it numbers
    at most ``per_s`` packets a second) is taken again.

    Args:
        window: packets a sender may skip with no time passed.
        per_s: packets per s the window widens by while nothing is accepted.
        clock: s, monotonic (for tests).
    """

    def __init__(
        self, window: int, per_s: float, clock: Callable[[], float] = time.monotonic
    ) -> None:
        self.window, self.per_s, self.clock = window, per_s, clock
        self.reset()

    def check(self, seq: int) -> Drop | None:
        """None (and remember ``seq``) if it is newer than every one accepted and within the
        window, else why not."""
        if seq == self.last:
            return Drop.DUPLICATE
        if seq < self.last:
            return Drop.OUT_OF_ORDER
        now = self.clock()
        if seq - self.last > self.window + self.per_s * (now - self.since):
            return Drop.AHEAD
        self.last, self.since = seq, now
        return None

    def reset(self) -> None:
        self.last = 0
        self.since = self.clock()


class DropCounter(Counter):
    """Dropped datagrams by :class:`Drop` rule."""

    def as_dict(self) -> dict[str, int]:
        return {d.value: int(self.get(d, 0)) for d in Drop}

    @property
    def total(self) -> int:
        return int(sum(self.values()))
