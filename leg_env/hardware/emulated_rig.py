"""One tick of the emulated rig: firmware modes and watchdog, drives, physics, sensors.

:class:`EmulatedRig` is what the firmware of the rig would do each period, without the link:

* modes OFF, DAMPING (τ = -k q̇) and TORQUE; the command watchdog (no valid command for
  ``firmware.watchdog_ms`` → DAMPING, ``off_after_ms`` later → OFF; the caller says how long
  the controller has been silent, or None in lockstep);
* a stop fault bit (driver, over-temperature, e-stop) forces OFF;
* drives with a first-order bandwidth, clamped to the torque limit;
* quantised encoders, noisy velocity and torque readings and a contact switch with a
  threshold (``ideal``: none of these, nor the drive lag);
* after a PLACE the leg is held (the operator's hand) until the first TORQUE command; a PLACE
  outside the joints' limits or the boom's stops is refused (:meth:`EmulatedRig.place_error`).
"""

from __future__ import annotations

import math
import random

from leg_env.hardware import protocol as p
from leg_env.hardware.boom import planar_to_boom
from leg_env.hardware.config import RigConfig
from leg_env.hardware.rig_model import RigPhysics
from leg_env.robot import RobotParams
from leg_env.terrain import Terrain


class EmulatedRig:
    """The rig's state between ticks (see the module docstring); noise draws from ``rng``."""

    def __init__(
        self,
        robot: RobotParams,
        rig: RigConfig,
        terrain: Terrain,
        boom: bool,
        ideal: bool,
        rng: random.Random,
    ) -> None:
        self.robot, self.rig, self.boom, self.ideal = robot, rig, boom, ideal
        self.dt = rig.dt
        self._rng = rng
        self.set_terrain(terrain)

    def set_terrain(self, terrain: Terrain) -> None:
        """Rebuild the model with ``terrain`` laid along the arc (then :meth:`place`)."""
        self.physics = RigPhysics(self.robot, self.rig, terrain, self.dt, self.boom)
        self.terrain = terrain

    def place_error(self, m: p.Place) -> str | None:
        """Why the operator cannot put the leg at the planar pose of a PLACE (m, rad), or None:
        a joint outside the robot's ``joint_limits_deg``; with the boom, a base height out of
        its reach or boom angles outside ``boom.yaw_stops_deg`` / ``pitch_stops_deg``."""
        limits = self.robot.joint_limits_deg
        for name, q, (lo, hi) in (
            ("q_hip", m.q_hip, limits.hip),
            ("q_knee", m.q_knee, limits.knee),
        ):
            if not lo <= math.degrees(q) <= hi:
                return f"{name} {math.degrees(q):g} deg outside the joint limits [{lo}, {hi}]"
        if not self.boom:
            return None
        b = self.rig.boom
        if not abs(m.z - b.pivot_height) < b.radius:
            return f"z {m.z:g} m out of the boom's reach ({b.radius} m about {b.pivot_height} m)"
        tilt = b.mount == "rigid"
        angles = planar_to_boom(self.robot, b.geometry, m.x, m.z, m.q_hip, m.q_knee, tilt)
        for name, a, (lo, hi) in zip(
            ("yaw", "pitch"), angles, (b.yaw_stops_deg, b.pitch_stops_deg)
        ):
            if not lo <= math.degrees(a) <= hi:
                return f"boom {name} {math.degrees(a):g} deg outside the stops [{lo}, {hi}]"
        return None

    def place(self, qpos) -> None:
        """The operator puts the leg at rest at the planar ``qpos``: rig time 0, drives OFF,
        faults cleared, the leg held until a TORQUE command."""
        self.physics.place(*(float(v) for v in qpos))
        self.rig_time = 0.0
        self.held = True
        self.faults_on = p.Fault.NONE
        self.off()
        self.command_seq = 0
        self.command_latency = p.NO_LATENCY
        self._tau = [0.0, 0.0]
        self._frozen: p.SensorMsg | None = None

    def off(self) -> None:
        """Drives OFF and no command (a session ended, the rig shuts down)."""
        self.mode = p.Mode.OFF
        self.command: p.CommandMsg | None = None

    def command_in(self, cmd: p.CommandMsg, mode: p.Mode, seq: int, latency_us: int) -> None:
        """A valid command (``seq``, ``latency_us`` after the reading it answers) is in force;
        a stop fault keeps the drives OFF."""
        self.command, self.command_seq, self.command_latency = cmd, seq, latency_us
        if not self.faults_on & p.STOP_FAULTS:
            self.mode = mode
        self.faults_on &= ~p.Fault.WATCHDOG
        if mode is p.Mode.TORQUE:
            self.held = False

    def tick(self, silent_ms: float | None, motor_fault: bool) -> None:
        """One physics period with the command in force; ``silent_ms`` since the last valid
        command (None: no watchdog), ``motor_fault``: the driver fault bit comes on."""
        if motor_fault:
            self.faults_on |= p.Fault.DRIVER
        if silent_ms is not None:
            fw = self.rig.firmware
            if silent_ms > fw.watchdog_ms + fw.off_after_ms:
                self.mode = p.Mode.OFF
                self.faults_on |= p.Fault.WATCHDOG
            elif silent_ms > fw.watchdog_ms:
                self.mode = min(self.mode, p.Mode.DAMPING)
                self.faults_on |= p.Fault.WATCHDOG
        if self.faults_on & p.STOP_FAULTS:
            self.mode = p.Mode.OFF
        tau = self._drive_torques()
        if not self.held:
            self.physics.step(*tau)
        self.rig_time += self.dt

    def _drive_torques(self) -> tuple[float, float]:
        _, v, _, _ = self.physics.state()
        lim = (self.robot.torque_limit.hip, self.robot.torque_limit.knee)
        if self.mode is p.Mode.TORQUE and self.command is not None:
            want = [self.command.tau_hip, self.command.tau_knee]
        elif self.mode is p.Mode.DAMPING:
            k = self.rig.firmware.damping_gain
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

    def reading(self, frozen: bool = False) -> p.SensorMsg:
        """The sensors now; ``frozen``: the values of the freeze's first reading again."""
        if not frozen:
            self._frozen = None
            return self._measure()
        if self._frozen is None:
            self._frozen = self._measure()
        return self._frozen

    def _measure(self) -> p.SensorMsg:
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
            self.command_seq,
            self.command.answer if self.command is not None else 0,
            self.command_latency,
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
