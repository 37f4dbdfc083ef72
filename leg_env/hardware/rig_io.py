"""``RigIO``: the IO backend of the rig (or of its emulator) over the UDP protocol.

``sense()`` is the latest valid reading, converted to the planar :class:`Sensors` by the boom
geometry (:func:`leg_env.hardware.boom.reading_to_sensors`); ``actuate(tau)`` passes the request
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
times: one datagram may be lost); the env turns it into a terminated episode. The link itself
is :class:`leg_env.hardware.link.RigLink`, the stops and the idle hold between steps
:class:`leg_env.hardware.supervision.Supervisor`, the per-tick log
:class:`leg_env.hardware.episode_log.EpisodeLog`.
"""

from __future__ import annotations

import atexit
import math
import random
import threading
import time
import weakref
from pathlib import Path
from typing import Any

import numpy as np

from leg_env.backend import BackendStop, IOBackend, Sensors
from leg_env.hardware import protocol as p
from leg_env.hardware.boom import BoomFlight, BoomGeometry, reading_to_sensors
from leg_env.hardware.config import RigConfig, load_rig_config
from leg_env.hardware.episode_log import EpisodeLog
from leg_env.hardware.link import LinkLost, RigLink, parse_address
from leg_env.hardware.placing import Operator, PlaceRequest, resolve_operator
from leg_env.hardware.safety import SafetyLimits
from leg_env.hardware.supervision import Supervisor, safe_command
from leg_env.robot import RobotParams, load_robot
from leg_env.terrain import Terrain


def _closer(ref: weakref.ref) -> None:
    io = ref()
    if io is not None:
        io.close()


