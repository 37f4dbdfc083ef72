"""Footholds (the paper's (13)–(14)): the binaries Ξ pick each intermediate foothold's
segment, and the foothold lies on it, inside its interval; the last one lies in the goal.

Ξ is written in disaggregated form (one foothold copy per segment, scaled by its Ξ: the convex
hull of the union of the segments, tighter than big-M). Exact. A segment's interval keeps
``edge_margin`` from its ends; with the ``step_margins`` group, more near steps (see
:mod:`.steps`).
"""

from __future__ import annotations

import numpy as np

from leg_env.terrain import STEP_HEIGHT, Terrain
from planners.miqcp.config import PlannerConfig
from planners.miqcp.groups.context import ModelContext, Place


def step_down(terrain: Terrain, index: int, cfg: PlannerConfig) -> bool:
    """Whether higher ground lies within ``step_margin`` behind segment ``index``'s start."""
    seg = terrain.segments[index]
    near = [s for s in terrain.segments[:index] if s.x1 > seg.x0 - cfg.step_margin]
    return any(max(s.z0, s.z1) > seg.z0 + STEP_HEIGHT for s in near)


def step_up(terrain: Terrain, index: int) -> bool:
    """Whether segment ``index + 1`` starts where segment ``index`` ends, with a wall up."""
    segs = terrain.segments
    if not 0 <= index < len(segs) - 1:
        return False
    low, high = segs[index], segs[index + 1]
    return low.x1 == high.x0 and high.z0 > low.z1 + STEP_HEIGHT


def lower_x(terrain: Terrain, index: int, cfg: PlannerConfig, steps: bool) -> float:
    """Smallest foothold x (m) on segment ``index``: ``edge_margin`` past its start; with
    ``steps``, ``step_margin`` where higher ground lies just behind it (a step down: the knee,
    which trails the foot, lands clear of the edge), or ``step_up_margin`` where it starts
    with a wall up from the segment it touches (the swinging foot clears the corner)."""
    seg = terrain.segments[index]
    if steps and step_down(terrain, index, cfg):
        return seg.x0 + cfg.step_margin
    if steps and step_up(terrain, index - 1):
        return seg.x0 + cfg.step_up_margin
    return seg.x0 + cfg.edge_margin


def upper_x(terrain: Terrain, index: int, cfg: PlannerConfig, steps: bool) -> float:
    """Largest intermediate foothold x (m) on segment ``index``: ``edge_margin`` before its
    end; with ``steps``, ``riser_margin`` where a step up starts there (the next jump's foot
    lifts clear of its wall before swinging forward)."""
    seg = terrain.segments[index]
    return seg.x1 - (cfg.riser_margin if steps and step_up(terrain, index) else cfg.edge_margin)


def goal_footholds(terrain: Terrain, cfg: PlannerConfig) -> tuple[float, float]:
    """The x interval (m) of the goal where a plan's last foothold may go: the goal interval
    from the smallest foothold x of its segment on (past a step down that is ``step_margin``
    when the config has ``step_margins``, so this part can be much shorter than the goal).
    Empty (lower > upper) when none may."""
    steps = "step_margins" in cfg.groups
    return max(terrain.goal[0], lower_x(terrain, terrain.goal_segment, cfg, steps)), terrain.goal[1]


def footholds(ctx: ModelContext) -> None:
    """Ξ (one binary per intermediate foothold and candidate segment, switched off by θ's
    ``segment_off``), the disaggregated foothold on the chosen segment's interval, and the
    last foothold on the goal's part :func:`goal_footholds` allows."""
    asm, n, terrain, cfg, segs = ctx.asm, ctx.n, ctx.terrain, ctx.cfg, ctx.segs
    feet = ctx.x["feet"]
    x_lo, x_hi = terrain.x_range
    steps = "step_margins" in ctx.enabled
    at = (Place.FOOTHOLDS,)
    one = np.ones(1)
    ctx.x["xi"] = None
    if n > 1:
        xi = ctx.x["xi"] = asm.var((n - 1, len(segs)), 0.0, 1.0, binary=True)
        fx = asm.var((n - 1, len(segs)), min(x_lo, 0.0), max(x_hi, 0.0))
        lo_s = np.array([lower_x(terrain, i, cfg, steps) for i in segs])
        hi_s = np.array([upper_x(terrain, i, cfg, steps) for i in segs])
        slope_s = np.array([terrain.segments[i].slope for i in segs])
        off_s = np.array([terrain.segments[i].offset for i in segs])
        seg_off = ctx.layout.index("segment_off").reshape(n - 1, len(segs))
        for j in range(n - 1):
            asm.add(at, [(xi[j][None, :], 1.0)], one, eq=True)
            asm.add(at, [(xi[j], 1.0)], np.ones(len(segs)), [(seg_off[j], -1.0)])
            asm.add(at, [(fx[j], -1.0), (xi[j], lo_s)], np.zeros(len(segs)))
            asm.add(at, [(fx[j], 1.0), (xi[j], -hi_s)], np.zeros(len(segs)))
            asm.add(at, [(feet[j, 0:1], 1.0), (fx[j][None, :], -1.0)], [0.0], eq=True)
            asm.add(
                at,
                [
                    (feet[j, 1:2], 1.0),
                    (fx[j][None, :], -slope_s[None, :]),
                    (xi[j][None, :], -off_s[None, :]),
                ],
                [0.0],
                eq=True,
            )
    if ctx.to_goal:
        goal = terrain.segments[ctx.goal_seg]
        goal_lo, goal_hi = goal_footholds(terrain, cfg)
        asm.add(at, [(feet[n - 1, 0:1], -1.0)], [-goal_lo])
        asm.add(at, [(feet[n - 1, 0:1], 1.0)], [goal_hi])
        asm.add(
            at, [(feet[n - 1, 1:2], 1.0), (feet[n - 1, 0:1], -goal.slope)], [goal.offset], eq=True
        )
