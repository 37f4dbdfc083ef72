"""The emulated rig: the boom model of :mod:`leg_env.hardware.rig_model` behind the wire protocol.

It serves one controller at a time on 127.0.0.1 (``legjump rig emulate --port P``), like the
rig's firmware would:

* quantised encoders, noisy velocity and torque readings, a contact switch with a threshold,
  drives with a first-order bandwidth and the torque limit (``--ideal``: none of these);
* modes OFF, DAMPING (τ = -k q̇) and TORQUE; its own command watchdog: no valid command for
  ``firmware.watchdog_ms`` → DAMPING, ``off_after_ms`` later → OFF (real time only);
* TERRAIN and PLACE, the emulator-only messages: the terrain to lay along the arc, and the
  operator's placing of the leg at rest (the leg is then held until the first TORQUE command);
* **lockstep** (one physics tick per valid command, a reading after each: deterministic, for
  tests) or **real time** (1 kHz by the wall clock, each command applied at the next tick);
* faults (:class:`FaultSpec`): loss and corruption of datagrams both ways, a delay of the
  readings, a sensor freeze (readings repeat, rig time stands), a driver fault bit, and the
  process dying (``kill_at``).

Run it in a thread (:meth:`RigEmulator.start`, tests) or as a process (the command line,
:func:`spawn_emulator`).
"""

from __future__ import annotations

import dataclasses
import heapq
import math
import os
import random
import select
import socket
import subprocess
import sys
import threading
import time
from dataclasses import dataclass
from typing import Any

from leg_env.hardware import protocol as p
from leg_env.hardware.config import RigConfig, load_rig_config
from leg_env.hardware.rig_model import RigPhysics
from leg_env.robot import RobotParams, load_robot
from leg_env.sim import standing_qpos
from leg_env.terrain import Segment, Terrain, load_terrain

SPIN_S = 0.0003
"""s before a tick the real-time loop stops sleeping and spins (select's wake-up is ~0.1 ms
late; spinning the rest keeps the period jitter far under the 0.5 ms aim)."""
LATE_TICKS = 5
"""Ticks a real-time emulator may fall behind before it skips them rather than catch up."""
LOCKSTEP_POLL_S = 0.05
"""s a lockstep emulator waits for a packet before looking at its stop flag."""
LOOPBACK = "127.0.0.1"
READY = "rig emulator listening on"
"""First line the process prints (then the address), which :func:`spawn_emulator` waits for."""


@dataclass(frozen=True)
class FaultSpec:
    """Faults the emulator injects. Times are s of rig time after the last PLACE.

    Attributes:
        loss: probability that a datagram is lost, each direction.
        delay_ms: readings leave the rig this late.
        corrupt: probability that a datagram has one byte changed, each direction.
        freeze_ms: the sensors freeze this long: readings repeat the last values and rig time.
        freeze_at: when the freeze begins.
        motor_fault_at: when the driver fault bit comes on (the drives go off; a PLACE clears it).
        kill_at: when the emulator dies without a word (the process exits; a thread stops).
    """

    loss: float = 0.0
    delay_ms: float = 0.0
    corrupt: float = 0.0
    freeze_ms: float = 0.0
    freeze_at: float = 0.3
    motor_fault_at: float | None = None
    kill_at: float | None = None

    def __post_init__(self) -> None:
        for f in ("loss", "corrupt"):
            if not 0 <= getattr(self, f) <= 1:
                raise ValueError(f"faults: {f} must be in [0, 1], found {getattr(self, f)}")
        for f in ("delay_ms", "freeze_ms", "freeze_at"):
            if getattr(self, f) < 0:
                raise ValueError(f"faults: {f} must be >= 0, found {getattr(self, f)}")

    @classmethod
    def parse(cls, text: str | None) -> FaultSpec:
        """``"loss=0.05,delay_ms=3,corrupt=0.01,freeze_ms=20,motor_fault_at=0.4"``."""
        if not text:
            return cls()
        names = [f.name for f in dataclasses.fields(cls)]
        values: dict[str, float] = {}
        for item in text.split(","):
            key, sep, value = item.partition("=")
            key = key.strip()
            if not sep or key not in names:
                raise ValueError(f"faults: expected KEY=VALUE with KEY in {names}, found {item!r}")
            try:
                values[key] = float(value)
            except ValueError:
                raise ValueError(f"faults: {key} needs a number, found {value!r}") from None
        return cls(**values)


