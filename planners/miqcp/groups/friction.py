"""Friction (the paper's (15)): the GRF stays in the friction cone of its foothold's slope.

Imposed on the free Bézier coefficients: by the convex-hull property of Bézier curves the
whole GRF profile then lies in the (convex) cone, exact and not only at samples (slightly
conservative: a curve can be inside while a coefficient is not). Where Ξ chooses among
slopes, each slope's rows carry a per-row big-M from the force box."""

from __future__ import annotations

import numpy as np

from planners.miqcp.groups.context import ModelContext, Place

FREE = 4
"""Free GRF coefficients per axis and stance (the first is fixed at touchdown, the last 0)."""


def cone_rows(ctx: ModelContext, j: int, grp: int, i: int, rows: slice, rhs) -> None:
    """Rows ``rows`` of slope group ``grp``'s friction matrix (two sides, then the normal) on
    free coefficient ``i`` of stance ``j``: R F ≤ rhs, big-M where Ξ chooses the slope."""
    full = ctx.slope_groups[grp].friction
    rr = full[rows]
    ax, az = ctx.x["grf_x"], ctx.x["grf_z"]
    k = len(rr)
    terms = [(ax[j, i : i + 1].repeat(k), rr[:, 0]), (az[j, i : i + 1].repeat(k), rr[:, 1])]
    at = (Place.STANCE, j, grp, i, rows.start)
    rhs = np.asarray(rhs, float)
    sel = ctx.selection(j, grp)
    if sel is None:
        ctx.asm.add(at, terms, rhs)
        return
    f = ctx.bounds.f_max
    big = (np.abs(full) @ np.array([f, f]))[rows]  # all three rows at once, as in one block
    ctx.asm.add(at, [*terms, (np.repeat(sel[None, :], k, 0), big[:, None])], big + rhs)


def friction(ctx: ModelContext) -> None:
    """For every stance, slope it may have and free coefficient: the cone's two sides, and
    the normal force ≥ 0 (except where :mod:`.normal_force` bounds it)."""
    floored = "normal_force" in ctx.enabled
    for j in range(ctx.n):
        for grp in ctx.stance_groups(j):
            for i in range(FREE):
                cone_rows(ctx, j, grp, i, slice(0, 2), np.zeros(2))
                if not (floored and i in INNER):
                    cone_rows(ctx, j, grp, i, slice(2, 3), np.zeros(1))


INNER = range(3)
"""Free coefficients (0-based) whose normal force :mod:`.normal_force` keeps above its floor:
the inner ones; the last free one leads to take-off."""
