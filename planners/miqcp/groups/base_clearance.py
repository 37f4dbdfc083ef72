"""Base clearance (legjump's): the base box passes a step-up corner only above it.

The paper models the CoM as a point, and :mod:`.clearance` keeps it above the ground from the
middle of each flight on. Next to a riser the base box itself is what hits: it moves forward
during the push-off and the first part of the flight while still below the step's top. So,
for each jump and each step-up corner c = (x_c, z_c) (the near end of a segment higher than
the ground just before it, after a step or a gap), the base's moments (every stance sample,
then ``base_clearance_fractions`` of the flight) get a monotone chain of binaries y_k (the
base is past the corner's height from moment k on):

* y_k = 0: the base's front stays ``base_clearance`` (m) behind the corner until the moment
  after the first y_k = 1 (the front of the box, x + half-width ≤ x_c − margin); a base
  above the corner at the touchdown may be anywhere (the flight that brought it there is the
  previous jump's);
* y_k = 1: the base's bottom (z − half-height) is ``base_clearance`` above the corner.

Between two moments the base moves along a chord (stance, sampled) or an arc that is concave
(flight), so a box behind the corner at one moment and above it at the next does not cut it.
The rows are switched off (big-M) when the stance's foothold lies at or past the corner (Ξ,
or θ's start segment for the first stance). After the last fraction the flight is
:mod:`.clearance`'s. Checked at the moments only; a non-ballistic flight's shift (the rig's)
is not applied at these fractions.
"""

from __future__ import annotations

import numpy as np

from leg_env.robot import GRAVITY
from leg_env.terrain import Terrain
from planners.miqcp.groups.context import ModelContext, Place

CORNER_TOL = 1e-6
"""m a segment's start must rise above the ground before it to count as a step-up corner."""


def step_up_corners(terrain: Terrain) -> list[tuple[int, float, float]]:
    """(segment index, x, z) of each segment's start that is higher than the end of the
    segment before it (a step up, or the far side of a gap higher than its near side)."""
    segs = terrain.segments
    return [
        (b, segs[b].x0, segs[b].z0)
        for b in range(1, len(segs))
        if segs[b].z0 > segs[b - 1].z1 + CORNER_TOL
    ]


def _reach(ctx: ModelContext) -> float:
    """Farthest (m) the base's front can be ahead of the stance foothold at a listed moment."""
    cfg = ctx.cfg
    travel = max(cfg.base_clearance_fractions) * cfg.flight_time[1] * cfg.takeoff_vx[1]
    return ctx.robot.workspace.r_max + ctx.robot.base_size[0] + max(travel, 0.0)


def base_clearance(ctx: ModelContext) -> None:
    """One chain of binaries per jump and step-up corner within reach of its stance."""
    asm, cfg, terrain, n, segs = ctx.asm, ctx.cfg, ctx.terrain, ctx.n, ctx.segs
    x, t_grid, g = ctx.x, ctx.t_grid, GRAVITY
    hx, hz = ctx.robot.base_size[0], ctx.robot.base_size[2]
    margin = cfg.base_clearance
    feet, xi = x["feet"], x["xi"]
    com_to, vk, lam = x["com_takeoff"], x["vk"], x["lambda"]
    start_th = ctx.layout.index("start_segment")
    x_lo, x_hi = terrain.x_range
    z_lo, _ = terrain.z_range
    reach = _reach(ctx)
    # the largest |x| and depth any moment's base can have, for the big-M of each row
    x_far = x_hi + 2 * reach
    t_max = cfg.flight_time[1]
    z_deep = z_lo - reach - abs(cfg.takeoff_vz[0]) * t_max - g * t_max**2
    corners = step_up_corners(terrain)
    at = (Place.CLEARANCE,)
    for j in range(n):
        stance = [i for i, pt in enumerate(ctx.points) if pt.jump == j]
        stance.sort(key=lambda i: ctx.points[i].phase)
        if j == 0:
            near = [c for c in corners if c[1] > x_lo]
            foot_x = foot_z = None  # θ's start foothold (indices 4, 5)
        else:
            lo = min(terrain.segments[s].x0 for s in segs)
            hi = max(terrain.segments[s].x1 for s in segs)
            near = [c for c in corners if lo < c[1] <= hi + reach]
            foot_x, foot_z = feet[j - 1, 0:1], feet[j - 1, 1:2]
        for b, xc, zc in near:
            # off: the stance's foothold is on segment b or later (the corner is behind it)
            if j == 0:
                off = [(start_th[s : s + 1], 1.0) for s in range(b, len(terrain.segments))]
            else:
                off_cols = [segs.index(s) for s in segs if s >= b]
                off = [(xi[j - 1, off_cols][None, :], 1.0)] if off_cols else []
            moments = _moments(ctx, j, stance, foot_x, foot_z, com_to, vk, lam, t_grid, g)
            y = asm.var(len(moments), 0.0, 1.0, binary=True)
            big_x = x_far - (xc - margin - hx)
            big_z = (zc + margin + hz) - z_deep
            for k, (xt, zt, xth, zth, x0, z0) in enumerate(moments):
                if k:
                    asm.add(at, [(y[k - 1 : k], 1.0), (y[k : k + 1], -1.0)], [0.0])
                # front behind the corner unless the base was above it at the moment before
                # (at the touchdown, where this stance's path begins: unless it is above now)
                before = max(k - 1, 0)
                terms = [*xt, (y[before : before + 1], -big_x)]
                theta = list(xth) + [(idx, coef * big_x) for idx, coef in off]
                if j == 0:
                    asm.add(at, terms, [xc - margin - hx - x0], theta)
                else:
                    terms += [(idx, -coef * big_x) for idx, coef in off]
                    asm.add(at, terms, [xc - margin - hx - x0], xth)
                # bottom above the corner once y_k = 1
                terms = [(idx, -coef) for idx, coef in zt] + [(y[k : k + 1], big_z)]
                theta = [(idx, -coef) for idx, coef in zth]
                rhs = big_z - (zc + margin + hz) + z0
                if j == 0:
                    theta += [(idx, coef * big_z) for idx, coef in off]
                else:
                    terms += [(idx, -coef * big_z) for idx, coef in off]
                asm.add(at, terms, [rhs], theta)


