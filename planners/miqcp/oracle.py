"""The oracle: the program of the samples for N jumps as ONE mixed-integer program, with the
foothold segments chosen by the binaries Ξ inside it (the paper's (13)–(14)) and every cell
disjunction exact, solved once, cold, with no enumeration, relaxation, repair or pruning
around it.

The search (:mod:`.search`) reaches the same optimum another way: one foothold sequence at a
time, the cells relaxed and switched on where a solution fails the check, repairs at fixed
flight times, sequences pruned by bounds, on several threads. Both solve the same built model
(the same rows: the oracle checks the search, not the groups), so on the program of the
samples (:class:`planners.miqcp.MiqcpPlanner` with ``refine=False``) their optima must agree
within the MIP gap; ``tests/test_oracle.py`` and ``benchmarks/planner_oracle.py`` hold them
to it. The dense refinement is not part of it: its rows depend on the solutions met on the
way (``docs/planner.md``, "What optimal means").
"""

from __future__ import annotations

import dataclasses
import time
from dataclasses import dataclass

import numpy as np

from leg_env.robot import RobotParams
from leg_env.terrain import DEFAULT_FEATURES, FEATURES, Terrain, generate_terrain
from planners.miqcp.config import PlannerConfig
from planners.miqcp.diagnose import start_problem
from planners.miqcp.extract import extract
from planners.miqcp.planner import MiqcpPlanner
from planners.miqcp.sequences import start_levels
from planners.miqcp.session import SolverSession
from planners.plan import Plan, TouchdownState
from planners.plan_check import check_plan
from planners.status import PlanStatus, SolveStatus


@dataclass(frozen=True, kw_only=True)
class OracleResult:
    """The oracle's answer for one jump count.

    Attributes:
        status: the solver's status, or ``infeasible`` when the start state itself has no
            plan.
        objective: the optimum (N s, GRF impulse); None without a solution.
        plan: the solution as a plan (forward-integrated like the search's); None without.
        solve_time_s: wall time of the one solve (s).
        message: why there is no plan, where the start explains it.
    """

    status: SolveStatus
    objective: float | None
    plan: Plan | None
    solve_time_s: float
    message: str = ""


def solve_oracle(planner: MiqcpPlanner, start: TouchdownState, n_jumps: int) -> OracleResult:
    """The optimum of ``n_jumps`` jumps from ``start`` on ``planner``'s program of the samples,
    in one solve of its built model with Ξ free and every sample's cells exact."""
    prob = planner.problem
    if why := start_problem(prob, start):
        return OracleResult(
            status=SolveStatus.INFEASIBLE,
            objective=None,
            plan=None,
            solve_time_s=0.0,
            message=why,
        )
    cfg = prob.config
    mdl = planner.model(n_jumps, prob.group_of_segment(start.segment))
    layout = mdl.layout
    base = layout.at_start(start.com, start.com_vel, start.foothold, start.segment)
    hull, exact = start_levels(mdl, cfg.refinement(n_jumps), relaxed=False)
    n_pts = len(mdl.points)
    theta = layout.for_round(base, hull, exact, np.ones(n_pts), np.zeros(n_pts), None)
    session = SolverSession(mdl, cfg)
    t0 = time.perf_counter()
    sol = session.solve(theta, warm=False)
    solve_s = time.perf_counter() - t0
    if not sol.found:
        return OracleResult(status=sol.status, objective=None, plan=None, solve_time_s=solve_s)
    plan = extract(prob, mdl, sol.x, sol.objective, start, 1, layout.flight_shift(base))
    return OracleResult(status=sol.status, objective=sol.objective, plan=plan, solve_time_s=solve_s)


DIFFICULTIES = (0.0, 0.25, 0.5, 0.75, 1.0)
"""Generator difficulties the terrain sample cycles through."""
FEATURE_SETS = (DEFAULT_FEATURES, FEATURES, *((f,) for f in FEATURES if f != "flat"))
"""Generator feature sets the terrain sample cycles through: the env's, all, each one alone."""


