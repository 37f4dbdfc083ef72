"""Least normal force (legjump's): the inner free GRF coefficients press at least
``min_normal_force`` (N) along the foothold's normal.

A GRF that dips to zero mid-stance lets the real foot lift and slide before the push; the
paper's point mass does not care. By the Bézier hull property this bounds the curve between
those coefficients from below (conservative). It replaces the friction group's unilateral row
(normal force ≥ 0) on those coefficients."""

from __future__ import annotations

from planners.miqcp.groups.context import ModelContext
from planners.miqcp.groups.friction import INNER, cone_rows


def normal_force(ctx: ModelContext) -> None:
    """−n·F ≤ −min_normal_force on the inner free coefficients of every stance and slope."""
    for j in range(ctx.n):
        for grp in ctx.stance_groups(j):
            for i in INNER:
                cone_rows(ctx, j, grp, i, slice(2, 3), [-ctx.cfg.min_normal_force])
