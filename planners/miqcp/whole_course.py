"""Whole-course planning: the fewest jumps to the goal of a course of any length, with the
foothold segments chosen inside one MILP (the paper's Ξ) instead of enumerated.

The search of :mod:`.search` enumerates foothold-segment sequences, ``segments ** (jumps − 1)``
of them, so a long course is beyond it (``max_sequences``). Here each jump count N, from
one up to ``jump_limit``, is first solved by the oracle (:func:`.oracle.solve_oracle`): the
program of the samples as ONE MILP with Ξ free and every cell disjunction exact. Its optimum is
the proved optimum of that program for N jumps, and infeasibility proves that N jumps have no
plan in it (nor in the refined program, whose rows only add to it). Where it has a plan, the
segment sequence it chose is planned again by the default planner
(:meth:`.planner.MiqcpPlanner.plan_sequence`: relax-and-check and the dense refinement, then
``check_plan``), so the plan returned respects the true torque limits and Ω between the samples.

What is proved: the jump count is the fewest with a plan in the program of the samples, and
the samples' optimum (``stats.samples_objective``, N s) is a lower bound on every plan of
that count. The refined plan is optimal for its own sequence's refined program; another
sequence could refine to less, so ``stats.refinement_gap`` (the refined objective over the
bound, minus one) says how far from the bound it may be. Where the chosen sequence cannot be
refined (its refinement is infeasible), the count is planned by the enumerating search
where its sequences fit ``max_sequences`` (its plan is then the count's optimum in the refined
program); where that finds none either, the next count is tried. A plan's count is then the
fewest with a refined plan among the counts searched whole, not proved fewest where a count's
sequences were beyond ``max_sequences``.
"""

from __future__ import annotations

import dataclasses
import time

from leg_env.config import to_dict
from planners.miqcp.oracle import solve_oracle
from planners.miqcp.planner import MiqcpPlanner, ProblemTooLarge
from planners.plan import Plan, PlanStats, TouchdownState, WholeCourseCount
from planners.status import PlanStatus, SolveStatus


def plan_whole_course(
    planner: MiqcpPlanner, start: TouchdownState | None = None, max_jumps: int | None = None
) -> Plan:
    """The fewest jumps with a plan from ``start`` (default: at rest on the terrain's start)
    to the goal of ``planner``'s terrain, up to ``max_jumps`` (default the config's
    ``jump_limit``), by the oracle's one MILP per count and the refinement of its sequence.

    ``stats`` gets ``whole_course`` (the counts tried, the oracle's status and time on each),
    ``samples_objective``, ``refinement_gap``, ``oracle_time_s`` (all counts) and
    ``refine_time_s``."""
    cfg = planner.config
    if start is None:
        if planner.stand_height is None:
            raise ValueError("start: None needs the planner's stand_height (m), which is None")
        start = TouchdownState.at_rest(planner.terrain, planner.stand_height)
    limit = cfg.jump_limit if max_jumps is None else max_jumps
    if not 1 <= limit <= cfg.jump_limit:
        raise ValueError(f"max_jumps must be in [1, {cfg.jump_limit}] (jump_limit), found {limit}")
    samples = MiqcpPlanner(
        planner.robot, planner.terrain, cfg, planner.bounds, planner.stand_height, refine=False
    )
    tried: list[WholeCourseCount] = []
    oracle_s = refine_s = 0.0
    unrefined = None  # why the last count the oracle had a plan for has none within the limits
    for n in range(1, limit + 1):
        result = solve_oracle(samples, start, n)
        oracle_s += result.solve_time_s
        tried.append(
            WholeCourseCount(jumps=n, status=result.status, solve_time_s=result.solve_time_s)
        )
        if result.status is SolveStatus.INFEASIBLE:
            if result.message:  # the start itself: no count can help
                return _no_plan(planner, oracle_s, tried, result.message)
            continue
        if result.plan is None:
            why = f"{n} jump(s): the oracle ended {result.status}"
            return _no_plan(planner, oracle_s, tried, why, PlanStatus.of(result.status))
        segments = tuple(j.segment for j in result.plan.jumps[1:])
        t0 = time.perf_counter()
        plan = planner.plan_sequence(start, segments)
        if not plan.feasible:
            plan = _enumerated(planner, start, n) or plan
        refine_s += time.perf_counter() - t0
        if not plan.feasible:  # none of this count within the true limits: one more jump
            unrefined = (
                f"{n} jump(s): the oracle's sequence {list(segments)} has a plan in the program "
                f"of the samples but none within the true limits ({plan.message})"
            )
            continue
        bound = float(result.objective)  # type: ignore[arg-type]
        stats = dataclasses.replace(
            plan.stats,
            whole_course=tuple(tried),
            samples_objective=bound,
            oracle_time_s=oracle_s,
            refine_time_s=refine_s,
            refinement_gap=float(plan.objective) / bound - 1.0,  # type: ignore[arg-type]
        )
        return dataclasses.replace(plan, stats=stats, solve_time_s=oracle_s + refine_s)
    if unrefined is not None:
        return _no_plan(planner, oracle_s, tried, unrefined)
    return _no_plan(planner, oracle_s, tried, f"no plan with 1 to {limit} jumps (proved per count)")


def _enumerated(planner: MiqcpPlanner, start: TouchdownState, n: int) -> Plan | None:
    """The enumerating search's plan of exactly ``n`` jumps where it has one and its sequences
    fit ``max_sequences``, else None."""
    try:
        plan = planner.plan(start, n)
    except ProblemTooLarge:
        return None
    return plan if plan.feasible else None


def _no_plan(
    planner: MiqcpPlanner,
    solve_s: float,
    tried: list[WholeCourseCount],
    message: str,
    status: PlanStatus = PlanStatus.INFEASIBLE,
) -> Plan:
    """A plan without jumps: ``status`` and why (``message``), after the counts ``tried``."""
    cfg = planner.config
    return Plan.without_jumps(
        solver=cfg.solver,
        robot=to_dict(planner.robot),
        terrain=planner.terrain.to_dict(),
        message=message,
        status=status,
        solve_time_s=solve_s,
        stats=PlanStats(mip_gap_tol=cfg.mip_gap, whole_course=tuple(tried)),
    )


__all__ = ["plan_whole_course"]