class RigIO(IOBackend):
    """The rig's IO backend (see the module docstring).

    Args:
        address: the rig, ``"HOST:PORT"`` (default from ``configs/rig/driver.yaml``).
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
        self._operator = resolve_operator(operator)
        self.log_dir = Path(log_dir) if log_dir is not None else None
        self._lock = threading.RLock()
        self.link = RigLink(self.address, self.rig.link)
        self.terrain: Terrain | None = None
        self._sensors: Sensors | None = None
        self._t0 = 0.0
        self._next_cmd: tuple | None = None
        self._resumed = False
        self.episode = -1
        self.last_safety = ""
        self.recorder = EpisodeLog(self.log_dir)
        self._welcome(self.link.handshake(random.Random(seed).getrandbits(32)))
        self.supervisor = Supervisor(self.link, self.limits, self._lock, self.planar)
        atexit.register(_closer, weakref.ref(self))
        self.supervisor.start()

    def _welcome(self, w: p.Welcome) -> None:
        if w.rate_hz != self.rig.firmware.rate_hz:
            self._torque_off()
            self.link.bye_and_close()
            raise ValueError(
                f"the rig runs at {w.rate_hz} Hz, the config at {self.rig.firmware.rate_hz} Hz"
            )
        if not self.planar and abs(w.boom_radius - self.robot.boom_radius) > 1e-6:
            self._torque_off()
            self.link.bye_and_close()
            raise ValueError(
                f"the rig's boom radius is {w.boom_radius} m, the robot's "
                f"{self.robot.boom_radius} m"
            )
        self.geometry = BoomGeometry(w.boom_radius, w.pivot_height, w.mount_angle)

    # -- properties --------------------------------------------------------------------------

    @property
    def flags(self) -> p.RigFlag:
        return self.link.flags

    @property
    def session(self) -> int:
        return self.link.session

    @property
    def drops(self) -> p.DropCounter:
        """Datagrams dropped by a protocol rule in the whole session, by rule."""
        return self.link.drops

    @property
    def modes_sent(self) -> dict[str, int]:
        return self.link.modes_sent

    @property
    def torque_off_sent(self) -> int:
        """Torque-off bursts sent (each ``link.torque_off_repeats`` commands)."""
        return self.link.torque_off_sent

    @property
    def stop_delay_s(self) -> float:
        """s from the last valid reading to the latest stop."""
        return self.supervisor.stop_delay_s

    @property
    def last_log(self) -> Path | None:
        """The latest episode log written (None before one)."""
        return self.recorder.last_log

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
        return self.link.sock.getsockname()

    @property
    def effective_mass(self) -> float:
        """kg the planner may lump at the base on this rig: the leg plus the boom's I/R² from the
        rig's description (``rig.yaml``'s tube and counterweight masses, what the operator
        declares), whatever the emulator's physics."""
        return self.robot.mass + (0.0 if self.planar else self.rig.boom.added_mass)

    @property
    def flight(self) -> BoomFlight | None:
        """The flight on the boom for the planner (:class:`BoomFlight`: x = R·ψ spins up as the
        boom pitches up); None without a boom (a planar rig flies ballistically)."""
        return None if self.planar else BoomFlight(self.geometry)

    def foot_reach(self, slide: float) -> float | None:
        """m the planner may put a touchdown off the base for a planted foot to slide at most
        ``slide`` m radially (:meth:`BoomGeometry.touchdown_reach`); None where nothing slides:
        no boom, or the roll mount (its hinge takes the foot's radial motion up)."""
        if self.planar or self.flags & p.RigFlag.ROLL_MOUNT:
            return None
        return self.geometry.touchdown_reach(slide)

    # -- the IOBackend contract ---------------------------------------------------------------

    def set_terrain(self, terrain: Terrain) -> None:
        """Tell the rig the terrain: an emulator lays it along the arc (TERRAIN); on a real
        rig it is the operator's to build, and this only remembers it."""
        with self._lock:
            self._check_open()
            self.terrain = terrain
            if not self.emulated:
                return
            self._request(p.MsgType.TERRAIN, p.terrain_to_msg(terrain))

    def reset(self, qpos: np.ndarray) -> Sensors:
        """Torques off, the operator places the leg at ``qpos`` [x, z, hip, knee], and the
        first reading after that is time 0."""
        sup, link = self.supervisor, self.link
        with self._lock:
            self._check_open()
            self._finish_log()
            sup.clear()
            sup.resetting = True
            self._torque_off()
        try:
            # without the lock: the idle thread keeps sending OFF while a person places the leg
            q = tuple(float(v) for v in qpos)
            self._operator(PlaceRequest(q, self.terrain, self))
            with self._lock:
                sup.raise_if_stopped()
                after = link.seq_in.last
                link.last_rig_time = -math.inf  # the rig's time may start again
                link.last_valid = time.monotonic()
                self._wait_reading(lambda m, seq: seq > after, "after the placing")
        finally:
            sup.resetting = False
        with self._lock:
            self._t0 = link.msg.rig_time
            self._sensors = self._convert(link.msg)
            link.stats.restart()
            self.last_safety = ""
            self.episode += 1
            self._start_log()
            sup.last_actuate = time.monotonic()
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
                self.supervisor.raise_if_stopped()
                cmd = safe_command(self.link, tau_hip, tau_knee, self.limits, self.planar)
                if cmd.stop is not None:
                    self._stop(cmd.stop, cmd.reason)
                now = time.monotonic()
                idle = (now - self.supervisor.last_actuate) * 1e3
                self._resumed = idle > self.rig.link.idle_after_ms
                self.supervisor.last_actuate = now
                self._next_cmd = (cmd.mode, cmd.tau_hip, cmd.tau_knee)
                if not self.lockstep:  # real time: the rig applies it at its next tick
                    self._flush_command()
                stats = self.link.stats
                stats.ticks += 1
                stats.clamped += cmd.clamped
                stats.damping += cmd.mode is p.Mode.DAMPING
                if cmd.reason and cmd.mode is not p.Mode.TORQUE:
                    self.last_safety = cmd.reason
                self.recorder.request(tau_hip, tau_knee, cmd)
                return cmd.tau_hip, cmd.tau_knee
            except BackendStop:
                raise
            except BaseException:  # Ctrl-C, a bug: the rig must not keep the last torques
                self._torque_off()
                raise

    def advance(self) -> None:
        """Wait for the next reading: lockstep, the one after this command; real time, the
        newest that arrived (the controller runs at the rig's rate)."""
        link = self.link
        with self._lock:
            try:
                self.supervisor.raise_if_stopped()
                if self.lockstep:
                    # lockstep: one command a tick, the last actuate's (or the one before)
                    self._flush_command(self._next_cmd or link.last_cmd)
                    want = link.cmd_seq
                    self._wait_reading(lambda msg, seq: msg.cmd_seq >= want, "")
                else:
                    last = link.seq_in.last
                    self._wait_reading(lambda msg, seq: seq > last, "")
                    link.drain()
                self._sensors = self._convert(link.msg)
                self.recorder.row(link.msg, self._sensors, link.msg_seq, link.stats)
                self.supervisor.last_actuate = time.monotonic()  # active, not idle
            except BackendStop:
                raise
            except BaseException:
                self._torque_off()
                raise

    def step_info(self) -> dict[str, Any]:
        """Link statistics of the episode so far (``info`` of the env's steps)."""
        return self.link.stats.info()

    def close(self) -> None:
        """Torques off, end the session (BYE), close the socket, save the log. Idempotent."""
        if self.link.closed:
            return
        got = self._lock.acquire(timeout=1.0)
        try:
            if self.link.closed:
                return
            self._torque_off()
            self.link.bye_and_close()
            self._finish_log()
        finally:
            if got:
                self._lock.release()
        self.supervisor.join(timeout=1.0)

    def __enter__(self) -> RigIO:
        return self

    def __exit__(self, *exc) -> None:
        self.close()

    def mark_outcome(self, outcome: str) -> None:
        """Name how the episode ended in its log (the env calls it)."""
        self.recorder.note("outcome", outcome)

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
            return self.link.ping(ident)

    # -- internals ----------------------------------------------------------------------------

    def _check_open(self) -> None:
        if self.link.closed:
            raise RuntimeError("the RigIO is closed")

    def _wait_reading(self, want, what: str) -> None:
        """The link's wait with this rig's watchdog; no reading in time is ``link_lost``."""
        cfg, sup = self.rig.link, self.supervisor
        wd = (cfg.lockstep_watchdog_ms if self.lockstep else cfg.watchdog_ms) / 1e3
        if sup.resetting:
            wd = max(wd, cfg.ack_timeout_ms / 1e3)
        # lockstep: the rig waits for us between env steps, so the watchdog runs from the
        # command (or the last reading, whichever is later)
        since = self.link.last_valid
        if self.lockstep:
            since = max(since, sup.last_actuate)
        try:
            self.link.wait_reading(want, since, wd, what)
        except LinkLost as exc:
            self._stop("link_lost", str(exc))

    def _request(self, msg_type: p.MsgType, msg) -> None:
        try:
            self.link.request(msg_type, msg)
        except LinkLost as exc:
            self._stop("link_lost", str(exc))

    def _flush_command(self, cmd: tuple | None = None) -> None:
        mode, th, tk = cmd or self._next_cmd
        self._next_cmd = None
        self.link.send_command(mode, th, tk)
        if self._resumed:  # answers a reading from before a pause: not a link latency
            self.link.stats.skip_latency = self.link.cmd_seq
            self._resumed = False

    def _torque_off(self) -> None:
        self._next_cmd = None
        self.link.torque_off()

    def _stop(self, failure: str, reason: str) -> None:
        """Torques off, remember why (also in the log), raise :class:`BackendStop`."""
        self._next_cmd = None
        self.recorder.note("stop", {"failure": failure, "reason": reason})
        self.supervisor.stop(failure, reason)

    def _convert(self, m: p.SensorMsg) -> Sensors:
        return reading_to_sensors(m, self.robot, self.geometry, self.flags, self._t0)

    def _start_log(self) -> None:
        from leg_env.config import to_dict

        t = self.terrain
        self.recorder.start(
            {
                "terrain": t.to_dict() if t is not None else None,
                "episode": self.episode,
                "rig": self.link.text,
                "flags": [f.name for f in p.RigFlag if f and self.flags & f],
                "torque_limit": self.robot.torque_limit.hip,
                "robot_params": to_dict(self.robot),
            }
        )
        self.recorder.row(self.link.msg, self._sensors, self.link.msg_seq, self.link.stats)

    def _finish_log(self) -> None:
        stopped = self.supervisor.stopped
        name = self.terrain.name if self.terrain is not None else "rig"
        self.recorder.finish(
            f"{name}-episode-{self.episode:03d}",
            "stopped: " + stopped[0] if stopped else "",
            self.step_info(),
        )
