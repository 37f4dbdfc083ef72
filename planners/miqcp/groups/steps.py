"""Step margins (legjump's): footholds keep wider margins near steps, and a touchdown onto a
step-down segment brings the CoM past its edge.

The paper models a point foot; on the real leg the knee trails the foot and the swinging
foot sweeps ahead of it, so plans that keep only ``edge_margin`` from a step hit it. With
this group, :mod:`.footholds` narrows each segment's interval (``step_margin`` past a step
down, ``step_up_margin`` past a step up, ``riser_margin`` before one), and this group adds
the rows ``x_land ≥ edge + step_down_com_margin`` for landings onto a step-down segment
(exact: Ξ picks one bound per intermediate landing; the others get the lowest x any state
reaches, so no big-M)."""

from __future__ import annotations

import numpy as np

from planners.miqcp.groups.context import ModelContext, Place
from planners.miqcp.groups.footholds import step_down


def step_margins(ctx: ModelContext) -> None:
    """The CoM of every touchdown onto a step-down segment lands ``step_down_com_margin``
    (m) past its start."""
    asm, terrain, cfg, n = ctx.asm, ctx.terrain, ctx.cfg, ctx.n
    land, xi = ctx.x["land"], ctx.x["xi"]
    lowest = terrain.x_range[0] - ctx.robot.workspace.r_max

    def com_bound(i: int) -> float:
        seg = terrain.segments[i]
        return seg.x0 + cfg.step_down_com_margin if step_down(terrain, i, cfg) else lowest

    for j in range(n - 1):
        b_s = np.array([com_bound(i) for i in ctx.segs])
        if (b_s > lowest).any():
            terms = [(land[j, 0:1], -1.0), (xi[j][None, :], b_s[None, :])]
            asm.add((Place.STEP_DOWN,), terms, [0.0])
    if ctx.to_goal and com_bound(ctx.goal_seg) > lowest:
        asm.add((Place.LANDING, 1), [(land[n - 1, 0:1], -1.0)], [-com_bound(ctx.goal_seg)])
