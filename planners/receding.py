"""The planner policy's receding horizon on one terrain: plans of at most ``horizon_jumps`` jumps
toward intermediate landings, and their chain over a whole course.

A course whose goal lies beyond the planner's ``max_jumps`` jumps (or beyond ``horizon_jumps``
where the first decision's first jump progresses, or from whose touchdown the fewest-jumps
planner finds none) is planned one decision at a time: each plans toward the best
landing cell of the course graph (:mod:`planners.course`, the terminal cost), on the part of the
terrain from the current segment to that cell's (a *window*, its planner built once), and only
the first jump is played. :class:`planners.policy.PlannerPolicy` builds one
:class:`RecedingHorizon` per terrain and hands it what it shares: how to make a planner, and
its check that the controller lands a plan's first jump where the plan does.
"""

from __future__ import annotations

import dataclasses
import math
import time
from collections.abc import Callable

from leg_env.robot import RobotParams
from leg_env.terrain import Terrain
from planners.course import CourseGraph, Target
from planners.miqcp import MiqcpPlanner, PlannerConfig
from planners.plan import Plan, PlanJump, PlanStats, TouchdownState
from planners.status import PlanStatus


class RecedingHorizon:
    """The receding horizon of ``terrain``; window planners are built once, on first use.

    Args:
        terrain: the env's terrain; ``aimed`` the same with the goal the planner aims at.
        config: the planner's config (``max_jumps``, ``solver``).
        horizon_jumps: most jumps per decision (None: never recede).
        candidates: intermediate landings tried per decision, best first.
        graph: the course graph of ``aimed``.
        robot: the planner's robot (its reach sets how much ground a window holds).
        make_planner: a MIQCP planner of a terrain, with the policy's action box and flight.
        lands_as_planned: whether the controller puts a plan's first jump down where it plans.
    """

    def __init__(
        self,
        terrain: Terrain,
        aimed: Terrain,
        config: PlannerConfig,
        horizon_jumps: int | None,
        candidates: int,
        graph: CourseGraph,
        robot: RobotParams,
        make_planner: Callable[[Terrain], MiqcpPlanner],
        lands_as_planned: Callable[[Plan], bool],
    ) -> None:
        self.terrain, self.aimed, self.config = terrain, aimed, config
        self.horizon_jumps, self.candidates, self.graph = horizon_jumps, candidates, graph
        self.robot = robot
        self.make_planner, self.lands_as_planned = make_planner, lands_as_planned
        self._windows: dict[tuple[int, Target], MiqcpPlanner] = {}

    def recedes(self, start: TouchdownState, beyond: int | None = None) -> bool:
        """Whether the course may be planned with the receding horizon from ``start``: a
        ``horizon_jumps`` is set and the course graph reaches the goal in more than ``beyond``
        jumps (None: the planner's ``max_jumps``, beyond which fewest-jumps mode would not
        reach it; 0: asked where fewest-jumps mode found no plan); a goal the coarse graph
        cannot reach at all is left to the planner."""
        if self.horizon_jumps is None:
            return False
        most = self.config.max_jumps if beyond is None else beyond
        return most < self.goal_jumps(start) < math.inf

    def goal_jumps(self, start: TouchdownState) -> float:
        """The course graph's fewest jumps from ``start``'s foothold to the goal (inf: none)."""
        graph = self.graph
        return graph.goal_jumps(graph.from_foothold(start.foothold[0], start.segment))

    def progresses(self, start: TouchdownState, plan: Plan, offset: int) -> bool:
        """Whether the first jump of ``plan`` (a window's, its segments ``offset`` from the
        terrain's) lands where the course graph needs fewer jumps to the goal than from
        ``start``."""
        nxt = plan.jumps[1] if len(plan.jumps) > 1 else None
        if nxt is None:
            return True  # one jump, to the target: the goal's, or a landing nearer it
        landing = dataclasses.replace(start, foothold=nxt.foothold, segment=nxt.segment + offset)
        return self.goal_jumps(landing) < self.goal_jumps(start)

    def window_planner(self, segment: int, target: Target) -> tuple[MiqcpPlanner, int]:
        """The planner from terrain segment ``segment`` to ``target``'s landing, and the
        index offset of its segments: the terrain's segments from ``segment`` to the target's
        (nothing behind the foothold opens a foothold sequence, and the planner puts none past
        its goal's segment), with the target's cell as the goal (the real goal, aimed, where
        the target is it), and the ground within the robot's reach past the target's segment:
        the riser just ahead of a landing is what the stance there must clear."""
        key = (segment, target)
        if key not in self._windows:
            t, cell = self.terrain, target.cell
            goal = self.aimed.goal if cell.goal else (cell.lo, cell.hi)
            last = max(cell.segment, segment)
            ahead = t.segments[last].x1 + self.robot.workspace.r_max + self.robot.base_size[0]
            while last + 1 < len(t.segments) and t.segments[last + 1].x0 <= ahead:
                last += 1
            seg0 = t.segments[segment]
            part = Terrain(
                f"{t.name}-window", t.segments[segment : last + 1], goal, 0.5 * (seg0.x0 + seg0.x1)
            )
            self._windows[key] = self.make_planner(part)
        return self._windows[key], segment

    def plan(self, start: TouchdownState) -> tuple[Plan, Target, int] | None:
        """The plan of at most ``horizon_jumps`` jumps from ``start`` toward the best of the
        course graph's targets that has one (up to ``candidates`` cells, best first, then as
        many of its spans where no cell has a plan at all; each
        with its graph jumps, at least two where the target is not the goal and the horizon
        allows, then more up to the horizon) whose first jump the controller lands as planned,
        else the best with a plan; its target, and the offset of its window's segment indices;
        None where no candidate has a plan."""
        horizon = self.horizon_jumps or self.config.max_jumps
        here = self.graph.from_foothold(start.foothold[0], start.segment)
        cells = self.graph.targets(here, horizon)[: self.candidates]
        found = self._first_plan(start, cells, horizon)
        if found is not None:
            return found
        spans = [t for t in self.graph.spans(here, horizon) if t not in cells]
        return self._first_plan(start, spans[: self.candidates], horizon)

    def _first_plan(
        self, start: TouchdownState, targets: list[Target], horizon: int
    ) -> tuple[Plan, Target, int] | None:
        """The first of ``targets`` with a plan whose first jump the controller lands as
        planned, else the first with a plan, else None (see :meth:`plan`)."""
        first = None  # the best plan the controller would not land as planned
        for target in targets:
            planner, offset = self.window_planner(start.segment, target)
            local = dataclasses.replace(start, segment=start.segment - offset)
            # a jump that ends a plan lands in any state: only the goal's may, so toward a
            # landing on the way the executed jump is never a plan's last
            fewest = target.jumps if target.cell.goal else max(target.jumps, min(2, horizon))
            for n in range(min(fewest, horizon), horizon + 1):
                plan = planner.plan(local, n, explain=False)
                if plan.feasible:
                    if self.lands_as_planned(plan):
                        return plan, target, offset
                    first = first or (plan, target, offset)
                    break  # more jumps toward this target fly its first jump alike
        return first

    def chain(self, start: TouchdownState, max_decisions: int) -> Plan:
        """One plan of the whole course from ``start``: each decision's first jump, the next
        decision starting from that jump's planned touchdown, in the planner's own model. Every
        jump meets the true limits (``check_plan`` holds it); the status is ``feasible`` (not
        proved optimal), ``stats.decisions`` the decisions made, at most ``max_decisions``.
        Without jumps, saying why, where a decision finds no plan or the goal is not reached."""
        t0 = time.perf_counter()
        jumps: list[PlanJump] = []
        why = f"the goal not reached within {max_decisions} jumps"
        for _ in range(max_decisions):
            found = self.plan(start)
            if found is None:
                why = f"no plan from x = {start.foothold[0]:.3f} m after {len(jumps)} jump(s)"
                break
            part, target, offset = found
            jumps.append(dataclasses.replace(part.jumps[0], segment=part.jumps[0].segment + offset))
            if target.cell.goal and len(part.jumps) == 1:
                final = dict(part.final, segment=part.final["segment"] + offset)  # type: ignore[arg-type]
                return Plan(
                    status=PlanStatus.FEASIBLE,
                    solver=part.solver,
                    solve_time_s=time.perf_counter() - t0,
                    build_time_s=0.0,
                    objective=sum(j.impulse for j in jumps),
                    robot=part.robot,
                    terrain=self.terrain.to_dict(),
                    jumps=tuple(jumps),
                    final=final,
                    stats=PlanStats(decisions=len(jumps)),
                )
            nxt = part.jumps[1]
            start = TouchdownState(
                nxt.foothold, nxt.segment + offset, nxt.com_touchdown, nxt.vel_touchdown
            )
        return Plan.without_jumps(
            solver=self.config.solver,
            robot={},
            terrain=self.terrain.to_dict(),
            message=why,
            solve_time_s=time.perf_counter() - t0,
        )
