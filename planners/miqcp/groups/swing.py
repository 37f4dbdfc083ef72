"""Swing speed (legjump's): the flight leg moves the foot from its take-off place to its
landing place (relative to the CoM) at most ``swing_speed``·T_flt per axis.

The paper's massless leg could move the foot anywhere within a 50 ms hop; the real leg needs
time to get there. A box per axis on the foot's move, linear in λ (T = Σ t_k λ_k)."""

from __future__ import annotations

from planners.miqcp.groups.context import ModelContext, Place
from planners.miqcp.theta import START_SIZE


def swing_speed(ctx: ModelContext) -> None:
    """|Δ(foothold − CoM)| ≤ swing_speed · T_flt per axis, for every jump."""
    asm, x, t_grid = ctx.asm, ctx.x, ctx.t_grid
    feet, land, com_to, lam = x["feet"], x["land"], x["com_takeoff"], x["lambda"]
    start_foot = START_SIZE - 2  # θ index of the start foothold's x
    at = (Place.SWING,)
    for j in range(ctx.n):
        for a in range(2):
            for sign in (1.0, -1.0):
                terms = [
                    (feet[j, a : a + 1], sign),
                    (land[j, a : a + 1], -sign),
                    (com_to[j, a : a + 1], sign),
                    (lam[j][None, :], -ctx.cfg.swing_speed * t_grid[None, :]),
                ]
                if j == 0:
                    asm.add(at, terms, [0.0], [([start_foot + a], sign)])
                else:
                    asm.add(at, [*terms, (feet[j - 1, a : a + 1], -sign)], [0.0])