def terrain_sample(count: int, seed: int = 0) -> list[Terrain]:
    """``count`` generated terrains for checking the search against the oracle: terrain ``i``
    is drawn at difficulty ``DIFFICULTIES[i % 5]`` from ``FEATURE_SETS[i % 8]`` (so every
    difficulty meets every feature set), from the generator state ``(seed, i)``."""
    out = []
    for i in range(count):
        rng = np.random.default_rng((seed, i))
        terrain = generate_terrain(
            rng, DIFFICULTIES[i % len(DIFFICULTIES)], FEATURE_SETS[i % len(FEATURE_SETS)]
        )
        out.append(dataclasses.replace(terrain, name=f"oracle-{seed}-{i}"))
    return out


@dataclass(frozen=True, kw_only=True)
class Agreement:
    """The search against the oracle on one terrain, config and jump count, on the program of
    the samples.

    Attributes:
        terrain, config: their names; n_jumps: the jump count.
        search_status, search_objective, search_time_s: the search's answer (N s, s).
        oracle_status, oracle_objective, oracle_time_s: the oracle's.
        agree: both infeasible, or both optimal within the MIP gap.
        why: what differs, where they do not agree.
        refined_status, refined_objective: the default planner's answer (with the dense
            refinement) on the same case; its optimum is never below the samples' (its
            rows only add to them), and its plan passes ``check_plan``.
        refined_check_ok: whether that plan passes ``check_plan`` (None without a plan).
        refined_program: its ``stats.program``: ``samples`` where no refinement row was
            added anywhere in its search (then it is the samples' optimum too), else
            ``refined``; None without a plan.
    """

    terrain: str
    config: str
    n_jumps: int
    search_status: PlanStatus
    search_objective: float | None
    search_time_s: float
    oracle_status: SolveStatus
    oracle_objective: float | None
    oracle_time_s: float
    agree: bool
    why: str
    refined_status: PlanStatus
    refined_objective: float | None
    refined_check_ok: bool | None
    refined_program: str | None


def _verdict(search: Plan, oracle: OracleResult, gap: float) -> tuple[bool, str]:
    """Whether the two answers agree, and what differs where they do not."""
    if search.status is PlanStatus.INFEASIBLE and oracle.status is SolveStatus.INFEASIBLE:
        return True, ""
    if search.status is not PlanStatus.OPTIMAL or oracle.status is not SolveStatus.OPTIMAL:
        return False, f"search {search.status}, oracle {oracle.status}"
    a, b = float(search.objective), float(oracle.objective)  # type: ignore[arg-type]
    # each side is within the gap of the optimum, and the search prunes within it too
    if abs(a - b) <= 2 * gap * max(abs(a), abs(b)) + 1e-6:
        return True, ""
    return False, f"objective {a:.6f} (search) vs {b:.6f} (oracle) N s"


def compare(
    robot: RobotParams,
    terrain: Terrain,
    config: PlannerConfig,
    n_jumps: int,
    stand_height: float,
    config_name: str = "",
) -> Agreement:
    """The search (``refine=False``), the oracle and the default planner on ``terrain`` for
    ``n_jumps`` jumps from rest at ``stand_height`` (m), each on a planner of its own (so
    none warm-starts another)."""
    start = TouchdownState.at_rest(terrain, stand_height)
    search = MiqcpPlanner(robot, terrain, config, stand_height=stand_height, refine=False)
    t0 = time.perf_counter()
    plan = search.plan(start, n_jumps=n_jumps, explain=False)
    search_s = time.perf_counter() - t0
    oracle = solve_oracle(
        MiqcpPlanner(robot, terrain, config, stand_height=stand_height, refine=False),
        start,
        n_jumps,
    )
    agree, why = _verdict(plan, oracle, config.mip_gap)
    refined = MiqcpPlanner(robot, terrain, config, stand_height=stand_height).plan(
        start, n_jumps=n_jumps, explain=False
    )
    check = check_plan(refined, robot, terrain, start=start).ok if refined.feasible else None
    return Agreement(
        terrain=terrain.name,
        config=config_name,
        n_jumps=n_jumps,
        search_status=plan.status,
        search_objective=plan.objective,
        search_time_s=search_s,
        oracle_status=oracle.status,
        oracle_objective=oracle.objective,
        oracle_time_s=oracle.solve_time_s,
        agree=agree,
        why=why,
        refined_status=refined.status,
        refined_objective=refined.objective,
        refined_check_ok=check,
        refined_program=refined.stats.program,
    )


__all__ = ["Agreement", "OracleResult", "compare", "solve_oracle", "terrain_sample"]
