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
the whole course needs through it. Candidates are ordered by it (never a dearer one before a
cheaper), then, within a cost, by the most jumps used within the horizon (a plan that looks
farther ahead), then by the distance from the middle of the cell's segment (a landing error
either way stays on it), then by the most progress (the cell's centre x), each segment's best
before any segment's second, so a few tries span several segments. Where none of them has a
plan, :meth:`CourseGraph.spans` offers wider targets: runs of adjacent cells of one segment
with the same graph jumps and cost, merged. A cell from which the goal cannot be reached has no
cost and is never a target, so a landing is always one from which the course goes on. Jumps
backward (to a cell whose centre lies behind the current foothold) are not in the graph.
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
        """The cells within ``horizon`` graph jumps of ``start`` from which the goal can be
        reached, best first: least terminal cost (jumps through the cell to the goal); within
        a cost, the most jumps within the horizon, then the nearest the middle of its segment,
        then the most progress, each segment's best before any segment's second."""
        out = sorted(
            self._reached(start, horizon),
            key=lambda t: (t.cost, -t.jumps, self.off_centre(t.cell), -t.cell.centre),
        )
        firsts = {(t.cost, t.cell.segment): t for t in reversed(out)}
        order = {t: i for i, t in enumerate(out)}
        return sorted(
            out, key=lambda t: (t.cost, firsts[t.cost, t.cell.segment] is not t, order[t])
        )

    def spans(self, start: Cell, horizon: int) -> list[Target]:
        """:meth:`targets` with each run of adjacent cells of one segment, reached in as many
        graph jumps at the same cost, merged into one target spanning them (the planner then
        picks the landing within it), by least cost, the most jumps, then the most progress:
        where no cell has a plan, the landing may lie anywhere on such a stretch."""
        out: list[Target] = []
        for t in sorted(self._reached(start, horizon), key=lambda t: (t.cell.segment, t.cell.lo)):
            prev = out[-1] if out else None
            if (
                prev is not None
                and not (prev.cell.goal or t.cell.goal)
                and prev.cell.segment == t.cell.segment
                and math.isclose(prev.cell.hi, t.cell.lo, abs_tol=1e-9)
                and (prev.jumps, prev.cost) == (t.jumps, t.cost)
            ):
                out[-1] = Target(Cell(t.cell.segment, prev.cell.lo, t.cell.hi), t.jumps, t.cost)
            else:
                out.append(t)
        return sorted(out, key=lambda t: (t.cost, -t.jumps, -t.cell.centre))

    def _reached(self, start: Cell, horizon: int) -> list[Target]:
        """Every cell within ``horizon`` graph jumps of ``start`` from which the goal can be
        reached, as a target (its fewest graph jumps and terminal cost)."""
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
        costs = dict(zip(self.cells, self.cost_to_go))
        return [Target(c, h, int(h + costs[c])) for c, h in found.items() if costs[c] < math.inf]

    def off_centre(self, c: Cell) -> float:
        """m from the centre of ``c`` to the middle of its segment's footholds: a landing in
        the middle leaves the most room for a landing error either way."""
        cells = [d for d in self.cells if d.segment == c.segment and d.goal == c.goal]
        return abs(c.centre - 0.5 * (cells[0].lo + cells[-1].hi))


__all__ = ["Cell", "CourseGraph", "JumpReach", "Target"]
