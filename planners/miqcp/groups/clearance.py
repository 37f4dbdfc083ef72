"""Flight clearance (legjump's): the CoM keeps ``flight_clearance`` (m) above the ground it
flies over, at the ``clearance_fractions`` of each flight.

The paper models the CoM only, so its plans skim steps and edges that the tucked, then
extending leg then hits. z(αT) = z_to + α Σ t_k v_z,k − (g α²/2) Σ t_k² λ_k is linear in the
flight's disaggregated variables, so each (take-off segment, landing segment) pair is one
big-M row per fraction α, active when Ξ (or, for the first jump, θ's start segment) picks
both, plus θ's ``flight_shift`` of z at α (a non-ballistic flight's; 0 in the sim). Checked at
those fractions only, not along the whole arc."""

from __future__ import annotations

from leg_env.robot import GRAVITY
from leg_env.terrain import Terrain
from planners.miqcp.groups.context import ModelContext, Place


def between_height(terrain: Terrain, a: int, b: int) -> float | None:
    """Highest ground (m) a flight from segment ``a`` to a later segment ``b`` passes over:
    the far end of ``a`` (the trailing knee leaves over it), the segments strictly between
    and the near end of ``b``; None when ``b`` is not after ``a``."""
    if b <= a:
        return None
    segs = terrain.segments
    zs = [segs[a].z1] + [max(segs[i].z0, segs[i].z1) for i in range(a + 1, b)] + [segs[b].z0]
    return max(zs)


def flight_clearance(ctx: ModelContext) -> None:
    """One row per jump, (take-off, landing) segment pair and clearance fraction. M is the
    largest violation any state in the variable boxes can have."""
    asm, cfg, terrain, n, segs = ctx.asm, ctx.cfg, ctx.terrain, ctx.n, ctx.segs
    x, t_grid = ctx.x, ctx.t_grid
    xi, lam, vk, com_to = x["xi"], x["lambda"], x["vk"], x["com_takeoff"]
    start_th = ctx.layout.index("start_segment")
    shift = ctx.layout.shift_index()[:, 4:]  # Δz at each clearance fraction
    last = [ctx.goal_seg] if ctx.to_goal else []
    g = GRAVITY
    t_max = cfg.flight_time[1]
    z_floor = terrain.z_range[0] - 2 * (abs(cfg.takeoff_vz[0]) * t_max + g * t_max**2 / 2)
    n_all = len(terrain.segments)
    for j in range(n):
        lands = list(last) if j == n - 1 else list(segs)
        takes = list(range(n_all)) if j == 0 else list(segs)
        for a in takes:
            for b in lands:
                height = between_height(terrain, a, b)
                if height is None:
                    continue
                fractions = zip(cfg.clearance_fractions, cfg.flight_clearance, strict=True)
                for i, (alpha, h) in enumerate(fractions):
                    big = height + h - z_floor
                    terms = [
                        (com_to[j, 1:2], -1.0),
                        (vk[j, 1][None, :], -alpha * t_grid[None, :]),
                        (lam[j][None, :], g * alpha**2 / 2 * t_grid[None, :] ** 2),
                    ]
                    rhs = -(height + h)
                    theta_terms = [(shift[j, i : i + 1], 1.0)]
                    if j == 0:
                        rhs += big
                        theta_terms.append((start_th[a : a + 1], -big))
                    else:
                        terms.append((xi[j - 1, segs.index(a) : segs.index(a) + 1], big))
                        rhs += big
                    if j < n - 1:
                        terms.append((xi[j, segs.index(b) : segs.index(b) + 1], big))
                        rhs += big
                    asm.add((Place.CLEARANCE,), terms, [rhs], theta_terms)