def _moments(ctx, j, stance, foot_x, foot_z, com_to, vk, lam, t_grid, g):
    """The base's (x terms, z terms, x θ-terms, z θ-terms, x constant, z constant) at each of
    jump ``j``'s moments in time order: its stance samples (foothold + p), then the flight
    fractions (take-off + α Σ t_k v_k − g α²/2 Σ t_k² λ_k)."""
    pts = ctx.x["p"]
    start = ctx.layout.index("start")
    out = []
    for i in stance:
        if foot_x is None:
            out.append(
                (
                    [(pts[i, 0:1], 1.0)],
                    [(pts[i, 1:2], 1.0)],
                    [(start[4:5], -1.0)],
                    [(start[5:6], -1.0)],
                    0.0,
                    0.0,
                )
            )
        else:
            out.append(
                (
                    [(pts[i, 0:1], 1.0), (foot_x, 1.0)],
                    [(pts[i, 1:2], 1.0), (foot_z, 1.0)],
                    [],
                    [],
                    0.0,
                    0.0,
                )
            )
    for alpha in ctx.cfg.base_clearance_fractions:
        out.append(
            (
                [(com_to[j, 0:1], 1.0), (vk[j, 0][None, :], alpha * t_grid[None, :])],
                [
                    (com_to[j, 1:2], 1.0),
                    (vk[j, 1][None, :], alpha * t_grid[None, :]),
                    (lam[j][None, :], -g * alpha**2 / 2 * t_grid[None, :] ** 2),
                ],
                [],
                [],
                0.0,
                0.0,
            )
        )
    return out


def corner_violations(plan, terrain: Terrain, robot, cfg, phases: np.ndarray) -> list[str]:
    """Where ``plan``'s base breaks the rule at its moments: the stance at ``phases`` (shares
    of the stance, e.g. the model's sample phases), then the flight at
    ``base_clearance_fractions``. One line per (jump, corner) that the base passes below its
    top; empty when it keeps the rule (within 1e-6 m)."""
    from planners.plan import stance_profile

    hx, hz, margin, tol = robot.base_size[0], robot.base_size[2], cfg.base_clearance, 1e-6
    out = []
    for j, jump in enumerate(plan.jumps):
        p, _, _ = stance_profile(robot, jump, np.asarray(phases) * jump.stance_time)
        vx, vz = jump.vel_takeoff
        t = np.asarray(cfg.base_clearance_fractions) * jump.flight_time
        fly = np.stack(
            [jump.com_takeoff[0] + vx * t, jump.com_takeoff[1] + vz * t - GRAVITY * t**2 / 2], -1
        )
        base = np.concatenate([p, fly])
        for b, xc, zc in step_up_corners(terrain):
            if terrain.segments[jump.segment].x0 >= xc:
                continue  # the corner lies behind this stance
            above = base[:, 1] - hz >= zc + margin - tol
            behind = base[:, 0] + hx <= xc - margin + tol
            first = int(np.argmax(above)) if above.any() else len(base)
            ok = (first == 0 or behind[: first + 1].all()) and above[first:].all()
            if not ok:
                out.append(f"jump {j}: the base passes the corner of segment {b} below its top")
    return out
