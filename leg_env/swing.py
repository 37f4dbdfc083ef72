"""The flight's foot path: where the swing foot goes relative to the base, and when.

The foot retracts, stays tucked over what the body flies over, and extends to the action's
``foot_target`` before the predicted touchdown (:func:`swing_target`); with the controller's
``touchdown_retraction`` it passes through the target at the predicted touchdown sweeping back
about the hip, so that it meets the ground inside the friction cone (a foot carried at the
base's speed slides at the impact of a glancing landing, whose normal impulse is small). The
touchdown is predicted once, at take-off (:func:`plan_swing`): the foot held at the target
rides on the whole-robot CoM's ballistic flight until it comes down onto the ground.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from leg_env.backend import Sensors
from leg_env.env_config import ControllerConfig
from leg_env.ground import Ground
from leg_env.robot import GRAVITY, RobotParams, com_offset_scalar, inverse_kinematics

FLIGHT_PREDICTION_STEP = 0.005
"""s, time step of the touchdown prediction that times the swing."""


def _ease(a: tuple[float, float], b: tuple[float, float], u: float) -> tuple[float, float]:
    """Cosine blend from a to b, u in [0, 1] (zero velocity at both ends)."""
    w = 0.5 - 0.5 * math.cos(math.pi * u)
    return a[0] + (b[0] - a[0]) * w, a[1] + (b[1] - a[1]) * w


def swing_target(
    start: tuple[float, float],
    tuck: tuple[float, float],
    target: tuple[float, float],
    t: float,
    times: tuple[float, float, float],
    vx: float,
    sweep: float = 0.0,
    t_land: float = 0.0,
) -> tuple[float, float]:
    """Foot set-point relative to the base, ``t`` s after take-off.

    The foot retracts from ``start`` to ``tuck`` (under the hip, leg folded) until
    ``times[0]`` — first straight up, then forward, so it lifts off before moving towards an
    edge or the wall of a step just ahead; with ``vx`` (m/s, the base's) the lift moves back
    against the base, straight up in the world (0: straight up from the base) — stays
    tucked, clear of steps and edges the body flies over, until ``times[1]``, then extends to
    ``target``, arriving at ``times[2]`` before touchdown. With a ``sweep`` (rad/s, the leg's
    rotation about the hip, positive forward) the target rotates about the hip so that the
    foot passes through ``target`` at ``t_land`` (the predicted touchdown): ahead of it before,
    behind it after, never past the vertical under the hip nor the horizontal ahead of it.
    """
    t_tucked, t_extend, t_end = times
    if sweep != 0.0:
        target = _swept(target, sweep * (t - t_land))
    if t >= t_end:
        return target
    if t >= t_extend:
        return _ease(tuck, target, (t - t_extend) / (t_end - t_extend))
    if t >= t_tucked:
        return tuck
    half = 0.5 * t_tucked
    lifted = (start[0] - vx * half, tuck[1])
    if t < half:
        return start[0] - vx * t, _ease(start, lifted, t / half)[1]
    return _ease(lifted, tuck, (t - half) / half)


def _swept(target: tuple[float, float], angle: float) -> tuple[float, float]:
    """``target`` (relative to the hip) rotated forward by ``angle`` (rad) about the hip, the
    angle from the vertical under the hip kept between 0 and its horizontal on the target's
    side."""
    r = math.hypot(*target)
    phi = math.atan2(target[0], -target[1])  # from the vertical under the hip, + ahead
    turned = phi + angle
    turned = (
        min(max(turned, 0.0), 0.5 * math.pi) if phi >= 0 else min(max(turned, -0.5 * math.pi), 0.0)
    )
    return r * math.sin(turned), -r * math.cos(turned)


def retraction_sweep(
    target: tuple[float, float],
    velocity: tuple[float, float],
    normal: tuple[float, float],
    mu: float,
) -> float:
    """The slowest rotation of the leg about the hip (rad/s, positive forward) that brings a
    foot at ``target`` (relative to the hip) moving at ``velocity`` (m/s, world) onto the
    friction cone about the ground's unit ``normal`` (friction coefficient ``mu``): its speed
    along the surface at most ``mu`` times its speed into it. 0 where it is inside already."""
    tan = (normal[1], -normal[0])
    along = velocity[0] * tan[0] + velocity[1] * tan[1]
    into = -(velocity[0] * normal[0] + velocity[1] * normal[1])
    if abs(along) <= mu * into:
        return 0.0
    sign = 1.0 if along > 0 else -1.0
    w = (-target[1], target[0])  # the foot's velocity about the hip per rad/s
    # sign·(along + r·w·tan) = mu·(into - r·w·normal): r is linear, the root is the slowest
    k = sign * (w[0] * tan[0] + w[1] * tan[1]) + mu * (w[0] * normal[0] + w[1] * normal[1])
    return 0.0 if k == 0.0 else (mu * into - sign * along) / k


@dataclass(frozen=True)
class SwingPlan:
    """The flight's foot path (:func:`swing_target`), relative to the base.

    Attributes:
        via: the point the foot retracts to (m): the tuck, or the lifted midpoint.
        times: (tucked, extend, end), s after take-off.
        drift: m/s of the lift against the base (straight up in the world), or 0.
        target: where the foot ends (m): the action's ``foot_target``, lifted onto the surface
            when the path peaks just under it.
        sweep: rad/s of the leg's rotation about the hip through ``target``
            (:func:`retraction_sweep`), 0 for a held target.
        t_land: the predicted touchdown, s after take-off: the foot is at ``target`` then.
    """

    via: tuple[float, float]
    times: tuple[float, float, float]
    drift: float
    target: tuple[float, float]
    sweep: float = 0.0
    t_land: float = 0.0


def landing_origin(
    robot: RobotParams, s: Sensors, target: tuple[float, float]
) -> tuple[float, float, float, float]:
    """Where the foot would be at the reading ``s`` if it were held at ``target`` (relative
    to the base) in flight, and its velocity: (x, z, vx, vz), world (m, m/s). The CoM flies
    ballistically; the base sits off it by the landing pose's :func:`com_offset_scalar`
    (a target out of reach is taken at the reach's bound along its direction)."""
    l1, l2 = robot.links.thigh, robot.links.shank
    masses = robot.com_masses
    ox, oz, ovx, ovz = com_offset_scalar(l1, l2, masses, s.q_hip, s.q_knee, s.dq_hip, s.dq_knee)
    r = math.hypot(*target)
    lo, hi = abs(l1 - l2) + 1e-9, l1 + l2 - 1e-9
    pose = np.array(target) * (min(max(r, lo), hi) / r) if r > 0 else np.array([0.0, -lo])
    q = inverse_kinematics(robot, pose)
    lx, lz, _, _ = com_offset_scalar(l1, l2, masses, q[0], q[1], 0.0, 0.0)
    return s.x + ox - lx + target[0], s.z + oz - lz + target[1], s.vx + ovx, s.vz + ovz


def plan_swing(
    ground: Ground,
    robot: RobotParams,
    cfg: ControllerConfig,
    s: Sensors,
    start: tuple[float, float],
    target: tuple[float, float],
) -> SwingPlan:
    """The :class:`SwingPlan` of a flight from ``s`` with the foot at ``start`` (relative
    to the base) towards ``target``.

    The times are shares of the predicted flight time: the whole-robot CoM flies
    ballistically (:func:`landing_origin`) and the foot, held at ``target``, meets the
    ground when it first comes down onto it. A path that peaks within ``landing_reach``
    under a surface it is inside (a jump planned to land at its apex, flown a little low)
    lands there at its apex, with the target lifted onto the surface. Over ground
    higher than the landing (a step or an edge) the via point is the tuck under the hip,
    reached by lifting the foot straight up in the world first (the drift is the base's
    vx: a step's wall may stand just ahead of the foot; less where the lifted foot would
    trail beyond the workspace's ``r_max``: a set-point out of reach straightens the leg,
    whose knee then cannot fold it, and the straight leg swings forward low, into the ground
    it was to fly over), and the leg stays tucked until the hip is past it; otherwise it is
    the midpoint of start and target lifted by ``swing_lift``, so a short hop is not delayed
    by a deep tuck (no drift).
    """
    # the foot held at the target, where the ballistic whole-robot CoM carries it: the base
    # is not ballistic (the leg's momentum at take-off slows it, ~2 cm of apex on a high jump)
    x0, z0, vx, vz = landing_origin(robot, s, target)
    touchdown = predict_touchdown(ground, cfg, (x0, z0, vx, vz))
    t, apex, lift, x_land = touchdown.time, touchdown.apex, touchdown.lift, touchdown.x
    # the foot arrives early and is held while the path comes down, or, at an apex landing,
    # arrives at the apex: held early under the surface it would touch down short
    t_end = t if apex else cfg.swing_end * t
    t_extend = t_end - cfg.swing_extend * t
    # ground higher than the landing between here and there (a step or an edge flown
    # over): the leg stays tucked until the hip is past it, then extends quickly
    z_land = ground.height(x_land)
    z_here = ground.height(s.x + start[0])
    z_ref = z_land if z_here is None or z_land is None else min(z_here, z_land)
    edge = ground.last_edge_above(s.x + start[0], x_land, z_ref)
    drift = 0.0
    if edge is None:
        via = (0.5 * (start[0] + target[0]), max(start[1], target[1]) + cfg.swing_lift)
    else:
        via, drift = (0.0, -cfg.swing_tuck_depth), s.vx
        if s.vx > 0:
            t_past = (edge + robot.links.thigh - s.x) / s.vx  # knee ≤ a thigh behind
            if t_past > t_extend:
                t_extend = min(t_past, t_end - cfg.min_extend_time)
    t_tucked = min(cfg.swing_retract * t, 0.5 * t_extend)
    times = (t_tucked, max(t_extend, t_tucked), t_end)
    if drift != 0.0 and t_tucked > 0.0:
        # the lifted foot (start[0] - drift * t_tucked / 2 at the tuck's depth) within r_max
        r_max, depth = robot.workspace.r_max, cfg.swing_tuck_depth
        reach = math.sqrt(max(r_max * r_max - depth * depth, 0.0))
        sign = 1.0 if drift > 0 else -1.0
        most = (sign * start[0] + reach) / (0.5 * t_tucked)
        drift = sign * min(abs(drift), max(most, 0.0))
    target = (target[0], target[1] + lift)
    sweep = 0.0
    slope = ground.slope(x_land)
    if cfg.touchdown_retraction and slope is not None:
        n = math.hypot(1.0, slope)
        mu = cfg.stand_friction * robot.friction
        sweep = retraction_sweep(target, (vx, vz - GRAVITY * t), (-slope / n, 1.0 / n), mu)
    return SwingPlan(via, times, drift, target, sweep, t)


@dataclass(frozen=True)
class Touchdown:
    """Where a held foot comes down (:func:`predict_touchdown`).

    Attributes:
        time: s after take-off (``max_flight_time`` where it never does).
        x: m, world, where the foot is then.
        apex: True for a landing at the path's apex, just under a surface it is inside.
        lift: m the foot is lifted onto that surface at an apex landing (0 otherwise).
    """

    time: float
    x: float
    apex: bool
    lift: float


def predict_touchdown(
    ground: Ground, cfg: ControllerConfig, foot: tuple[float, float, float, float]
) -> Touchdown:
    """When a foot at ``foot`` (x, z, vx, vz; world m, m/s) at take-off, flying ballistically,
    touches down: the first time it comes down onto a surface after being above the ground
    (a path rising into a slope or through a step's wall waits till it is out; one skimming
    over a corner within ``corner_skim`` flies on), or, for a path that peaks within
    ``landing_reach`` under a surface it is inside (a jump planned to land at its apex, flown
    a little low), or on it between two ticks, or that meets it within the tick of its apex
    (a hop landing at its apex on an up-slope, which is no path rising into it), at its apex. The
    controller times the swing by it, and a planning policy checks with it that a jump lands
    where the plan says."""
    x0, z0, vx, vz = foot
    dt = FLIGHT_PREDICTION_STEP
    t = dt
    above = False  # the target point starts inside an obstacle ahead: wait till it is out
    x_prev, z_prev = x0, z0
    t_apex = vz / GRAVITY
    while t < cfg.max_flight_time:
        x = x0 + vx * t
        z = z0 + vz * t - 0.5 * GRAVITY * t * t
        g = ground.height(x)
        if g is not None and z <= g:
            if t - dt < t_apex <= t:  # it peaked inside (just under the top) or met the
                xa, za = x0 + vx * t_apex, z0 + 0.5 * vz * t_apex  # ground at its apex: there
                ga = ground.height(xa)
                if ga is not None and ga - za <= cfg.landing_reach:
                    return Touchdown(t_apex, xa, True, max(ga - za, 0.0))
            if z >= z_prev or ground.through_riser(x_prev, z_prev, x):
                above = False  # rising into a slope or a step's wall: wait till it is out
            elif above and not ground.near_corner(x, cfg.corner_skim):
                break  # down onto a surface: the landing (not one skimming over a corner)
        else:
            above = True
        x_prev, z_prev = x, z
        t += dt
    return Touchdown(t, x0 + vx * t, False, 0.0)