class _Session:
    def __init__(self, ident: int, addr: tuple, nonce: int, now: float) -> None:
        self.id, self.addr, self.nonce = ident, addr, nonce
        self.seq_in = p.SeqFilter()
        self.last_packet = now
        self.last_command = now


class RigEmulator:
    """The emulated rig on a UDP port of 127.0.0.1 (0: a free one; see :attr:`address`).

    Args:
        robot, rig: the leg and ``configs/robot/rig.yaml`` (defaults: the bundled ones).
        port: UDP port; 0 picks a free one.
        lockstep: one physics tick per command instead of 1 kHz real time.
        boom: False runs the planar model of ``MujocoIO`` (base on two slides, no boom).
        ideal: no quantisation, noise, contact threshold or drive lag.
        faults: what to inject.
        seed: of the noise and fault draws.
        terrain: the terrain before any TERRAIN message.
        exit_on_kill: ``kill_at`` ends the process (True for the command line).

    Attributes:
        stats: counters for tests and the end-of-run line: packets by type, drops by rule,
            sessions, refusals, commands by mode, ticks, late ticks.
    """

    def __init__(
        self,
        robot: RobotParams | None = None,
        rig: RigConfig | None = None,
        *,
        port: int = 0,
        lockstep: bool = False,
        boom: bool = True,
        ideal: bool = False,
        faults: FaultSpec | None = None,
        seed: int = 0,
        terrain: Terrain | str = "flat",
        exit_on_kill: bool = False,
    ) -> None:
        self.robot = robot or load_robot()
        self.rig = load_rig_config(rig)
        self.rig.check_robot(self.robot)
        self.lockstep, self.boom, self.ideal = lockstep, boom, ideal
        self.faults = faults or FaultSpec()
        self.exit_on_kill = exit_on_kill
        self.dt = self.rig.dt
        self._rng = random.Random(seed)
        self._sock = socket.socket(socket.AF_INET, socket.SOCK_DGRAM)
        self._sock.setsockopt(socket.SOL_SOCKET, socket.SO_RCVBUF, 1 << 20)
        self._sock.bind((LOOPBACK, port))
        self._sock.setblocking(False)
        self.address: tuple[str, int] = self._sock.getsockname()
        self._stop = threading.Event()
        self._thread: threading.Thread | None = None
        self.session: _Session | None = None
        self._seq_out = 0
        self._readings_sent = 0
        self._delayed: list[tuple[float, int, bytes, tuple]] = []
        self.stats: dict[str, Any] = {
            "received": {t.name: 0 for t in p.MsgType},
            "drops": p.DropCounter(),
            "sessions": 0,
            "refused": 0,
            "commands": {m.name: 0 for m in p.Mode},
            "ticks": 0,
            "late_ticks": 0,
            "sent": 0,
        }
        self.mode_log: list[tuple[float, int]] = []
        """(wall time, mode) of every command acted on, for tests (bounded)."""
        self._set_terrain(load_terrain(terrain) if isinstance(terrain, str) else terrain)

    # -- life cycle ---------------------------------------------------------------------------

    def start(self) -> RigEmulator:
        """Serve in a daemon thread until :meth:`stop`."""
        self._thread = threading.Thread(target=self.serve, name="rig-emulator", daemon=True)
        self._thread.start()
        return self

    def stop(self, timeout: float = 2.0) -> None:
        self._stop.set()
        if self._thread is not None:
            self._thread.join(timeout)
            self._thread = None
        self._sock.close()

    def __enter__(self) -> RigEmulator:
        return self.start()

    def __exit__(self, *exc) -> None:
        self.stop()

    def serve(self) -> None:
        """Run until :meth:`stop` (or a ``kill_at`` fault)."""
        try:
            if self.lockstep:
                while not self._stop.is_set():
                    due = self._delayed[0][0] - time.perf_counter() if self._delayed else 1.0
                    self._poll(max(0.0, min(LOCKSTEP_POLL_S, due)))
                    self._housekeeping(time.perf_counter())
            else:
                self._serve_real_time()
        except OSError:
            if not self._stop.is_set():
                raise

    def _serve_real_time(self) -> None:
        next_tick = time.perf_counter()
        while not self._stop.is_set():
            now = time.perf_counter()
            if now < next_tick:
                wait = next_tick - now - SPIN_S
                due = self._delayed[0][0] - now if self._delayed else wait
                self._poll(max(0.0, min(wait, due)))
                self._flush_delayed(time.perf_counter())
                continue
            self._tick(now)
            self._flush_delayed(time.perf_counter())
            next_tick += self.dt
            if now - next_tick > LATE_TICKS * self.dt:
                # fell behind (a model rebuild, a busy machine): go on from now, as firmware
                # would, instead of a burst of catch-up ticks
                self.stats["late_ticks"] += 1
                next_tick = now + self.dt
            self._housekeeping(now)

    # -- per tick -----------------------------------------------------------------------------

    def _set_terrain(self, terrain: Terrain) -> None:
        self.physics = RigPhysics(self.robot, self.rig, terrain, self.dt, self.boom)
        self.terrain = terrain
        self._place(standing_qpos(self.robot, terrain, 0.25))

    def _place(self, qpos) -> None:
        self.physics.place(*(float(v) for v in qpos))
        self.rig_time = 0.0
        self.held = True
        self.faults_on = p.Fault.NONE
        self.mode = p.Mode.OFF
        self._command: p.CommandMsg | None = None
        self._command_seq = 0
        self._command_latency = 0xFFFFFFFF
        self._tau = [0.0, 0.0]
        self._frozen: tuple | None = None
        self._sent_at: dict[int, float] = {}

    def _tick(self, now: float) -> None:
        """One physics period with the current command, then a reading."""
        f, t = self.faults, self.rig_time
        if f.kill_at is not None and t >= f.kill_at:
            self._die()
            return
        if f.motor_fault_at is not None and t >= f.motor_fault_at:
            self.faults_on |= p.Fault.DRIVER
        if not self.lockstep and self.session is not None:
            silent = (now - self.session.last_command) * 1e3
            fw = self.rig.firmware
            if silent > fw.watchdog_ms + fw.off_after_ms:
                self.mode = p.Mode.OFF
                self.faults_on |= p.Fault.WATCHDOG
            elif silent > fw.watchdog_ms:
                self.mode = min(self.mode, p.Mode.DAMPING)
                self.faults_on |= p.Fault.WATCHDOG
        if self.faults_on & p.STOP_FAULTS:
            self.mode = p.Mode.OFF
        tau = self._drive_torques()
        if not self.held:
            self.physics.step(*tau)
        self.rig_time += self.dt
        self.stats["ticks"] += 1
        self._send_reading(now)

    def _drive_torques(self) -> tuple[float, float]:
        _, v, _, _ = self.physics.state()
        lim = (self.robot.torque_limit.hip, self.robot.torque_limit.knee)
        if self.mode is p.Mode.TORQUE and self._command is not None:
            want = [self._command.tau_hip, self._command.tau_knee]
        elif self.mode is p.Mode.DAMPING:
            k = self.rig.motor.damping_gain
            want = [-k * v[2], -k * v[3]]
        else:
            want = [0.0, 0.0]
        want = [max(-lim[i], min(lim[i], want[i])) for i in range(2)]
        bw = self.rig.motor.bandwidth_hz
        if self.ideal or bw <= 0:
            self._tau = want
        else:
            a = 1.0 - math.exp(-2 * math.pi * bw * self.dt)
            self._tau = [self._tau[i] + a * (want[i] - self._tau[i]) for i in range(2)]
        return self._tau[0], self._tau[1]

    def _reading(self) -> p.SensorMsg:
        q, v, tau, touch = self.physics.state()
        s = self.rig.sensors
        if not self.ideal:
            rng = self._rng
            jq = 2 * math.pi / (1 << s.joint_encoder_bits)
            bq = 2 * math.pi / (1 << s.boom_encoder_bits)
            if self.boom:
                q[0], q[1], q[4] = (round(q[i] / bq) * bq for i in (0, 1, 4))
            q[2], q[3] = round(q[2] / jq) * jq, round(q[3] / jq) * jq
            bn = s.boom_velocity_noise * (1.0 if self.boom else self.rig.boom.radius)
            v = [
                v[0] + rng.gauss(0, bn),
                v[1] + rng.gauss(0, bn),
                v[2] + rng.gauss(0, s.velocity_noise),
                v[3] + rng.gauss(0, s.velocity_noise),
                v[4] + (rng.gauss(0, bn) if q[4] or v[4] else 0.0),
            ]
            tau = (tau[0] + rng.gauss(0, s.torque_noise), tau[1] + rng.gauss(0, s.torque_noise))
            contact = touch > s.contact_threshold
        else:
            contact = touch > 0.0
        return p.SensorMsg(
            self.rig_time,
            self._command_seq,
            self._command.answer if self._command is not None else 0,
            self._command_latency,
            *q[:4],
            *v[:4],
            *tau,
            q[4],
            v[4],
            int(contact),
            int(self.faults_on),
            int(self.mode),
            0,
        )

    def _send_reading(self, now: float) -> None:
        if self.session is None:
            return
        f = self.faults
        t_freeze = self.rig_time - f.freeze_at
        if f.freeze_ms > 0 and 0 <= t_freeze < f.freeze_ms / 1e3:
            if self._frozen is None:
                self._frozen = self._reading()
            msg = self._frozen
        else:
            msg = self._reading()
        seq = self._next_seq()
        self._readings_sent += 1
        self._sent_at[seq] = (now, self._readings_sent)
        if len(self._sent_at) > 512:
            for k in sorted(self._sent_at)[:256]:
                del self._sent_at[k]
        data = p.encode(p.MsgType.SENSOR, self.session.id, seq, msg)
        self._send(data, self.session.addr, f.delay_ms / 1e3, now)

    # -- sending and receiving ----------------------------------------------------------------

    def _next_seq(self) -> int:
        self._seq_out += 1
        return self._seq_out

    def _send(self, data: bytes, addr: tuple, delay: float = 0.0, now: float = 0.0) -> None:
        f = self.faults
        if f.loss and self._rng.random() < f.loss:
            return
        if f.corrupt and self._rng.random() < f.corrupt:
            data = self._corrupted(data)
        if delay > 0:
            heapq.heappush(self._delayed, (now + delay, self._seq_out, data, addr))
            return
        self._sendto(data, addr)

    def _sendto(self, data: bytes, addr: tuple) -> None:
        try:
            self._sock.sendto(data, addr)
            self.stats["sent"] += 1
        except OSError:  # the peer's port is gone (ICMP): UDP goes on
            pass

    def _flush_delayed(self, now: float) -> None:
        while self._delayed and self._delayed[0][0] <= now:
            _, _, data, addr = heapq.heappop(self._delayed)
            self._sendto(data, addr)

    def _corrupted(self, data: bytes) -> bytes:
        b = bytearray(data)
        i = self._rng.randrange(len(b))
        b[i] ^= 1 << self._rng.randrange(8)
        return bytes(b)

    def _poll(self, timeout: float) -> None:
        """Handle every datagram that arrives within ``timeout`` s (at least those queued)."""
        try:
            ready, _, _ = select.select([self._sock], [], [], timeout)
        except (OSError, ValueError):
            return
        while ready:
            try:
                data, addr = self._sock.recvfrom(4096)
            except (BlockingIOError, InterruptedError):
                return
            except OSError:  # e.g. ICMP port unreachable from a gone controller
                continue
            self._handle(data, addr, time.perf_counter())

    def _handle(self, data: bytes, addr: tuple, now: float) -> None:
        f = self.faults
        if f.loss and self._rng.random() < f.loss:
            return
        if f.corrupt and self._rng.random() < f.corrupt:
            data = self._corrupted(data)
        pkt = p.decode(data)
        drops = self.stats["drops"]
        if isinstance(pkt, p.Drop):
            drops[pkt] += 1
            if pkt is p.Drop.VERSION and p.hello_version(data) is not None:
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
        self._send(p.encode(msg_type, s.id, self._next_seq(), msg), s.addr)

    def _refuse(self, addr: tuple, nonce: int, reason: p.RefuseReason, text: str) -> None:
        self.stats["refused"] += 1
        msg = p.Refuse(nonce, int(reason), p.text(text))
        self._send(p.encode(p.MsgType.REFUSE, 0, 0, msg), addr)

    def _on_hello(self, pkt: p.Packet, addr: tuple, now: float) -> None:
        hello: p.Hello = pkt.msg
        s = self.session
        if s is not None and (s.addr != addr or s.nonce != hello.nonce):
            who = f"{s.addr[0]}:{s.addr[1]}"
            self._refuse(
                addr,
                hello.nonce,
                p.RefuseReason.BUSY,
                f"busy: controller {who} holds session {s.id:08x}",
            )
            return
        if s is None:
            s = self.session = _Session(self._rng.getrandbits(32) | 1, addr, hello.nonce, now)
            self.stats["sessions"] += 1
            self._seq_out = 0
            self._place(standing_qpos(self.robot, self.terrain, 0.25))
        flags = p.RigFlag.EMULATED
        if self.lockstep:
            flags |= p.RigFlag.LOCKSTEP
        if not self.boom:
            flags |= p.RigFlag.PLANAR
        elif self.rig.boom.mount == "roll":
            flags |= p.RigFlag.ROLL_MOUNT
        b = self.rig.boom
        msg = p.Welcome(
            hello.nonce, s.id, self.rig.firmware.rate_hz, int(flags), b.radius, b.pivot_height
        )
        self._reply(p.MsgType.WELCOME, msg)
        if self.lockstep:
            self._send_reading(now)

    def _end_session(self) -> None:
        self.session = None
        self.mode = p.Mode.OFF
        self._command = None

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
        self._command_latency = 0xFFFFFFFF if sent is None else int((now - sent[0]) * 1e6)
        self._command, self._command_seq = cmd, pkt.seq
        if not self.faults_on & p.STOP_FAULTS:
            self.mode = mode
        self.faults_on &= ~p.Fault.WATCHDOG
        if mode is p.Mode.TORQUE:
            self.held = False
        if self.lockstep:
            self._tick(now)

    def _on_terrain(self, pkt: p.Packet, now: float) -> None:
        m: p.TerrainMsg = pkt.msg
        try:
            if not 1 <= m.n_segments <= p.MAX_SEGMENTS:
                raise ValueError(f"n_segments {m.n_segments}")
            v = m.segments
            segs = tuple(
                Segment(v[4 * i], v[4 * i + 1], v[4 * i + 2], v[4 * i + 3])
                for i in range(m.n_segments)
            )
            terrain = Terrain(p.untext(m.name), segs, (m.goal_lo, m.goal_hi), m.start)
            self._set_terrain(terrain)
            status = 0
        except (ValueError, TypeError):
            status = int(p.RefuseReason.INVALID)
        self._reply(p.MsgType.ACK, p.Ack(int(p.MsgType.TERRAIN), status, pkt.seq))

    def _on_place(self, pkt: p.Packet, now: float) -> None:
        m: p.Place = pkt.msg
        self._place((m.x, m.z, m.q_hip, m.q_knee))
        self._reply(p.MsgType.ACK, p.Ack(int(p.MsgType.PLACE), 0, pkt.seq))
        if self.lockstep:
            self._send_reading(now)

    def _housekeeping(self, now: float) -> None:
        s = self.session
        if s is not None and (now - s.last_packet) * 1e3 > self.rig.firmware.session_timeout_ms:
            self._end_session()
        if self.lockstep:
            self._flush_delayed(now)

    def _die(self) -> None:
        if self.exit_on_kill:
            os._exit(137)
        self._stop.set()
        self._sock.close()


