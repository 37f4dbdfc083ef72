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

The tucked foot gets the same chain over its take-off foothold and ``tucked_foot_fractions``
of the flight: the env's swing lifts the foot straight up in the world, tucks it
``tucked_foot_depth`` (m, to its bottom) under the hip by 30 % of the flight and keeps it
there until the hip is past the edge (:mod:`leg_env.swing`), so a base that clears a corner
can still carry the hanging foot into the riser's wall.
The rows are switched off (big-M) when the stance's foothold lies at or past the corner (Ξ,
or θ's start segment for the first stance). After the last fraction the flight is
:mod:`.clearance`'s. Checked at the moments only; a non-ballistic flight's shift (the rig's)
is not applied at these fractions.
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from leg_env.robot import GRAVITY
from leg_env.terrain import Terrain
from planners.miqcp.groups.context import ModelContext, Place
from planners.plan import ballistic_arc, stance_profile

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
    last = max((*cfg.base_clearance_fractions, *cfg.tucked_foot_fractions), default=0.0)
    travel = last * cfg.flight_time[1] * cfg.takeoff_vx[1]
    return ctx.robot.workspace.r_max + ctx.robot.base_size[0] + max(travel, 0.0)


def base_clearance(ctx: ModelContext) -> None:
    """Per jump and step-up corner within reach of its stance, one chain of binaries for the
    base box and one for the tucked foot."""
    asm, cfg, terrain, n, segs = ctx.asm, ctx.cfg, ctx.terrain, ctx.n, ctx.segs
    x, g = ctx.x, GRAVITY
    hx, hz = ctx.robot.base_size[0], ctx.robot.base_size[2]
    r_foot = ctx.robot.foot_radius
    feet, xi = x["feet"], x["xi"]
    start_th = ctx.layout.index("start_segment")
    start = ctx.layout.index("start")
    x_lo, x_hi = terrain.x_range
    z_lo, _ = terrain.z_range
    reach = _reach(ctx)
    # the largest x and depth any moment's point can have, for the big-M of each row
    x_far = x_hi + 2 * reach
    t_max = cfg.flight_time[1]
    z_deep = z_lo - reach - cfg.tucked_foot_depth - abs(cfg.takeoff_vz[0]) * t_max - g * t_max**2
    corners = step_up_corners(terrain)
    for j in range(n):
        stance = sorted(
            (i for i, pt in enumerate(ctx.points) if pt.jump == j),
            key=lambda i: ctx.points[i].phase,
        )
        if j == 0:
            near = [c for c in corners if c[1] > x_lo]
            foot = Moment([], [], [(start[4:5], -1.0)], [(start[5:6], -1.0)])  # θ's foothold
        else:
            lo = min(terrain.segments[s].x0 for s in segs)
            hi = max(terrain.segments[s].x1 for s in segs)
            near = [c for c in corners if lo < c[1] <= hi + reach]
            foot = Moment([(feet[j - 1, 0:1], 1.0)], [(feet[j - 1, 1:2], 1.0)], [], [])
        base = [_stance_moment(ctx, i, foot) for i in stance]
        base += [flight_moment(ctx, j, a * ctx.t_grid) for a in cfg.base_clearance_fractions]
        tucked = [foot]
        tucked += [flight_moment(ctx, j, a * ctx.t_grid) for a in cfg.tucked_foot_fractions]
        for b, xc, zc in near:
            # off: the stance's foothold is on segment b or later (the corner is behind it)
            if j == 0:
                off = Off([(start_th[s : s + 1], 1.0) for s in range(b, len(terrain.segments))])
            else:
                cols = [segs.index(s) for s in segs if s >= b]
                off = Off([], [(xi[j - 1, cols][None, :], 1.0)] if cols else [])
            corner = (xc, zc, x_far, z_deep)
            _chain(asm, base, corner, hx, hz, cfg.base_clearance, off)
            if tucked[1:]:
                _chain(asm, tucked, corner, r_foot, cfg.tucked_foot_depth, cfg.base_clearance, off)


@dataclass(frozen=True)
class Moment:
    """A point of the robot at one moment, linear in the columns and θ: x = Σ ``x`` terms −
    Σ ``x_theta`` terms (θ's side of a row), likewise z."""

    x: list
    z: list
    x_theta: list
    z_theta: list


@dataclass(frozen=True)
class Off:
    """The θ terms (first stance) or columns (later stances) whose sum is 1 where the
    stance's foothold lies at or past a corner (its rows then hold for any values)."""

    theta: list
    columns: list = field(default_factory=list)


def _stance_moment(ctx: ModelContext, i: int, foot: Moment) -> Moment:
    """The CoM at stance sample ``i``: the foothold plus the sample's offset p."""
    p = ctx.x["p"]
    return Moment(
        [(p[i, 0:1], 1.0), *foot.x], [(p[i, 1:2], 1.0), *foot.z], foot.x_theta, foot.z_theta
    )


def flight_moment(ctx: ModelContext, j: int, times: np.ndarray) -> Moment:
    """The CoM of flight ``j`` at ``times`` (s after take-off, one per flight-time grid point,
    e.g. α·t_k): take-off + Σ τ_k v_k − g/2 Σ τ_k² λ_k (v_k, λ_k disaggregated by grid point,
    so only the chosen flight time's τ counts)."""
    com_to, vk, lam = ctx.x["com_takeoff"], ctx.x["vk"], ctx.x["lambda"]
    tau = np.asarray(times, dtype=float)[None, :]
    return Moment(
        [(com_to[j, 0:1], 1.0), (vk[j, 0][None, :], tau)],
        [
            (com_to[j, 1:2], 1.0),
            (vk[j, 1][None, :], tau),
            (lam[j][None, :], -GRAVITY / 2 * tau**2),
        ],
        [],
        [],
    )


def _chain(asm, moments, corner, front, depth, margin, off) -> None:
    """The monotone chain y_k over ``moments`` for one point set: its front (``front`` m
    ahead of the moment's x) stays ``margin`` behind the corner until the moment after the
    first y_k = 1 (at the first moment: unless y_0 = 1), and its bottom (``depth`` m under
    the moment's z) is ``margin`` above the corner from y_k = 1 on."""
    xc, zc, x_far, z_deep = corner
    at = (Place.CLEARANCE,)
    y = asm.var(len(moments), 0.0, 1.0, binary=True)
    x_max, z_min = xc - margin - front, zc + margin + depth
    big_x, big_z = x_far - x_max, z_min - z_deep
    for k, m in enumerate(moments):
        if k:
            asm.add(at, [(y[k - 1 : k], 1.0), (y[k : k + 1], -1.0)], [0.0])
        before = max(k - 1, 0)
        terms = [*m.x, (y[before : before + 1], -big_x)]
        terms += [(idx, -coef * big_x) for idx, coef in off.columns]
        theta = [*m.x_theta, *((idx, coef * big_x) for idx, coef in off.theta)]
        asm.add(at, terms, [x_max], theta)
        terms = [(idx, -coef) for idx, coef in m.z] + [(y[k : k + 1], big_z)]
        terms += [(idx, -coef * big_z) for idx, coef in off.columns]
        theta = [(idx, -coef) for idx, coef in m.z_theta]
        theta += [(idx, coef * big_z) for idx, coef in off.theta]
        asm.add(at, terms, [big_z - z_min], theta)


def corner_violations(plan, terrain: Terrain, robot, cfg, phases: np.ndarray) -> list[str]:
    """Where ``plan`` breaks the rule at its moments: the base at the stance's ``phases``
    (shares of the stance, e.g. the model's sample phases) and at
    ``base_clearance_fractions`` of the flight, the tucked foot at ``tucked_foot_fractions``
    after the take-off. One line per (jump, corner, body) that passes the corner below its
    top; empty when the plan keeps the rule (within 1e-6 m)."""
    hx, hz, margin, tol = robot.base_size[0], robot.base_size[2], cfg.base_clearance, 1e-6
    out = []

    def flown(jump, fractions):
        """The CoM at ``fractions`` of the flight, ballistic as in the model's rows."""
        times = np.asarray(fractions, float) * jump.flight_time
        return ballistic_arc(jump.com_takeoff, jump.vel_takeoff, times).reshape(-1, 2)

    for j, jump in enumerate(plan.jumps):
        p, _, _ = stance_profile(robot, jump, np.asarray(phases) * jump.stance_time)
        base = np.concatenate([p, flown(jump, cfg.base_clearance_fractions)])
        foot = np.concatenate([[jump.foothold], flown(jump, cfg.tucked_foot_fractions)])
        bodies = (
            ("base", base, hx, hz),
            ("tucked foot", foot, robot.foot_radius, cfg.tucked_foot_depth),
        )
        for b, xc, zc in step_up_corners(terrain):
            if terrain.segments[jump.segment].x0 >= xc:
                continue  # the corner lies behind this stance
            for name, pts, front, depth in bodies:
                if len(pts) == 1:
                    continue  # no fractions: the model has no chain for it
                above = pts[:, 1] - depth >= zc + margin - tol
                behind = pts[:, 0] + front <= xc - margin + tol
                first = int(np.argmax(above)) if above.any() else len(pts)
                if not ((first == 0 or behind[: first + 1].all()) and above[first:].all()):
                    out.append(
                        f"jump {j}: the {name} passes the corner of segment {b} below its top"
                    )
    return out
