"""Landing speeds (legjump's): every touchdown comes down, and the final one is slow enough
to stand up from.

The env's swing holds the foot target relative to the base until touchdown, so a body still
rising at touchdown carries the foot up and lands later and farther than planned
(``landing_descent``); a fast drop onto the goal cannot be caught within the torque limits
(``final_landing_speed``). Bounds on the landing velocity: exact."""

from __future__ import annotations

from planners.miqcp.groups.context import ModelContext, Place


def landing_speeds(ctx: ModelContext) -> None:
    """v_z ≤ −landing_descent at every touchdown; |v_x| and the downward v_z of the final
    one within ``final_landing_speed`` (m/s). None on a take-off model."""
    if not ctx.to_goal:
        return
    asm, vland, n = ctx.asm, ctx.x["vland"], ctx.n
    for j in range(n):
        asm.add((Place.LANDING, 0), [(vland[j, 1:2], 1.0)], [-ctx.cfg.landing_descent])
    vx_max, vz_max = ctx.cfg.final_landing_speed
    at = (Place.LANDING, 2)
    asm.add(at, [(vland[n - 1, 0:1], 1.0)], [vx_max])
    asm.add(at, [(vland[n - 1, 0:1], -1.0)], [vx_max])
    asm.add(at, [(vland[n - 1, 1:2], -1.0)], [vz_max])
