"""``RigIO``: the IO backend of the rig (or of its emulator) over the UDP protocol.

``sense()`` is the latest valid reading, converted to the planar :class:`Sensors` by the boom
geometry (:func:`leg_env.hardware.boom.boom_to_planar`); ``actuate(tau)`` passes the request
through the safety rules (:func:`leg_env.hardware.safety.sanitise_command`), sends the command
answering that reading and returns the torques it asked the rig for; ``advance()`` waits for
the next reading (lockstep: the one that reflects this command).

Safety lives here, whatever the controller or a policy asks:

* torques clamped to the limits (``actuate`` returns the clamped ones, ``info`` counts them);
* a joint past its soft limit → DAMPING; past its hard limit → OFF and ``joint_limit``;
* the boom outside its angle range → OFF and ``boom_limit``;
* a fault bit (driver, over-temperature, e-stop) → OFF and ``rig_fault``;
* no valid reading for ``link.watchdog_ms`` → OFF and ``link_lost``;
* Ctrl-C inside a tick, :meth:`close`, leaving a ``with`` block and interpreter exit send OFF.

The stops raise :class:`leg_env.backend.BackendStop` after sending OFF (``torque_off_repeats``
times: one datagram may be lost); the env turns it into a terminated episode.

On a real-time rig time passes between env steps (the policy thinks): while the controller is
silent for ``idle_after_ms`` a thread holds the pose (the last torques plus a joint PD, for at
most ``hold_max_s``, then DAMPING) and keeps the watchdogs fed; during a reset it sends OFF.
A lockstep emulator waits for the controller, so between steps that thread only sends a PING
now and then, which keeps the session from timing out.
"""

from __future__ import annotations

import atexit
import contextlib
import math
import random
import select
import socket
import threading
import time
import weakref
from collections.abc import Callable
from pathlib import Path
from typing import Any, NamedTuple

import numpy as np

from leg_env.backend import BackendStop, Sensors
from leg_env.hardware import protocol as p
from leg_env.hardware.boom import boom_to_planar
from leg_env.hardware.config import RigConfig, load_rig_config
from leg_env.hardware.log import TickLog, percentile_ms
from leg_env.hardware.safety import SafetyLimits, sanitise_command
from leg_env.robot import RobotParams, load_robot
from leg_env.terrain import Terrain

IDLE_PERIOD_S = 0.001
"""s between the idle thread's looks (one control period)."""
LOCKSTEP_PING_S = 0.2
"""s between the PINGs that keep a lockstep session alive while the controller is silent (a
lockstep rig does not tick without commands, but ends a session silent for its timeout)."""


class RigRefused(ConnectionError):
    """The rig refused the session (another controller holds it, or a version mismatch)."""


class RigUnreachable(TimeoutError):
    """No answer from the rig."""


class PlaceRequest(NamedTuple):
    """What the operator is asked at a reset: put the leg at rest at ``qpos`` [x, z, hip, knee]
    (the terrain's start) on ``terrain``; ``rig`` is the backend (``rig.place_emulated``)."""

    qpos: tuple[float, float, float, float]
    terrain: Terrain | None
    rig: RigIO


Operator = Callable[[PlaceRequest], None]


def prompt_operator(request: PlaceRequest) -> None:
    """Ask a person at the rig to place the leg (the torques are off), then press Enter."""
    x, z, qh, qk = request.qpos
    name = request.terrain.name if request.terrain is not None else "the terrain"
    input(
        f"[rig] torques are off. Place the leg at rest on {name}: foot at x = {x:.3f} m, base "
        f"{z:.3f} m high (hip {math.degrees(qh):.0f} deg, knee {math.degrees(qk):.0f} deg), "
        "then press Enter "
    )


def emulator_operator(request: PlaceRequest) -> None:
    """The emulator's operator: a PLACE message puts the leg there."""
    request.rig.place_emulated(request.qpos)


