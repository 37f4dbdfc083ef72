"""The course ahead as a graph of landing cells, and the receding horizon's terminal cost.

A course longer than a plan's horizon cannot be planned to the goal at every decision (the
foothold search grows exponentially in jumps), so :class:`planners.policy.PlannerPolicy` plans
at most ``horizon_jumps`` jumps toward an intermediate landing. This module chooses that
landing. The footholds each segment allows (its interval within the planner's edge and step
margins, :func:`planners.miqcp.groups.footholds.lower_x` and ``upper_x``) are cut into cells of
``horizon_cell`` m; one jump links two cells when the later one starts at most
``reach.forward`` m past the end of the earlier one and lies at most ``reach.up`` m higher or
``reach.down`` m lower (a coarse bound of one jump, from ``configs/planner/policy.yaml``; the
planner decides what is truly feasible). The **cost-to-go** of a cell is the fewest such jumps
from it to the goal's part open to a last foothold (breadth-first, backward from the goal).

The **terminal cost** of a landing cell reached in ``h`` jumps is ``h + cost_to_go``: the jumps
the whole course needs through it. Adjacent cells of one segment that the same number of graph
jumps reaches, with the same cost, are one candidate spanning them (the graph cannot tell them
apart; the planner picks the landing within), so each candidate of a cost is another stretch of
ground. Candidates are ordered by terminal cost, then by the most jumps used within the horizon
(a plan that looks farther ahead), then by the most progress (the span's centre x). A cell from
which the goal cannot be reached has no cost and is never a target, so a landing is always one
from which the course goes on. Jumps backward (to a cell whose centre
lies behind the current foothold) are not in the graph.
"""

from __future__ import annotations

import math
from collections import deque
from dataclasses import dataclass

from leg_env.terrain import Terrain
from planners.miqcp.config import PlannerConfig
from planners.miqcp.groups.footholds import goal_footholds, lower_x, upper_x


@dataclass(frozen=True)
class JumpReach:
    """Coarse bounds of one jump (m): how far past the end of a cell the next may start, and
    how much higher or lower it may lie."""

    forward: float
    up: float
    down: float

    def __post_init__(self) -> None:
        for name in ("forward", "up", "down"):
            if getattr(self, name) <= 0:
                raise ValueError(f"{name} must be > 0 m, found {getattr(self, name)}")


@dataclass(frozen=True)
class Cell:
    """Footholds x in [lo, hi] (m) on terrain segment ``segment``; ``goal``: the goal's part
    open to a last foothold."""

    segment: int
    lo: float
    hi: float
    goal: bool = False

    @property
    def centre(self) -> float:
        return 0.5 * (self.lo + self.hi)


@dataclass(frozen=True)
class Target:
    """A landing the horizon plans toward: ``cell``, reached in ``jumps`` jumps of the graph,
    with ``cost`` = jumps + the cell's cost-to-go."""

    cell: Cell
    jumps: int
    cost: int


@dataclass(frozen=True)
class CourseGraph:
    """The landing cells of ``terrain`` and each one's cost-to-go (jumps to the goal)."""

    terrain: Terrain
    cells: tuple[Cell, ...]
    cost_to_go: tuple[float, ...]
    reach: JumpReach

    @classmethod
    def build(
        cls, terrain: Terrain, config: PlannerConfig, reach: JumpReach, cell: float
    ) -> CourseGraph:
        """The graph of ``terrain`` with cells of at most ``cell`` m, within ``config``'s
        foothold margins. A goal with no part open to a last foothold is reached from no
        cell."""
        if cell <= 0:
            raise ValueError(f"horizon_cell must be > 0 m, found {cell}")
        steps = "step_margins" in config.groups
        cells: list[Cell] = []
        for i in range(len(terrain.segments)):
            lo, hi = lower_x(terrain, i, config, steps), upper_x(terrain, i, config, steps)
            n = max(1, math.ceil((hi - lo) / cell - 1e-9)) if hi > lo else 0
            width = (hi - lo) / max(n, 1)
            cells += [Cell(i, lo + k * width, lo + (k + 1) * width) for k in range(n)]
        g_lo, g_hi = goal_footholds(terrain, config)
        closed = g_hi <= g_lo  # no part of the goal is open to a foothold: nothing reaches it
        if closed:
            g_lo, g_hi = terrain.goal
        cells.append(Cell(terrain.goal_segment, g_lo, g_hi, goal=True))
        graph = cls(terrain, tuple(cells), (), reach)
        cost = [math.inf] * len(cells)
        cost[-1] = 0.0
        queue = deque([] if closed else [len(cells) - 1])
        while queue:  # breadth-first from the goal over reversed jumps
            b = queue.popleft()
            for a in range(len(cells)):
                if cost[a] == math.inf and graph.links(cells[a], cells[b]):
                    cost[a] = cost[b] + 1
                    queue.append(a)
        return cls(terrain, tuple(cells), tuple(cost), reach)

    def height(self, c: Cell) -> float:
        return self.terrain.segments[c.segment].height_at(c.centre)

    def links(self, a: Cell, b: Cell) -> bool:
        """Whether one jump may go from cell ``a`` to cell ``b`` (forward only)."""
        if b.centre <= a.centre or b.lo - a.hi > self.reach.forward:
            return False
        dz = self.height(b) - self.height(a)
        return -self.reach.down <= dz <= self.reach.up

    def from_foothold(self, x: float, segment: int) -> Cell:
        """The point cell of a foothold at ``x`` (m) on ``segment``."""
        return Cell(segment, x, x)

    def goal_jumps(self, start: Cell) -> float:
        """The fewest graph jumps from ``start`` to the goal (inf: none)."""
        return min(
            (1 + c for cell, c in zip(self.cells, self.cost_to_go) if self.links(start, cell)),
            default=math.inf,
        )

    def targets(self, start: Cell, horizon: int) -> list[Target]:
        """The landings within ``horizon`` graph jumps of ``start`` from which the goal can be
        reached, best first: least terminal cost (jumps through the landing to the goal), then
        the most jumps within the horizon, then the most progress. Adjacent cells of one
        segment with the same graph jumps and cost are one target spanning them: the graph
        cannot tell them apart, and the planner chooses the landing within it."""
        frontier: list[Cell | None] = [None]
        found: dict[Cell, int] = {}
        for h in range(1, horizon + 1):
            nxt: list[Cell | None] = []
            for a in frontier:
                src = start if a is None else a
                for b in self.cells:
                    if b not in found and self.links(src, b):
                        found[b] = h
                        nxt.append(b)
            frontier = nxt
        out: list[Target] = []
        for cell, cost in zip(self.cells, self.cost_to_go):  # by segment, then x
            if cell not in found or cost == math.inf:
                continue
            t = Target(cell, found[cell], int(found[cell] + cost))
            prev = out[-1].cell if out else None
            if (
                prev is not None
                and not (prev.goal or cell.goal)
                and prev.segment == cell.segment
                and math.isclose(prev.hi, cell.lo, abs_tol=1e-9)
                and (out[-1].jumps, out[-1].cost) == (t.jumps, t.cost)
            ):
                t = Target(Cell(cell.segment, prev.lo, cell.hi), t.jumps, t.cost)
                out[-1] = t
            else:
                out.append(t)
        out.sort(key=lambda t: (t.cost, -t.jumps, -t.cell.centre))
        return out


__all__ = ["Cell", "CourseGraph", "JumpReach", "Target"]
