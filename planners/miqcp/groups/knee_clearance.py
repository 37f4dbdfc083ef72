"""Knee clearance (legjump's): a flight that leaves a step-down corner behind lets the leg
extend only where its trailing knee cannot reach the corner.

In flight the env's swing holds the foot tucked under the hip, with the knee up to a thigh
behind it, and extends the leg toward the landing at the end of the flight (``leg_env.swing``):
over ground higher than the landing it waits until the hip is a thigh past that ground's edge,
but no later than ``swing_extension[1]`` of the flight less ``min_extend_time`` (the foot must
reach its target before the touchdown). An extending knee drops up to a thigh under the hip.
So for each jump and each step-down corner c = (x_c, z_c) (the end of a segment after which the
ground is at least ``leg_env.terrain.STEP_HEIGHT`` lower, or a gap) that the flight passes, one
binary δ picks one of two ways to keep the knee off the corner:

* δ = 0: at the latest start of the extension, τ_e = max(s₀ T, s₁ T − t_min) with (s₀, s₁) =
  ``swing_extension`` and t_min = ``min_extend_time``, the CoM is a thigh plus
  ``knee_clearance`` past the corner (the controller's own rule, so it extends in time);
* δ = 1: at τ_e and at the touchdown the CoM is a thigh plus ``knee_clearance`` above the
  corner (z is concave in flight, so in between too): the knee never comes down to it.

A flight passes the corner where its take-off segment is the corner's or one before it and its
landing segment lies after it; otherwise the rows are switched off (big-M, Ξ or θ's start
segment). τ_e is linear in the flight's disaggregated columns, as the flight's other moments
are. The knee is bounded by a thigh from the CoM rather than placed by the leg's inverse
kinematics, and a non-ballistic flight's shift (the rig's) is not applied.
"""

from __future__ import annotations

import numpy as np

from leg_env.robot import GRAVITY
from leg_env.terrain import STEP_HEIGHT, Terrain
from planners.miqcp.config import PlannerConfig
from planners.miqcp.groups.base_clearance import flight_moment
from planners.miqcp.groups.context import ModelContext, Place
from planners.plan import Plan, ballistic_arc


def step_down_corners(terrain: Terrain) -> list[tuple[int, float, float]]:
    """(segment index, x, z) of each segment's end after which the ground is at least
    ``STEP_HEIGHT`` lower (a step down) or missing (a gap)."""
    segs = terrain.segments
    return [
        (s, segs[s].x1, segs[s].z1)
        for s in range(len(segs) - 1)
        if segs[s + 1].x0 > segs[s].x1 or segs[s + 1].z0 < segs[s].z1 - STEP_HEIGHT
    ]


def extension_start(cfg: PlannerConfig, flight_time: np.ndarray) -> np.ndarray:
    """s after take-off at which the env's swing extends the leg at the latest, for each
    flight time (s)."""
    early, end = cfg.swing_extension
    t = np.asarray(flight_time, dtype=float)
    return np.maximum(early * t, end * t - cfg.min_extend_time)


def knee_clearance(ctx: ModelContext) -> None:
    """Per jump with a landing and step-down corner it may pass, one binary δ and three rows."""
    asm, cfg, terrain, n, segs = ctx.asm, ctx.cfg, ctx.terrain, ctx.n, ctx.segs
    x, t_grid, g = ctx.x, ctx.t_grid, GRAVITY
    xi = x["xi"]
    start_th = ctx.layout.index("start_segment")
    n_all = len(terrain.segments)
    tau = extension_start(cfg, t_grid)
    reach = ctx.robot.links.thigh + cfg.knee_clearance
    x_lo, _ = terrain.x_range
    t_max = cfg.flight_time[1]
    x_min = x_lo - 2 * (ctx.robot.workspace.r_max + abs(cfg.takeoff_vx[0]) * t_max)
    z_floor = terrain.z_range[0] - 2 * (abs(cfg.takeoff_vz[0]) * t_max + g * t_max**2 / 2)
    at = (Place.CLEARANCE,)
    for j in range(n):
        last = j == n - 1
        if last and not ctx.to_goal:
            continue  # the take-off model's flight has no landing
        takes = range(n_all) if j == 0 else segs
        lands = [ctx.goal_seg] if last else segs
        for s, xc, zc in step_down_corners(terrain):
            if min(takes) > s or max(lands) <= s:
                continue  # no flight of this jump passes the corner
            # off: the take-off lies past the corner, or the landing at or before it
            if j == 0:
                off_theta = [(start_th[a : a + 1], 1.0) for a in range(s + 1, n_all)]
                off_cols = []
            else:
                off_theta = []
                past = [segs.index(a) for a in segs if a > s]
                off_cols = [(xi[j - 1, past][None, :], 1.0)] if past else []
            if not last:
                before = [segs.index(b) for b in segs if b <= s]
                off_cols += [(xi[j, before][None, :], 1.0)] if before else []
            delta = asm.var(1, 0.0, 1.0, binary=True)
            x_need, z_need = xc + reach, zc + reach
            big_x, big_z = x_need - x_min, z_need - z_floor
            # δ = 0: x(τ_e) >= x_c + a thigh + margin
            terms = [(idx, -coef) for idx, coef in flight_moment(ctx, j, tau).x]
            terms += [(delta, -big_x), *((idx, -coef * big_x) for idx, coef in off_cols)]
            theta = [(idx, coef * big_x) for idx, coef in off_theta]
            asm.add(at, terms, [-x_need], theta)
            # δ = 1: z(τ_e) and z(T) >= z_c + a thigh + margin
            for when in (tau, t_grid):
                terms = [(idx, -coef) for idx, coef in flight_moment(ctx, j, when).z]
                terms += [(delta, big_z), *((idx, -coef * big_z) for idx, coef in off_cols)]
                theta = [(idx, coef * big_z) for idx, coef in off_theta]
                asm.add(at, terms, [big_z - z_need], theta)


def knee_violations(plan: Plan, terrain: Terrain, robot, cfg: PlannerConfig) -> list[str]:
    """Where ``plan``'s flights break the rule: one line per (jump, corner) whose flight
    passes the corner with the CoM neither a thigh plus ``knee_clearance`` past it at the
    extension's latest start nor that far above it then and at the touchdown (within 1e-6
    m); empty when it keeps the rule."""
    reach, tol = robot.links.thigh + cfg.knee_clearance, 1e-6
    landings = [j.segment for j in plan.jumps[1:]] + [plan.final["segment"]]
    out = []
    for k, (jump, land) in enumerate(zip(plan.jumps, landings, strict=True)):
        tau = float(extension_start(cfg, np.array([jump.flight_time]))[0])
        (xe, ze), (_, zt) = ballistic_arc(
            jump.com_takeoff, jump.vel_takeoff, np.array([tau, jump.flight_time])
        )
        for s, xc, zc in step_down_corners(terrain):
            if not jump.segment <= s < land:
                continue
            past = xe >= xc + reach - tol
            above = min(ze, zt) >= zc + reach - tol
            if not (past or above):
                out.append(f"jump {k}: the knee may reach the corner at the end of segment {s}")
    return out