def spawn_emulator(*args: str, timeout: float = 30.0) -> tuple[subprocess.Popen, tuple[str, int]]:
    """Start ``legjump rig emulate --port 0 ARGS`` as a process; returns it and its address.

    The caller stops it (``terminate()`` then ``wait()``); :func:`stop_process` does both.
    """
    cmd = [sys.executable, "-m", "leg_env.hardware.emulator", "--port", "0", *args]
    proc = subprocess.Popen(cmd, stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
    deadline = time.monotonic() + timeout
    while time.monotonic() < deadline:
        ready, _, _ = select.select([proc.stdout], [], [], max(0.0, deadline - time.monotonic()))
        if not ready:
            break
        line = proc.stdout.readline()
        if not line:
            break
        if line.startswith(READY):
            host, port = line.split()[len(READY.split())].rsplit(":", 1)
            return proc, (host, int(port))
    stop_process(proc)
    raise RuntimeError(f"the emulator did not start: {proc.stderr.read()[-2000:]}")


def stop_process(proc: subprocess.Popen, timeout: float = 5.0) -> int:
    """Terminate ``proc`` (SIGKILL after ``timeout`` s), reap it, and keep what it printed in
    ``proc.output`` (stdout) and ``proc.errors`` (stderr). Idempotent."""
    if getattr(proc, "output", None) is not None:
        return proc.returncode
    if proc.poll() is None:
        proc.terminate()
    try:
        out, err = proc.communicate(timeout=timeout)
    except subprocess.TimeoutExpired:
        proc.kill()
        out, err = proc.communicate(timeout=timeout)
    proc.output, proc.errors = out or "", err or ""
    return proc.returncode


def main(argv: list[str] | None = None) -> int:
    """``python -m leg_env.hardware.emulator`` = ``legjump rig emulate`` (without the CLI)."""
    import argparse

    parser = argparse.ArgumentParser(prog="legjump rig emulate")
    add_arguments(parser)
    return run(parser.parse_args(argv))


def add_arguments(parser) -> None:
    rig = load_rig_config()
    parser.add_argument(
        "--port",
        type=int,
        default=rig.link.port,
        help=f"UDP port on 127.0.0.1 (default {rig.link.port}; 0: a free one)",
    )
    parser.add_argument(
        "--lockstep",
        action="store_true",
        help="one physics tick per command (deterministic; for tests)",
    )
    parser.add_argument(
        "--no-boom", action="store_true", help="the planar model of MujocoIO instead of the boom"
    )
    parser.add_argument(
        "--ideal",
        action="store_true",
        help="noise off: no quantisation, sensor noise, contact threshold, drive lag",
    )
    parser.add_argument(
        "--faults",
        default=None,
        help="e.g. loss=0.05,delay_ms=3,corrupt=0.01,freeze_ms=20,freeze_at=0.3,"
        "motor_fault_at=0.5,kill_at=0.4 (times: s after a PLACE)",
    )
    parser.add_argument("--seed", type=int, default=0, help="noise and fault draws")
    parser.add_argument("--rig", default=None, help="rig YAML (default configs/robot/rig.yaml)")
    parser.add_argument(
        "--mount",
        choices=["rigid", "roll"],
        default=None,
        help="the leg's mount on the boom (default: the rig YAML's)",
    )


def run(args) -> int:
    rig = load_rig_config(args.rig)
    if args.mount is not None:
        rig = load_rig_config(rig, boom={"mount": args.mount})
    emulator = RigEmulator(
        rig=rig,
        port=args.port,
        lockstep=args.lockstep,
        boom=not args.no_boom,
        ideal=args.ideal,
        faults=FaultSpec.parse(args.faults),
        seed=args.seed,
        exit_on_kill=True,
    )
    host, port = emulator.address
    mode = "lockstep" if args.lockstep else "real time"
    model = "planar, no boom" if args.no_boom else f"boom, {rig.boom.mount} mount"
    print(f"{READY} {host}:{port} ({mode}, {model}{', ideal' if args.ideal else ''})", flush=True)
    try:
        emulator.serve()
    finally:
        s = emulator.stats
        print(
            f"rig emulator: {s['sessions']} session(s), {s['refused']} refused, {s['ticks']} "
            f"ticks, commands {s['commands']}, drops "
            f"{ {k.value: v for k, v in s['drops'].items()} }",
            flush=True,
        )
        emulator.stop()
    return 0


if __name__ == "__main__":
    import signal

    signal.signal(signal.SIGTERM, lambda *a: sys.exit(0))
    try:
        sys.exit(main())
    except KeyboardInterrupt:
        sys.exit(130)
