"""The hardware backend's safety rules as one pure function, :func:`sanitise_command`.

Whatever a policy or the controller asks for, :class:`leg_env.hardware.rig_io.RigIO` sends the
rig what this function returns for the latest reading. In order:

1. a stopping fault bit (driver fault, over-temperature, e-stop) → OFF, stop ``rig_fault``;
2. a boom angle outside ``safety.boom_yaw_deg`` / ``boom_pitch_deg`` → OFF, stop ``boom_limit``;
3. a joint beyond its hard limit → OFF, stop ``joint_limit``;
4. a joint beyond its soft limit, or a torque request that is not finite → DAMPING (the rig's
   τ = -k q̇; the torques returned are that);
5. otherwise TORQUE with each torque clamped to ±its limit.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import NamedTuple

from leg_env.hardware.config import RigConfig, deg_to_rad
from leg_env.hardware.protocol import STOP_FAULTS, Fault, Mode
from leg_env.robot import RobotParams


@dataclass(frozen=True)
class SafetyLimits:
    """The limits of :func:`sanitise_command` in SI units (rad, N m, N m s/rad)."""

    tau_hip: float
    tau_knee: float
    soft_hip: tuple[float, float]
    soft_knee: tuple[float, float]
    hard_hip: tuple[float, float]
    hard_knee: tuple[float, float]
    yaw: tuple[float, float]
    pitch: tuple[float, float]
    damping_gain: float

    @classmethod
    def from_config(cls, robot: RobotParams, rig: RigConfig) -> SafetyLimits:
        s = rig.safety
        return cls(
            robot.torque_limit.hip,
            robot.torque_limit.knee,
            deg_to_rad(s.joint_soft_deg.hip),
            deg_to_rad(s.joint_soft_deg.knee),
            deg_to_rad(s.joint_hard_deg.hip),
            deg_to_rad(s.joint_hard_deg.knee),
            deg_to_rad(s.boom_yaw_deg),
            deg_to_rad(s.boom_pitch_deg),
            rig.firmware.damping_gain,
        )


class SafeCommand(NamedTuple):
    """What to send: ``mode`` and the torques (N m) the rig will apply; ``clamped``: a torque
    was cut to its limit; ``stop``: the failure to end the episode with (None: go on);
    ``reason``: why the command differs from the request (empty if it does not)."""

    mode: Mode
    tau_hip: float
    tau_knee: float
    clamped: bool
    stop: str | None
    reason: str


def _outside(v: float, lo_hi: tuple[float, float]) -> bool:
    return v < lo_hi[0] or v > lo_hi[1]


def sanitise_command(
    tau_hip: float,
    tau_knee: float,
    q_hip: float,
    q_knee: float,
    dq_hip: float,
    dq_knee: float,
    yaw: float | None,
    pitch: float | None,
    faults: int,
    limits: SafetyLimits,
) -> SafeCommand:
    """The command that is safe to send for a request of (tau_hip, tau_knee) (N m) at a reading
    (rad, rad/s; ``yaw``/``pitch`` None on a rig without a boom) with its fault bits."""

    def damp(reason: str) -> SafeCommand:
        k = limits.damping_gain
        return SafeCommand(Mode.DAMPING, -k * dq_hip, -k * dq_knee, False, None, reason)

    if faults & STOP_FAULTS:
        names = [f.name.lower() for f in Fault if f and f & STOP_FAULTS and faults & f]
        return SafeCommand(Mode.OFF, 0.0, 0.0, False, "rig_fault", f"rig fault: {', '.join(names)}")
    if yaw is not None and (_outside(yaw, limits.yaw) or _outside(pitch, limits.pitch)):
        return SafeCommand(
            Mode.OFF,
            0.0,
            0.0,
            False,
            "boom_limit",
            f"boom at yaw {math.degrees(yaw):.1f} deg, pitch {math.degrees(pitch):.1f} deg: "
            f"outside yaw [{math.degrees(limits.yaw[0]):.0f}, {math.degrees(limits.yaw[1]):.0f}]"
            f", pitch [{math.degrees(limits.pitch[0]):.0f}, {math.degrees(limits.pitch[1]):.0f}]",
        )
    for name, q, hard in (("hip", q_hip, limits.hard_hip), ("knee", q_knee, limits.hard_knee)):
        if _outside(q, hard):
            return SafeCommand(
                Mode.OFF,
                0.0,
                0.0,
                False,
                "joint_limit",
                f"{name} at {math.degrees(q):.1f} deg beyond its hard limits "
                f"[{math.degrees(hard[0]):.1f}, {math.degrees(hard[1]):.1f}]",
            )
    for name, q, soft in (("hip", q_hip, limits.soft_hip), ("knee", q_knee, limits.soft_knee)):
        if _outside(q, soft):
            return damp(
                f"{name} at {math.degrees(q):.1f} deg beyond its soft limits "
                f"[{math.degrees(soft[0]):.1f}, {math.degrees(soft[1]):.1f}]: damping"
            )
    if not (math.isfinite(tau_hip) and math.isfinite(tau_knee)):
        return damp(f"torque request ({tau_hip}, {tau_knee}) is not finite: damping")
    lh, lk = limits.tau_hip, limits.tau_knee
    th = lh if tau_hip > lh else (-lh if tau_hip < -lh else tau_hip)
    tk = lk if tau_knee > lk else (-lk if tau_knee < -lk else tau_knee)
    clamped = th != tau_hip or tk != tau_knee
    return SafeCommand(Mode.TORQUE, th, tk, clamped, None, "torque clamped" if clamped else "")
