"""Boom geometry: the rig's encoder angles ↔ the planar base position the controller uses.

The leg's base is rigid at the end of a boom of radius R whose pivot, at height h0, has a yaw
hinge ψ (about the vertical) and a pitch hinge φ (about the horizontal tangent). The leg is
mounted on the boom at the angle α about the tangent (:class:`BoomGeometry`): its plane is
spanned by the tangent t̂ and ẑ' = -sin(φ - α) r̂ + cos(φ - α) ẑ, vertical at φ = α, and it
tilts by φ - α as the boom pitches. The terrain is laid along the arc: terrain x is R × the yaw
angle of a point, z is its height.

The paper's planar approximation is base = R·[q_x, q_z]. :func:`boom_to_planar` does better:
it reports the base (x, z) for which the planar kinematics, base + FK(q), put the foot exactly
where the tilted leg has it (its terrain x and height). Foot-based checks of the controller
(touchdown on a segment, walls, slip) are then exact; what remains is in the base:

* height: the reported z exceeds the true base height by |f_z|·(1 - cos(φ - α)), f = FK(q);
* arc: the reported x differs from R·ψ by R·atan2(f_x, ρ) - f_x, ρ the foot's distance from
  the yaw axis (about f_x·(R/ρ - 1)); and the base moves R·cos φ·ψ̇ along its own circle while
  x changes at R·ψ̇;
* in the leg's plane gravity is g·cos(φ - α), and its out-of-plane part is carried by the boom;
* with the foot on the ground the turning plane cannot keep a foot that is off the base: the
  plane turns with the yaw, and its point d ahead of or behind the base lies about d²/(2ρ)
  farther from the yaw axis than the base's (ρ = R·cos α), so as the base passes over a foot
  planted there the foot slides radially by that much (25 mm from d = 0.25 m: friction spent
  across the plane, which a foot on a steep stone needs in it). The planner keeps touchdowns
  within :meth:`BoomGeometry.touchdown_reach` on the rigid mount;
* with the foot on the ground the tilting plane cannot follow the leg's extension: as the boom
  pitches by Δφ the planted contact point moves radially by (h_c - h0 - ρ·tan τ)·Δφ (h_c its
  height, ρ its distance from the yaw axis, τ = φ - α), so the foot must slide against
  friction unless the line from the axis to it is normal to the leg's plane (3 cm in a 13 cm
  push-off with a level boom at hip height, h0 = 0.35 m; second order with the axis at the
  ground and the leg upright at rest). ``boom.mount: roll`` (a passive roll hinge at the
  boom's end, with a fifth encoder) lets the plane hang vertical instead; its lean
  (pitch + roll - α) is then ``tilt``.

* in flight x is not ballistic: the yaw rate grows as the boom pitches up (the boom's and the
  leg's yaw inertia go as cos² of the pitch, and their momentum about the yaw axis is kept),
  ẍ = 2·tan φ·φ̇·ẋ (φ̇ = ż/(R·cos φ)). :class:`BoomFlight` gives it to the planner
  (``docs/hardware.md``, "The boom's flight").

``docs/hardware.md`` gives their sizes over the rig's range (``residuals``).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
from scipy.integrate import cumulative_simpson

from leg_env.backend import Sensors
from leg_env.hardware import protocol as p
from leg_env.robot import GRAVITY, RobotParams, foot_state_scalar


@dataclass(frozen=True)
class BoomGeometry:
    """What turns boom angles into the base position: the radius R (m, pitch axis to the leg's
    base), the pitch axis' height h0 (m, above z = 0) and the leg's mount angle α (rad, the
    boom pitch at which the leg's plane is vertical). The rig reports all three (WELCOME)."""

    radius: float
    pivot_height: float
    mount_angle: float

    def touchdown_reach(self, slide: float) -> float:
        """m, how far ahead of or behind the base a foot may touch down for the base passing
        over it to slide it at most ``slide`` m radially (rigid mount): sqrt(2·slide·R·cos α),
        from a slide of d²/(2·R·cos α) (module docstring)."""
        return math.sqrt(2.0 * slide * self.radius * math.cos(self.mount_angle))


@dataclass(frozen=True)
class BoomFlight:
    """The flight on the boom in the planar coordinates the planner plans in: a
    :class:`planners.miqcp.flight_model.FlightModel`.

    The yaw about the boom's axis keeps its momentum, which goes as cos²φ·ψ̇ (the leg's and the
    boom's yaw inertia shrink with the pitch φ as their distance from the axis does): as the
    boom pitches up the yaw rate grows, and x = R·ψ runs ahead of the ballistic flight,
    ẋ(t) = ẋ₀·cos²φ₀ / cos²φ(t). The height is taken as ballistic, with φ the pitch that puts
    the base there, z = h0 + R·sin φ. ``benchmarks/boom_flight.py`` measures it against the
    emulated rig's flights, from their measured lift-off, next to the ballistic flight and the
    CoM as a point on the boom's sphere (``docs/hardware.md``, "The boom's flight")."""

    geometry: BoomGeometry
    step: float = 1e-3
    """s, the quadrature step of x."""

    def __call__(
        self, com: tuple[float, float], vel: tuple[float, float], times: np.ndarray
    ) -> tuple[np.ndarray, np.ndarray]:
        """CoM positions (n, 2) (m) and velocities (n, 2) (m/s) at ``times`` (s, increasing,
        >= 0) after a take-off at ``com`` with ``vel``."""
        radius, h0 = self.geometry.radius, self.geometry.pivot_height
        times = np.asarray(times, float)
        fine = np.linspace(0.0, times[-1], max(int(np.ceil(times[-1] / self.step)), 1) + 1)
        z = com[1] + vel[1] * fine - GRAVITY * fine**2 / 2
        sin_phi = (z - h0) / radius
        if np.any(np.abs(sin_phi) >= 1):
            raise ValueError(f"a flight from z {com[1]} m at {vel[1]} m/s leaves the boom's reach")
        cos2 = 1.0 - sin_phi**2
        vx = vel[0] * cos2[0] / cos2
        x = com[0] + cumulative_simpson(vx, x=fine, initial=0.0)
        pos = np.stack([np.interp(times, fine, x), np.interp(times, fine, z)], axis=-1)
        v = np.stack([np.interp(times, fine, vx), vel[1] - GRAVITY * times], axis=-1)
        return pos, v


def boom_to_planar(
    robot: RobotParams,
    geometry: BoomGeometry,
    *,
    yaw: float,
    pitch: float,
    q_hip: float,
    q_knee: float,
    d_yaw: float,
    d_pitch: float,
    dq_hip: float,
    dq_knee: float,
    tilt: float | None = None,
    d_tilt: float = 0.0,
) -> tuple[float, float, float, float]:
    """Planar base (x, z) (m) and its velocity (vx, vz) (m/s) from boom and joint encoders.

    ``tilt`` (rad, rate ``d_tilt``): how far the leg's plane leans from the vertical, about the
    tangent; None is the rigid mount's, pitch - α. A roll mount's is pitch + roll hinge - α."""
    radius, pivot_height = geometry.radius, geometry.pivot_height
    fx, fz, j11, j12, j21, j22 = foot_state_scalar(
        robot.links.thigh, robot.links.shank, q_hip, q_knee
    )
    dfx = j11 * dq_hip + j12 * dq_knee
    dfz = j21 * dq_hip + j22 * dq_knee
    s, c = math.sin(pitch), math.cos(pitch)
    if tilt is None:
        tilt, d_tilt = pitch - geometry.mount_angle, d_pitch
    st, ct, dt = math.sin(tilt), math.cos(tilt), d_tilt  # the leg plane's lean
    rho = radius * c - fz * st  # foot's horizontal component along r̂ (its distance: with f_x)
    drho = -radius * s * d_pitch - dfz * st - fz * ct * dt
    den = fx * fx + rho * rho
    x = radius * yaw + radius * math.atan2(fx, rho) - fx
    vx = radius * d_yaw + radius * (rho * dfx - fx * drho) / den - dfx
    z = pivot_height + radius * s + fz * (ct - 1.0)
    vz = radius * c * d_pitch + dfz * (ct - 1.0) - fz * st * dt
    return x, z, vx, vz


def planar_to_boom(
    robot: RobotParams,
    geometry: BoomGeometry,
    x: float,
    z: float,
    q_hip: float,
    q_knee: float,
    tilt: bool = True,
) -> tuple[float, float]:
    """Boom (yaw, pitch) (rad) at which :func:`boom_to_planar` gives (x, z) for these joints:
    the rigid mount's tilting plane (``tilt``), or a plane held vertical (a placed roll mount)."""
    radius, pivot_height, alpha = geometry.radius, geometry.pivot_height, geometry.mount_angle
    fx, fz = foot_state_scalar(robot.links.thigh, robot.links.shank, q_hip, q_knee)[:2]
    pitch = math.asin(max(-1.0, min(1.0, (z - pivot_height) / radius)))
    if not tilt:
        rho = radius * math.cos(pitch)
        return (x + fx) / radius - math.atan2(fx, rho), pitch
    for _ in range(50):  # Newton on z(φ) = h0 + R sin φ + f_z (cos(φ - α) - 1), monotone here
        g = pivot_height + radius * math.sin(pitch) + fz * (math.cos(pitch - alpha) - 1.0) - z
        dg = radius * math.cos(pitch) - fz * math.sin(pitch - alpha)
        step = g / dg
        pitch -= step
        if abs(step) < 1e-15:
            break
    rho = radius * math.cos(pitch) - fz * math.sin(pitch - alpha)
    yaw = (x + fx) / radius - math.atan2(fx, rho)
    return yaw, pitch


def reading_to_sensors(
    m: p.SensorMsg,
    robot: RobotParams,
    geometry: BoomGeometry,
    flags: p.RigFlag,
    t0: float,
) -> Sensors:
    """The controller's :class:`Sensors` of a reading: the boom angles through
    :func:`boom_to_planar` (a planar rig sends base x, z in their place), time since ``t0``."""
    if flags & p.RigFlag.PLANAR:
        x, z, vx, vz = m.boom_yaw, m.boom_pitch, m.d_boom_yaw, m.d_boom_pitch
    else:
        # the roll mount's plane leans by pitch + roll - α; the rigid mount's by pitch - α (None)
        roll = bool(flags & p.RigFlag.ROLL_MOUNT)
        x, z, vx, vz = boom_to_planar(
            robot,
            geometry,
            yaw=m.boom_yaw,
            pitch=m.boom_pitch,
            q_hip=m.q_hip,
            q_knee=m.q_knee,
            d_yaw=m.d_boom_yaw,
            d_pitch=m.d_boom_pitch,
            dq_hip=m.dq_hip,
            dq_knee=m.dq_knee,
            tilt=m.boom_pitch + m.boom_roll - geometry.mount_angle if roll else None,
            d_tilt=m.d_boom_pitch + m.d_boom_roll if roll else 0.0,
        )
    return Sensors(
        m.q_hip, m.q_knee, m.dq_hip, m.dq_knee, x, z, vx, vz, bool(m.contact), m.rig_time - t0
    )
