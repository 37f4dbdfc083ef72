"""The emulated rig: :class:`leg_env.hardware.emulated_rig.EmulatedRig` behind the protocol.

It serves one controller at a time on 127.0.0.1 (``legjump rig emulate --port P``; another
address only with a shared key), like the rig's firmware would: sessions (HELLO → WELCOME, a
second controller refused), a reading each tick, at most ``firmware.datagrams_per_tick``
datagrams taken per tick (a flood waits in the socket, the loop keeps its period), commands
checked by the protocol's rules and the firmware's staleness rule, TERRAIN and PLACE
(the emulator-only messages: the terrain to lay along the arc, the operator's placing of the
leg; both range-checked), and the faults of :class:`leg_env.hardware.faults.FaultSpec`. Two modes:
**lockstep** (one physics tick per valid command, a reading after each: deterministic, for
tests) or **real time** (1 kHz by the wall clock, each command applied at the next tick).

Run it in a thread (:meth:`RigEmulator.start`, tests) or as a process
(:mod:`leg_env.hardware.emulator_cli`). Whichever way it stops, :meth:`RigEmulator.stop` turns
the drives off, tells a controller in session so with a last reading, and closes the socket.
"""

from __future__ import annotations

import os
import random
import secrets
import select
import socket
import threading
import time
from typing import Any

from leg_env.env_config import load_env_config
from leg_env.hardware import protocol as p
from leg_env.hardware.config import RigConfig, link_key, load_rig_config
from leg_env.hardware.emulated_rig import EmulatedRig
from leg_env.hardware.faults import IN, OUT, FaultInjector, FaultSpec
from leg_env.robot import RobotParams, load_robot
from leg_env.sim import standing_qpos
from leg_env.terrain import Terrain, load_terrain

SPIN_S = 0.0003
"""s before a tick the real-time loop stops sleeping and spins (select's wake-up is ~0.1 ms
late; spinning the rest keeps the period jitter far under the 0.5 ms aim)."""
LATE_TICKS = 5
"""Ticks a real-time emulator may fall behind before it skips them rather than catch up."""
LOCKSTEP_POLL_S = 0.05
"""s a lockstep emulator waits for a packet before looking at its stop flag."""
LOOPBACK = "127.0.0.1"


class _Session:
    def __init__(self, ident: int, addr: tuple, nonce: int, now: float, seq_in: p.SeqFilter):
        self.id, self.addr, self.nonce = ident, addr, nonce
        self.seq_in = seq_in
        self.last_packet = now
        self.last_command = now