def parse_address(address: str | tuple[str, int] | None, rig: RigConfig) -> tuple[str, int]:
    """``"HOST:PORT"``, ``(host, port)`` or None (``link.host``/``link.port`` of the config)."""
    if address is None:
        return rig.link.host, rig.link.port
    if isinstance(address, tuple):
        return str(address[0]), int(address[1])
    host, sep, port = str(address).rpartition(":")
    if not sep or not host or not port.isdigit():
        raise ValueError(f"address: expected HOST:PORT, found {address!r}")
    return host, int(port)


def _closer(ref: weakref.ref) -> None:
    io = ref()
    if io is not None:
        io.close()


class RigIO:
    """The rig's IO backend (see the module docstring).

    Args:
        address: the rig, ``"HOST:PORT"`` (default from ``configs/robot/rig.yaml``).
        robot: the leg (default ``configs/robot/leg.yaml``).
        rig: rig config (path, :class:`RigConfig` or None for the bundled one).
        timestep: the control period the env expects (s); must match the rig's rate.
        operator: who places the leg at a reset: ``"auto"`` (the emulator's PLACE on an
            emulated rig, else a prompt), ``"prompt"``, ``"emulator"``, or a callable taking a
            :class:`PlaceRequest`.
        log_dir: write each episode's per-tick log there (``episode-NNN.npz``); None: no log.
        seed: of the HELLO nonce.

    Raises:
        RigRefused: the rig refused the session (the reason is in the message).
        RigUnreachable: no answer to ``link.handshake_tries`` HELLOs.
    """

    def __init__(
        self,
        address: str | tuple[str, int] | None = None,
        robot: RobotParams | None = None,
        rig: RigConfig | str | None = None,
        timestep: float | None = None,
        operator: str | Operator = "auto",
        log_dir: str | Path | None = None,
        seed: int | None = None,
    ) -> None:
        self.robot = robot or load_robot()
        self.rig = load_rig_config(rig)
        self.rig.check_robot(self.robot)
        self.address = parse_address(address, self.rig)
        self.timestep = self.rig.dt if timestep is None else timestep
        if abs(self.timestep - self.rig.dt) > 1e-12:
            raise ValueError(
                f"timestep {self.timestep} s does not match the rig's rate "
                f"{self.rig.firmware.rate_hz} Hz"
            )
        self.limits = SafetyLimits.from_config(self.robot, self.rig)
        self.link = self.rig.link
        self._operator = self._resolve_operator(operator)
        self.log_dir = Path(log_dir) if log_dir is not None else None
        self._rng = random.Random(seed)
        self._lock = threading.RLock()
        self._closed = False
        self._sock = socket.socket(socket.AF_INET, socket.SOCK_DGRAM)
        self._sock.setsockopt(socket.SOL_SOCKET, socket.SO_RCVBUF, 1 << 20)
        self._sock.bind(("127.0.0.1" if self.address[0].startswith("127.") else "", 0))
        self._sock.setblocking(False)
        self._peer: tuple[str, int] | None = None
        self.session = 0
        self.flags = p.RigFlag.NONE
        self._seq_out = 0
        self._seq_in = p.SeqFilter()
        self.drops = p.DropCounter()
        self.terrain: Terrain | None = None
        self._msg: p.SensorMsg | None = None
        self._sensors: Sensors | None = None
        self._t0 = 0.0
        self._last_rig_time = -math.inf
        self._last_valid = time.monotonic()
        self._cmd_seq = 0
        self._last_cmd = (p.Mode.OFF, 0.0, 0.0)
        self._last_actuate = 0.0
        self._next_cmd: tuple | None = None
        self._resumed = False
        self._stopped: tuple[str, str] | None = None
        self._resetting = False
        self.episode = -1
        self._log: TickLog | None = None
        self._pending: tuple[float, ...] | None = None
        self.torque_off_sent = 0
        self.modes_sent = {m.name: 0 for m in p.Mode}
        self._reset_stats()
        self._handshake()
        atexit.register(_closer, weakref.ref(self))
        self._last_ping = 0.0
        self._idle = threading.Thread(target=self._idle_loop, name="rig-idle", daemon=True)
        self._idle.start()

    # -- properties --------------------------------------------------------------------------

    @property
    def lockstep(self) -> bool:
        return bool(self.flags & p.RigFlag.LOCKSTEP)

    @property
    def emulated(self) -> bool:
        return bool(self.flags & p.RigFlag.EMULATED)

    @property
    def planar(self) -> bool:
        return bool(self.flags & p.RigFlag.PLANAR)

    @property
    def local_address(self) -> tuple[str, int]:
        return self._sock.getsockname()

    @property
    def effective_mass(self) -> float:
        """kg the planner may lump at the base on this rig: the leg plus the boom's I/R²."""
        return self.robot.mass + (0.0 if self.planar else self.rig.boom.added_mass)

    # -- the IOBackend contract ---------------------------------------------------------------

    def set_terrain(self, terrain: Terrain) -> None:
        """Tell the rig the terrain: an emulator lays it along the arc (TERRAIN); on a real
        rig it is the operator's to build, and this only remembers it."""
        with self._lock:
            self._check_open()
            self.terrain = terrain
            if not self.emulated:
                return
            segs = [v for s in terrain.segments for v in (s.x0, s.z0, s.x1, s.z1)]
            if len(terrain.segments) > p.MAX_SEGMENTS:
                raise ValueError(
                    f"terrain {terrain.name!r} has {len(terrain.segments)} segments; the "
                    f"TERRAIN message holds {p.MAX_SEGMENTS}"
                )
            segs += [0.0] * (4 * p.MAX_SEGMENTS - len(segs))
            msg = p.TerrainMsg(
                p.text(terrain.name, p.NAME_BYTES),
                len(terrain.segments),
                terrain.goal[0],
                terrain.goal[1],
                terrain.start,
                tuple(segs),
            )
            self._request(p.MsgType.TERRAIN, msg)

    def reset(self, qpos: np.ndarray) -> Sensors:
        """Torques off, the operator places the leg at ``qpos`` [x, z, hip, knee], and the
        first reading after that is time 0."""
        with self._lock:
            self._check_open()
            self._finish_log()
            self._stopped = None
            self._resetting = True
            self._torque_off()
        try:
            # without the lock: the idle thread keeps sending OFF while a person places the leg
            q = tuple(float(v) for v in qpos)
            self._operator(PlaceRequest(q, self.terrain, self))
            with self._lock:
                self._raise_if_stopped()
                after = self._seq_in.last
                self._last_rig_time = -math.inf  # the rig's time may start again
                self._last_valid = time.monotonic()
                self._wait_reading(lambda m, seq: seq > after, "after the placing")
        finally:
            self._resetting = False
        with self._lock:
            self._t0 = self._msg.rig_time
            self._sensors = self._convert(self._msg)
            self._reset_stats()
            self.episode += 1
            self._start_log()
            self._last_actuate = time.monotonic()
            return self._sensors

    def sense(self) -> Sensors:
        """The latest valid reading."""
        if self._sensors is None:
            raise RuntimeError("sense() before reset()")
        return self._sensors

    def actuate(self, tau_hip: float, tau_knee: float) -> tuple[float, float]:
        """Send the safe command for this request; returns the torques it asks the rig for."""
        with self._lock:
            try:
                self._raise_if_stopped()
                m = self._msg
                yaw, pitch = (None, None) if self.planar else (m.boom_yaw, m.boom_pitch)
                cmd = sanitise_command(
                    tau_hip,
                    tau_knee,
                    m.q_hip,
                    m.q_knee,
                    m.dq_hip,
                    m.dq_knee,
                    yaw,
                    pitch,
                    m.faults,
                    self.limits,
                )
                if cmd.stop is not None:
                    self._stop(cmd.stop, cmd.reason)
                now = time.monotonic()
                self._resumed = (now - self._last_actuate) * 1e3 > self.link.idle_after_ms
                self._last_actuate = now
                self._next_cmd = (cmd.mode, cmd.tau_hip, cmd.tau_knee)
                if not self.lockstep:  # real time: the rig applies it at its next tick
                    self._flush_command()
                self._ticks += 1
                self._clamped += cmd.clamped
                self._damping += cmd.mode is p.Mode.DAMPING
                if cmd.reason and cmd.mode is not p.Mode.TORQUE:
                    self.last_safety = cmd.reason
                self._pending = (
                    tau_hip,
                    tau_knee,
                    cmd.tau_hip,
                    cmd.tau_knee,
                    int(cmd.mode),
                    int(cmd.clamped),
                )
                return cmd.tau_hip, cmd.tau_knee
            except BackendStop:
                raise
            except BaseException:  # Ctrl-C, a bug: the rig must not keep the last torques
                self._torque_off()
                raise

    def advance(self) -> None:
        """Wait for the next reading: lockstep, the one after this command; real time, the
        newest that arrived (the controller runs at the rig's rate)."""
        with self._lock:
            try:
                self._raise_if_stopped()
                if self.lockstep:
                    # lockstep: one command a tick, the last actuate's (or the one before)
                    self._flush_command(self._next_cmd or self._last_cmd)
                    want = self._cmd_seq
                    self._wait_reading(lambda msg, seq: msg.cmd_seq >= want, "")
                else:
                    last = self._seq_in.last
                    self._wait_reading(lambda msg, seq: seq > last, "")
                    self._drain()
                self._sensors = self._convert(self._msg)
                self._add_row()
                self._last_actuate = time.monotonic()  # the controller is active, not idle
            except BackendStop:
                raise
            except BaseException:
                self._torque_off()
                raise

    def step_info(self) -> dict[str, Any]:
        """Link statistics of the episode so far (``info`` of the env's steps)."""
        lat = self._latencies
        return {
            "link_readings": self._readings,
            "link_lost": self._lost,
            "link_rejected": self.drops.total - self._drops0,
            "link_rejects": {
                k: v - self._drops0_by.get(k, 0) for k, v in self.drops.as_dict().items()
            },
            "link_latency_median_ms": percentile_ms(lat, 50),
            "link_latency_p99_ms": percentile_ms(lat, 99),
            "link_clamped_ticks": self._clamped,
            "link_damping_ticks": self._damping,
            "link_ticks": self._ticks,
        }

    def close(self) -> None:
        """Torques off, end the session (BYE), close the socket, save the log. Idempotent."""
        if self._closed:
            return
        got = self._lock.acquire(timeout=1.0)
        try:
            if self._closed:
                return
            if self._peer is not None:
                self._torque_off()
                for _ in range(self.link.torque_off_repeats):
                    self._send(p.MsgType.BYE, p.Bye())
            self._closed = True
            self._finish_log()
            self._sock.close()
        finally:
            if got:
                self._lock.release()
        if self._idle is not None and self._idle is not threading.current_thread():
            self._idle.join(timeout=1.0)

    def __enter__(self) -> RigIO:
        return self

    def __exit__(self, *exc) -> None:
        self.close()

    # -- emulator-only ------------------------------------------------------------------------

    def place_emulated(self, qpos) -> None:
        """Ask an emulator to put the leg at rest at the planar ``qpos`` (PLACE)."""
        if not self.emulated:
            raise RuntimeError("place_emulated: the rig is not an emulator; place the leg by hand")
        with self._lock:
            self._request(p.MsgType.PLACE, p.Place(*(float(v) for v in qpos)))

    def ping(self, ident: int) -> float:
        """Round trip (s) of a PING to the rig and its PONG."""
        with self._lock:
            t0 = time.perf_counter()
            self._send(p.MsgType.PING, p.Ping(ident, t0))
            deadline = time.monotonic() + self.link.ack_timeout_ms / 1e3
            while True:
                pkt = self._recv(deadline - time.monotonic())
                if pkt is None:
                    raise RigUnreachable(f"no PONG from {self._addr_text()}")
                if pkt.type is p.MsgType.PONG and pkt.msg.ident == ident:
                    return time.perf_counter() - t0
                if pkt.type is p.MsgType.SENSOR:
                    self._accept_sensor(pkt)

    # -- internals: link ----------------------------------------------------------------------

    def _resolve_operator(self, operator: str | Operator) -> Operator:
        if callable(operator):
            return operator
        choices = {"prompt": prompt_operator, "emulator": emulator_operator, "auto": None}
        if operator not in choices:
            raise ValueError(
                f"operator: expected one of {sorted(choices)} or a callable, found {operator!r}"
            )
        if operator == "auto":
            return lambda req: (emulator_operator if self.emulated else prompt_operator)(req)
        return choices[operator]

    def _addr_text(self) -> str:
        return f"{self.address[0]}:{self.address[1]}"

    def _check_open(self) -> None:
        if self._closed:
            raise RuntimeError("the RigIO is closed")

    def _handshake(self) -> None:
        nonce = self._rng.getrandbits(32)
        hello = p.encode(p.MsgType.HELLO, 0, 0, p.Hello(nonce, p.text("legjump", p.NAME_BYTES)))
        timeout = self.link.handshake_timeout_ms / 1e3
        for _ in range(self.link.handshake_tries):
            self._sendto(hello, self.address)
            deadline = time.monotonic() + timeout
            while (left := deadline - time.monotonic()) > 0:
                got = self._recv_raw(left)
                if got is None:
                    break
                data, addr = got
                pkt = p.decode(data)
                if isinstance(pkt, p.Drop):
                    self.drops[pkt] += 1
                    continue
                if addr != self.address and not (
                    self.address[0] == "localhost" and addr[1] == self.address[1]
                ):
                    self.drops[p.Drop.FOREIGN] += 1
                    continue
                if pkt.type is p.MsgType.REFUSE and pkt.msg.nonce in (nonce, 0):
                    self._sock.close()
                    self._closed = True
                    raise RigRefused(
                        f"the rig at {self._addr_text()} refused the session: "
                        f"{p.untext(pkt.msg.text)}"
                    )
                if pkt.type is p.MsgType.WELCOME and pkt.msg.nonce == nonce:
                    self._welcome(pkt, addr)
                    return
                self.drops[p.Drop.UNEXPECTED] += 1
        self._sock.close()
        self._closed = True
        raise RigUnreachable(
            f"no answer from the rig at {self._addr_text()} to {self.link.handshake_tries} "
            f"HELLOs: is it on (legjump rig emulate --port {self.address[1]})?"
        )

    def _welcome(self, pkt: p.Packet, addr: tuple) -> None:
        w: p.Welcome = pkt.msg
        self._peer = addr
        self.session = w.session
        self.flags = p.RigFlag(w.flags)
        self._seq_in.check(pkt.seq)
        if w.rate_hz != self.rig.firmware.rate_hz:
            self.close()
            raise ValueError(
                f"the rig runs at {w.rate_hz} Hz, the config at {self.rig.firmware.rate_hz} Hz"
            )
        if not self.planar and abs(w.boom_radius - self.robot.boom_radius) > 1e-6:
            self.close()
            raise ValueError(
                f"the rig's boom radius is {w.boom_radius} m, the robot's "
                f"{self.robot.boom_radius} m"
            )
        self.boom_radius, self.pivot_height = w.boom_radius, w.pivot_height

    def _recv_raw(self, timeout: float) -> tuple[bytes, tuple] | None:
        try:
            ready, _, _ = select.select([self._sock], [], [], max(0.0, timeout))
            if not ready:
                return None
            return self._sock.recvfrom(4096)
        except (BlockingIOError, InterruptedError):
            return None
        except OSError:  # ICMP port unreachable (the rig's process is gone), a closed socket
            time.sleep(min(max(timeout, 0.0), 0.001))
            return None

    def _recv(self, timeout: float) -> p.Packet | None:
        """The next packet from the peer that passes the framing, session and sequence rules
        within ``timeout`` s, or None; drops the rest."""
        deadline = time.monotonic() + timeout
        while True:
            got = self._recv_raw(deadline - time.monotonic())
            if got is None:
                if time.monotonic() >= deadline:
                    return None
                continue
            data, addr = got
            pkt = p.decode(data)
            if isinstance(pkt, p.Drop):
                self.drops[pkt] += 1
            elif addr != self._peer:
                self.drops[p.Drop.FOREIGN] += 1
            elif pkt.session != self.session:
                self.drops[p.Drop.SESSION] += 1
            elif (why := self._seq_in.check(pkt.seq)) is not None:
                self.drops[why] += 1
            else:
                if pkt.seq > self._gap_ref + 1 and self._gap_ref:
                    self._lost += pkt.seq - self._gap_ref - 1
                self._gap_ref = pkt.seq
                return pkt

    def _accept_sensor(self, pkt: p.Packet) -> bool:
        """Take a reading unless stale (its rig time does not advance: a frozen sensor)."""
        m: p.SensorMsg = pkt.msg
        if m.rig_time <= self._last_rig_time:
            self.drops[p.Drop.STALE] += 1
            return False
        self._last_rig_time = m.rig_time
        self._msg = m
        self._msg_seq = pkt.seq
        self._last_valid = time.monotonic()
        self._readings += 1
        if m.latency_us != 0xFFFFFFFF and m.cmd_seq not in (self._lat_cmd, self._skip_latency):
            self._lat_cmd = m.cmd_seq
            self._latencies.append(m.latency_us * 1e-6)
        return True

    def _wait_reading(self, want: Callable[[p.SensorMsg, int], bool], what: str) -> None:
        """Take readings until one satisfies ``want``; the watchdog runs from the last valid
        reading."""
        wd = (self.link.lockstep_watchdog_ms if self.lockstep else self.link.watchdog_ms) / 1e3
        if self._resetting:
            wd = max(wd, self.link.ack_timeout_ms / 1e3)
        # lockstep: the rig waits for us between env steps, so the watchdog runs from the
        # command (or the last reading, whichever is later)
        since = max(self._last_valid, self._last_actuate) if self.lockstep else self._last_valid
        while True:
            left = since + wd - time.monotonic()
            if left <= 0:
                self._stop(
                    "link_lost",
                    f"no valid reading from {self._addr_text()} for "
                    f"{1e3 * wd:.0f} ms{' ' + what if what else ''}",
                )
            pkt = self._recv(left)
            if pkt is None or pkt.type is not p.MsgType.SENSOR:
                continue
            if self._accept_sensor(pkt) and want(pkt.msg, pkt.seq):
                return

    def _drain(self) -> None:
        """Take every reading already queued (real time: the newest counts)."""
        while True:
            pkt = self._recv(0.0)
            if pkt is None:
                return
            if pkt.type is p.MsgType.SENSOR:
                self._accept_sensor(pkt)

    def _request(self, msg_type: p.MsgType, msg) -> None:
        """Send an emulator request until its ACK (status 0) arrives."""
        timeout = self.link.ack_timeout_ms / 1e3
        for _ in range(self.link.ack_tries):
            seq = self._send(msg_type, msg)
            deadline = time.monotonic() + timeout
            while (left := deadline - time.monotonic()) > 0:
                pkt = self._recv(left)
                if pkt is None:
                    break
                if pkt.type is p.MsgType.SENSOR:
                    self._accept_sensor(pkt)
                elif pkt.type is p.MsgType.ACK and pkt.msg.acked_seq == seq:
                    if pkt.msg.status:
                        raise ValueError(
                            f"the rig refused {msg_type.name}: "
                            f"{p.RefuseReason(pkt.msg.status).name.lower()}"
                        )
                    self._last_valid = time.monotonic()
                    return
        self._stop(
            "link_lost",
            f"no ACK from {self._addr_text()} to {msg_type.name} after {self.link.ack_tries} tries",
        )

    def _send(self, msg_type: p.MsgType, msg) -> int:
        self._seq_out += 1
        self._sendto(p.encode(msg_type, self.session, self._seq_out, msg), self._peer)
        return self._seq_out

    def _sendto(self, data: bytes, addr) -> None:
        with contextlib.suppress(OSError):  # a gone rig: the watchdog will say so
            self._sock.sendto(data, addr)

    def _send_command(self, mode: p.Mode, th: float, tk: float) -> None:
        answer = self._msg_seq if self._msg is not None else 0
        self._cmd_seq = self._send(p.MsgType.COMMAND, p.CommandMsg(int(mode), th, tk, answer))
        self.modes_sent[mode.name] += 1
        self._last_cmd = (mode, th, tk)

    def _flush_command(self, cmd: tuple | None = None) -> None:
        mode, th, tk = cmd or self._next_cmd
        self._next_cmd = None
        self._send_command(mode, th, tk)
        if self._resumed:  # answers a reading from before a pause: not a link latency
            self._skip_latency = self._cmd_seq
            self._resumed = False

    def _torque_off(self) -> None:
        self._next_cmd = None
        if self._closed or self._peer is None:
            return
        for _ in range(self.link.torque_off_repeats):
            self._send_command(p.Mode.OFF, 0.0, 0.0)
        self.torque_off_sent += 1

    def _stop(self, failure: str, reason: str) -> None:
        """Torques off, remember why, raise :class:`BackendStop`."""
        self._torque_off()
        self._stopped = (failure, reason)
        self.stop_delay_s = time.monotonic() - self._last_valid
        if self._log is not None:
            self._log.meta["stop"] = {"failure": failure, "reason": reason}
        raise BackendStop(failure, reason)

    def _raise_if_stopped(self) -> None:
        if self._closed:
            raise BackendStop("link_lost", "the RigIO is closed")
        if self._stopped is not None:
            failure, reason = self._stopped
            raise BackendStop(failure, reason)

    def _idle_loop(self) -> None:
        """While the controller is silent: real time, hold the pose (OFF during a reset), so
        neither watchdog fires while the policy thinks; lockstep, PING now and then."""
        while not self._closed:
            time.sleep(IDLE_PERIOD_S)
            if self._closed or self._stopped is not None:
                continue
            silent = time.monotonic() - self._last_actuate
            if silent * 1e3 < self.link.idle_after_ms:
                continue
            if not self._lock.acquire(timeout=0.0):
                continue
            try:
                if self._closed or self._stopped is not None:
                    continue
                if self.lockstep:
                    now = time.monotonic()
                    if now - max(self._last_ping, self._last_actuate) > LOCKSTEP_PING_S:
                        self._last_ping = now
                        self._send(p.MsgType.PING, p.Ping(0, now))
                    self._drain()
                    continue
                self._drain()
                if (time.monotonic() - self._last_valid) * 1e3 > self.link.watchdog_ms:
                    self._torque_off()
                    self._stopped = (
                        "link_lost",
                        f"no valid reading from {self._addr_text()}"
                        f" for {self.link.watchdog_ms:.0f} ms (idle)",
                    )
                    continue
                if self._resetting or self._msg is None:  # (before the first reset: OFF too)
                    self._send_command(p.Mode.OFF, 0.0, 0.0)
                    continue
                self._hold(silent)
            except OSError:
                return
            finally:
                self._lock.release()

    def _hold(self, silent: float) -> None:
        m = self._msg
        if self._hold_q is None or self._hold_q[3] != self._last_actuate:
            self._hold_q = (m.q_hip, m.q_knee, self._last_cmd, self._last_actuate)
        qh, qk, (mode, th, tk), _ = self._hold_q
        if silent > self.link.hold_max_s or mode is not p.Mode.TORQUE:
            self._send_command(p.Mode.DAMPING if mode is not p.Mode.OFF else p.Mode.OFF, 0, 0)
            return
        kp, kd = self.link.hold_kp, self.link.hold_kd
        cmd = sanitise_command(
            th + kp * (qh - m.q_hip) - kd * m.dq_hip,
            tk + kp * (qk - m.q_knee) - kd * m.dq_knee,
            m.q_hip,
            m.q_knee,
            m.dq_hip,
            m.dq_knee,
            None if self.planar else m.boom_yaw,
            None if self.planar else m.boom_pitch,
            m.faults,
            self.limits,
        )
        if cmd.stop is not None:
            self._torque_off()
            self._stopped = (cmd.stop, cmd.reason)
            return
        answer = self._msg_seq
        self._cmd_seq = self._send(
            p.MsgType.COMMAND, p.CommandMsg(int(cmd.mode), cmd.tau_hip, cmd.tau_knee, answer)
        )
        self.modes_sent[cmd.mode.name] += 1

    # -- internals: readings, stats, log ------------------------------------------------------

    def _convert(self, m: p.SensorMsg) -> Sensors:
        if self.planar:
            x, z, vx, vz = m.boom_yaw, m.boom_pitch, m.d_boom_yaw, m.d_boom_pitch
        else:
            x, z, vx, vz = boom_to_planar(
                self.robot,
                self.boom_radius,
                self.pivot_height,
                m.boom_yaw,
                m.boom_pitch,
                m.q_hip,
                m.q_knee,
                m.d_boom_yaw,
                m.d_boom_pitch,
                m.dq_hip,
                m.dq_knee,
                *self._tilt(m),
            )
        return Sensors(
            m.q_hip,
            m.q_knee,
            m.dq_hip,
            m.dq_knee,
            x,
            z,
            vx,
            vz,
            bool(m.contact),
            m.rig_time - self._t0,
        )

    def _tilt(self, m: p.SensorMsg) -> tuple[float | None, float]:
        """The leg plane's lean (rad) and its rate: the roll mount's pitch + roll, or None
        (the rigid mount's: the pitch)."""
        if self.flags & p.RigFlag.ROLL_MOUNT:
            return m.boom_pitch + m.boom_roll, m.d_boom_pitch + m.d_boom_roll
        return None, 0.0

    def _reset_stats(self) -> None:
        self._readings = 0
        self._lost = 0
        self._gap_ref = getattr(self, "_gap_ref", 0)
        self._latencies: list[float] = []
        self._lat_cmd = -1
        self._skip_latency = -1
        self._drops0 = self.drops.total
        self._drops0_by = self.drops.as_dict()
        self._clamped = 0
        self._damping = 0
        self._ticks = 0
        self._hold_q = None
        self._msg_seq = getattr(self, "_msg_seq", 0)
        self.last_safety = ""
        self._wall0 = time.monotonic()

    def _start_log(self) -> None:
        if self.log_dir is None:
            self._log = None
            return
        from leg_env.config import to_dict

        t = self.terrain
        self._log = TickLog(
            {
                "terrain": t.to_dict() if t is not None else None,
                "episode": self.episode,
                "rig": self._addr_text(),
                "flags": [f.name for f in p.RigFlag if f and self.flags & f],
                "torque_limit": self.robot.torque_limit.hip,
                "robot_params": to_dict(self.robot),
            }
        )
        self._pending = None
        self._add_row()

    def _add_row(self) -> None:
        if self._log is None:
            return
        m, s = self._msg, self._sensors
        pend = self._pending or (math.nan, math.nan, math.nan, math.nan, -1, 0)
        self._pending = None
        known = m.latency_us != 0xFFFFFFFF and m.cmd_seq != self._skip_latency
        lat = m.latency_us * 1e-3 if known else math.nan
        self._log.add(
            (
                s.time,
                time.monotonic() - self._wall0,
                self._msg_seq,
                m.q_hip,
                m.q_knee,
                m.dq_hip,
                m.dq_knee,
                m.boom_yaw,
                m.boom_pitch,
                m.boom_roll,
                s.x,
                s.z,
                s.vx,
                s.vz,
                float(m.contact),
                float(m.faults),
                float(m.mode),
                m.tau_hip,
                m.tau_knee,
                *pend[:4],
                float(pend[4]),
                float(pend[5]),
                lat,
                float(self._lost),
                float(self.drops.total - self._drops0),
            )
        )

    def _finish_log(self) -> None:
        log, self._log = self._log, None
        if log is None or not log.rows:
            return
        log.meta.setdefault("outcome", "stopped: " + self._stopped[0] if self._stopped else "")
        log.meta["link"] = {k: v for k, v in self.step_info().items() if k != "link_rejects"}
        log.meta["rejects"] = self.step_info()["link_rejects"]
        name = self.terrain.name if self.terrain is not None else "rig"
        self.last_log = log.save(self.log_dir / f"{name}-episode-{self.episode:03d}.npz")

    def mark_outcome(self, outcome: str) -> None:
        """Name how the episode ended in its log (the env calls it)."""
        if self._log is not None:
            self._log.meta["outcome"] = outcome