class RigEmulator:
    """The emulated rig on a UDP port of ``host`` (0: a free one; see :attr:`address`).

    Args:
        robot, rig: the leg and the rig's settings (defaults: the bundled ``leg`` and
            ``configs/rig/``); its ``link.key_file`` keys the link (every datagram tagged,
            untagged ones dropped).
        port: UDP port; 0 picks a free one.
        host: the address to listen on; off loopback only with ``link.key_file``.
        lockstep: one physics tick per command instead of 1 kHz real time.
        boom: False runs the planar model of ``MujocoIO`` (base on two slides, no boom).
        ideal: no quantisation, noise, contact threshold or drive lag.
        faults: what to inject.
        seed: of the noise and fault draws.
        terrain: the terrain before any TERRAIN message.
        exit_on_kill: ``kill_at`` ends the process (True for the command line).

    Attributes:
        stats: counters for tests and the end-of-run line: packets by type, drops by rule,
            sessions, refusals, commands by mode, ticks, late ticks, PLACE requests refused.

    Raises:
        ValueError: ``port`` out of range, ``host`` off loopback without a key, or the
            address cannot be bound (in use, not this machine's).
    """

    def __init__(
        self,
        robot: RobotParams | None = None,
        rig: RigConfig | None = None,
        *,
        port: int = 0,
        host: str = LOOPBACK,
        lockstep: bool = False,
        boom: bool = True,
        ideal: bool = False,
        faults: FaultSpec | None = None,
        seed: int = 0,
        terrain: Terrain | str = "flat",
        exit_on_kill: bool = False,
    ) -> None:
        self.robot = robot or load_robot()
        # m, the base height the leg is placed at when a session opens or the terrain changes:
        # the env's standing pose (one value, configs/env/legjump.yaml)
        self.stand_height = load_env_config().stand_height
        self.rig = load_rig_config(rig)
        self.rig.check_robot(self.robot)
        self.lockstep, self.boom, self.ideal = lockstep, boom, ideal
        self.faults = faults or FaultSpec()
        self.exit_on_kill = exit_on_kill
        self.dt = self.rig.dt
        self._rng = random.Random(seed)
        self.injector = FaultInjector(self.faults, self._rng)
        if not 0 <= port <= 65535:
            raise ValueError(f"port must be in [0, 65535], found {port}")
        self._key = link_key(self.rig.link, host)
        self._sock = socket.socket(socket.AF_INET, socket.SOCK_DGRAM)
        try:
            self._sock.setsockopt(socket.SOL_SOCKET, socket.SO_RCVBUF, 1 << 20)
            self._sock.bind((host, port))
        except OSError as exc:
            self._sock.close()
            raise ValueError(
                f"port {port}: cannot listen on {host}:{port} ({exc.strerror})"
            ) from exc
        self._sock.setblocking(False)
        self.address: tuple[str, int] = self._sock.getsockname()
        self._stop = threading.Event()
        self._thread: threading.Thread | None = None
        self._closed = False
        self.session: _Session | None = None
        self._seq_out = 0
        self._readings_sent = 0
        self._sent_at: dict[int, tuple[float, int]] = {}
        self.stats: dict[str, Any] = {
            "received": {t.name: 0 for t in p.MsgType},
            "drops": p.DropCounter(),
            "sessions": 0,
            "refused": 0,
            "commands": {m.name: 0 for m in p.Mode},
            "ticks": 0,
            "late_ticks": 0,
            "sent": 0,
            "place_refused": 0,
        }
        self.mode_log: list[tuple[float, int]] = []
        """(wall time, mode) of every command acted on, for tests (bounded)."""
        t = load_terrain(terrain) if isinstance(terrain, str) else terrain
        self.model = EmulatedRig(self.robot, self.rig, t, boom, ideal, self._rng)
        self._place(standing_qpos(self.robot, t, self.stand_height))

    @property
    def terrain(self) -> Terrain:
        """The terrain laid along the arc (the latest TERRAIN's)."""
        return self.model.terrain

    @property
    def mode(self) -> p.Mode:
        """The drives' mode now."""
        return self.model.mode

    # -- life cycle ---------------------------------------------------------------------------

    def start(self) -> RigEmulator:
        """Serve in a daemon thread until :meth:`stop`."""
        self._thread = threading.Thread(target=self.serve, name="rig-emulator", daemon=True)
        self._thread.start()
        return self

    def stop(self, timeout: float = 2.0) -> None:
        """Stop serving, turn the drives off (a controller in session gets a last reading that
        says so), close the socket. Idempotent."""
        self._stop.set()
        if self._thread is not None and self._thread is not threading.current_thread():
            self._thread.join(timeout)
            self._thread = None
        if self._closed:
            return
        self.model.off()
        self.injector.clear()  # what is held would arrive after the drives are off
        if self.session is not None:
            self.model.tick(None, False)
            self._send_reading(time.perf_counter(), faults=False)
        self._closed = True
        self._sock.close()

    def __enter__(self) -> RigEmulator:
        return self.start()

    def __exit__(self, *exc) -> None:
        self.stop()

    def serve(self) -> None:
        """Run until :meth:`stop` (or a ``kill_at`` fault)."""
        try:
            if self.lockstep:
                per_tick = self.rig.firmware.datagrams_per_tick
                while not self._stop.is_set():
                    due = self.injector.next_due()
                    wait = LOCKSTEP_POLL_S if due is None else due - time.perf_counter()
                    self._poll(max(0.0, min(LOCKSTEP_POLL_S, wait)), per_tick)
                    self._housekeeping(time.perf_counter())
            else:
                self._serve_real_time()
        except OSError:
            if not self._stop.is_set():
                raise

    def _serve_real_time(self) -> None:
        """1 kHz by the wall clock; between ticks at most ``firmware.datagrams_per_tick``
        datagrams are taken (the rest wait in the socket until the next period)."""
        per_tick = self.rig.firmware.datagrams_per_tick
        next_tick = time.perf_counter()
        left = per_tick
        while not self._stop.is_set():
            now = time.perf_counter()
            if now < next_tick:
                wait = next_tick - now - SPIN_S
                due = self.injector.next_due()
                wait = max(0.0, wait if due is None else min(wait, due - now))
                if left:
                    left -= self._poll(wait, left)
                else:
                    time.sleep(wait)
                self._release_held(time.perf_counter())
                continue
            left = per_tick
            self._tick(now)
            self._release_held(time.perf_counter())
            next_tick += self.dt
            if now - next_tick > LATE_TICKS * self.dt:
                # fell behind (a model rebuild, a busy machine): go on from now, as firmware
                # would, instead of a burst of catch-up ticks
                self.stats["late_ticks"] += 1
                next_tick = now + self.dt
            self._housekeeping(now)

    # -- per tick -----------------------------------------------------------------------------

    def _place(self, qpos) -> None:
        self.model.place(qpos)
        self._sent_at = {}

    def _tick(self, now: float) -> None:
        """One physics period with the current command, then a reading."""
        f, t = self.faults, self.model.rig_time
        if f.kill_at is not None and t >= f.kill_at:
            self._die()
            return
        silent = None
        if not self.lockstep and self.session is not None:
            silent = (now - self.session.last_command) * 1e3
        self.model.tick(silent, f.motor_fault_at is not None and t >= f.motor_fault_at)
        self.stats["ticks"] += 1
        self._send_reading(now)

    def _send_reading(self, now: float, faults: bool = True) -> None:
        if self.session is None:
            return
        msg = self.model.reading(faults and self.faults.frozen(self.model.rig_time))
        seq = self._next_seq()
        self._readings_sent += 1
        self._sent_at[seq] = (now, self._readings_sent)
        if len(self._sent_at) > 512:
            for k in sorted(self._sent_at)[:256]:
                del self._sent_at[k]
        data = p.encode(p.MsgType.SENSOR, self.session.id, seq, msg, key=self._key)
        if faults:
            self._send(data, self.session.addr)
        else:
            self._sendto(data, self.session.addr)

    # -- sending and receiving ----------------------------------------------------------------

    def _next_seq(self) -> int:
        self._seq_out += 1
        return self._seq_out

    def _send(self, data: bytes, addr: tuple) -> None:
        # held from now, not from the tick's time: what is sent later must not leave earlier
        data = self.injector.through(data, addr, OUT, time.perf_counter())
        if data is not None:
            self._sendto(data, addr)

    def _sendto(self, data: bytes, addr: tuple) -> None:
        try:
            self._sock.sendto(data, addr)
            self.stats["sent"] += 1
        except OSError:  # the peer's port is gone (ICMP): UDP goes on
            pass

    def _release_held(self, now: float) -> None:
        """Send or act on the delayed datagrams that are due."""
        for direction, data, addr in self.injector.due(now):
            if direction == OUT:
                self._sendto(data, addr)
            else:
                self._handle(data, addr, now)

    def _poll(self, timeout: float, most: int) -> int:
        """Take the datagrams queued or arriving within ``timeout`` s, at most ``most`` of them;
        returns how many were taken."""
        try:
            ready, _, _ = select.select([self._sock], [], [], timeout)
        except (OSError, ValueError):
            return 0
        if not ready:
            return 0
        for taken in range(most):
            try:
                data, addr = self._sock.recvfrom(4096)
            except (BlockingIOError, InterruptedError):
                return taken
            except OSError:  # e.g. ICMP port unreachable from a gone controller
                continue
            now = time.perf_counter()
            data = self.injector.through(data, addr, IN, now)
            if data is not None:
                self._handle(data, addr, now)
        return most

    def _handle(self, data: bytes, addr: tuple, now: float) -> None:
        pkt = p.decode(data, self._key)
        drops = self.stats["drops"]
        if isinstance(pkt, p.Drop):
            drops[pkt] += 1
            if pkt is p.Drop.VERSION and p.hello_version(data, self._key) is not None:
                self._refuse(addr, 0, p.RefuseReason.VERSION, f"rig speaks version {p.VERSION}")
            return
        self.stats["received"][pkt.type.name] += 1
        if pkt.type is p.MsgType.HELLO:
            self._on_hello(pkt, addr, now)
            return
        s = self.session
        if s is None or pkt.session != s.id:
            drops[p.Drop.SESSION] += 1
            return
        if addr != s.addr:
            drops[p.Drop.FOREIGN] += 1
            return
        why = s.seq_in.check(pkt.seq)
        if why is not None:
            drops[why] += 1
            return
        s.last_packet = now
        handler = {
            p.MsgType.COMMAND: self._on_command,
            p.MsgType.BYE: self._on_bye,
            p.MsgType.PING: self._on_ping,
            p.MsgType.TERRAIN: self._on_terrain,
            p.MsgType.PLACE: self._on_place,
        }.get(pkt.type)
        if handler is None:
            drops[p.Drop.UNEXPECTED] += 1
            return
        handler(pkt, now)

    def _reply(self, msg_type: p.MsgType, msg) -> None:
        s = self.session
        self._send(p.encode(msg_type, s.id, self._next_seq(), msg, key=self._key), s.addr)

    def _refuse(self, addr: tuple, nonce: int, reason: p.RefuseReason, text: str) -> None:
        self.stats["refused"] += 1
        msg = p.Refuse(nonce, int(reason), p.text(text))
        self._send(p.encode(p.MsgType.REFUSE, 0, 0, msg, key=self._key), addr)

    # -- messages -----------------------------------------------------------------------------

    def _on_hello(self, pkt: p.Packet, addr: tuple, now: float) -> None:
        hello: p.Hello = pkt.msg
        s = self.session
        if s is not None and (s.addr != addr or s.nonce != hello.nonce):
            # nothing of the holder (address, session id): they would help a forger
            self._refuse(
                addr, hello.nonce, p.RefuseReason.BUSY, "busy: another controller holds the rig"
            )
            return
        if s is None:
            # the session id is a secret of the two ends: from the OS, not the seeded draws
            link = self.rig.link
            seq_in = p.SeqFilter(link.seq_window, link.seq_window_per_s)
            s = self.session = _Session(secrets.randbits(32) | 1, addr, hello.nonce, now, seq_in)
            self.stats["sessions"] += 1
            self._seq_out = 0
            self._place(standing_qpos(self.robot, self.model.terrain, self.stand_height))
        flags = p.RigFlag.EMULATED
        if self.lockstep:
            flags |= p.RigFlag.LOCKSTEP
        if not self.boom:
            flags |= p.RigFlag.PLANAR
        elif self.rig.boom.mount == "roll":
            flags |= p.RigFlag.ROLL_MOUNT
        b = self.rig.boom
        msg = p.Welcome(
            hello.nonce,
            s.id,
            self.rig.firmware.rate_hz,
            int(flags),
            b.radius,
            b.pivot_height,
            b.mount_angle,
        )
        self._reply(p.MsgType.WELCOME, msg)
        if self.lockstep:
            self._send_reading(now)

    def _end_session(self) -> None:
        self.session = None
        self.model.off()

    def _on_bye(self, pkt: p.Packet, now: float) -> None:
        self._end_session()

    def _on_ping(self, pkt: p.Packet, now: float) -> None:
        self._reply(p.MsgType.PONG, p.Pong(*pkt.msg))

    def _on_command(self, pkt: p.Packet, now: float) -> None:
        cmd: p.CommandMsg = pkt.msg
        try:
            mode = p.Mode(cmd.mode)
        except ValueError:
            self.stats["drops"][p.Drop.MALFORMED] += 1
            return
        stale = self.rig.firmware.command_stale_ms / 1e3 * self.rig.firmware.rate_hz
        sent = self._sent_at.get(cmd.answer)
        too_old = sent is None or self._readings_sent - sent[1] > stale
        if mode is p.Mode.TORQUE and too_old:
            # torques computed from a reading older than command_stale_ms (or from one never
            # sent) are not applied; OFF and DAMPING always are: they only make the rig safer
            self.stats["drops"][p.Drop.STALE] += 1
            return
        self.session.last_command = now
        self.stats["commands"][mode.name] += 1
        if len(self.mode_log) < 100_000:
            self.mode_log.append((now, int(mode)))
        latency = p.NO_LATENCY if sent is None else int((now - sent[0]) * 1e6)
        self.model.command_in(cmd, mode, pkt.seq, latency)
        if self.lockstep:
            self._tick(now)

    def _on_terrain(self, pkt: p.Packet, now: float) -> None:
        try:
            terrain = p.terrain_from_msg(pkt.msg)
            self.model.set_terrain(terrain)
            self._place(standing_qpos(self.robot, terrain, self.stand_height))
            status = 0
        except (ValueError, TypeError):
            status = int(p.RefuseReason.INVALID)
        self._reply(p.MsgType.ACK, p.Ack(int(p.MsgType.TERRAIN), status, pkt.seq))

    def _on_place(self, pkt: p.Packet, now: float) -> None:
        m: p.Place = pkt.msg
        if self.model.place_error(m) is not None:
            self.stats["place_refused"] += 1
            self._reply(
                p.MsgType.ACK, p.Ack(int(p.MsgType.PLACE), int(p.RefuseReason.INVALID), pkt.seq)
            )
            return
        self._place((m.x, m.z, m.q_hip, m.q_knee))
        self._reply(p.MsgType.ACK, p.Ack(int(p.MsgType.PLACE), 0, pkt.seq))
        if self.lockstep:
            self._send_reading(now)

    def _housekeeping(self, now: float) -> None:
        s = self.session
        if s is not None and (now - s.last_packet) * 1e3 > self.rig.firmware.session_timeout_ms:
            self._end_session()
        if self.lockstep:
            self._release_held(now)

    def _die(self) -> None:
        if self.exit_on_kill:
            os._exit(137)
        self._stop.set()
        self._closed = True
        self._sock.close()
