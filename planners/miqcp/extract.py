"""A solved round → :class:`planners.plan.Plan`: the GRF coefficients and flight times the
solver chose, integrated forward from the start (the plan's states are the dynamics', not the
solver's columns), with each flight's shift from θ."""

from __future__ import annotations

import numpy as np

from leg_env.config import to_dict
from planners.miqcp.groups.footholds import goal_footholds
from planners.miqcp.model import BuiltModel
from planners.miqcp.problem import PlanningProblem
from planners.plan import Plan, PlanStats, TouchdownState, integrate_jumps
from planners.status import PlanStatus


def plan_of(
    prob: PlanningProblem,
    mdl: BuiltModel,
    status: PlanStatus,
    *,
    build_s: float,
    solve_s: float,
    rounds: int,
    objective: float | None = None,
    **fields,
) -> Plan:
    """A plan of ``status`` with the model's statistics, built in ``build_s`` and solved in
    ``solve_s`` (s) over ``rounds`` solver calls, of ``objective`` (N s); ``fields``: the
    plan's others (jumps, final, message)."""
    return Plan(
        status=status,
        solver=prob.config.solver,
        solve_time_s=solve_s,
        build_time_s=build_s,
        objective=objective,
        robot=to_dict(prob.robot),
        terrain=prob.terrain.to_dict(),
        stats=PlanStats(
            **mdl.stats, mip_gap_tol=prob.config.mip_gap, rounds=rounds, n_jumps=mdl.n_jumps
        ),
        **fields,
    )


def _footholds(prob: PlanningProblem, mdl: BuiltModel, values, start: TouchdownState):
    """The segments and footholds (m) of the solution: the start's, then each landing's."""
    terrain = prob.terrain
    feet = values[mdl.cols["feet"]]
    segs = [start.segment]
    for j in range(1, mdl.n_jumps):
        segs.append(mdl.segment_ids[int(np.argmax(values[mdl.cols["xi"]][j - 1]))])
    segs.append(terrain.goal_segment)
    footholds = [np.array(start.foothold)]
    for j in range(mdl.n_jumps):
        if not mdl.to_goal:  # a take-off model lands anywhere (its plan is never returned)
            footholds.append(feet[j])
            continue
        seg = terrain.segments[segs[j + 1]]
        lo, hi = seg.x0, seg.x1
        if j == mdl.n_jumps - 1:  # the goal's part the footholds group allows
            goal_lo, goal_hi = goal_footholds(terrain, prob.config)
            lo, hi = max(lo, goal_lo), min(hi, goal_hi)
        # the rows hold the foothold there; this takes off the solver's tolerance (a final
        # foothold 2e-16 m short of the goal's start was not "in the goal")
        x = float(np.clip(feet[j, 0], lo, hi))
        footholds.append(np.array([x, seg.height_at(x)]))
    return segs, footholds


def extract(
    prob: PlanningProblem,
    mdl: BuiltModel,
    values: np.ndarray,
    objective: float,
    start: TouchdownState,
    rounds: int,
    shift: np.ndarray,
) -> Plan:
    """The ``optimal`` plan of the solution ``values`` (objective N s) from ``start``, with the
    flights' ``shift`` (θ's ``flight_shift``, jumps × its width)."""
    robot = prob.robot
    ax = values[mdl.cols["grf_x"]]
    az = np.maximum(values[mdl.cols["grf_z"]], 0.0)
    t_flt = mdl.flight_times[np.argmax(values[mdl.cols["lambda"]], axis=1)]
    segs, footholds = _footholds(prob, mdl, values, start)
    grf_x = [(0.0, *map(float, ax[j]), 0.0) for j in range(mdl.n_jumps)]
    grf_z = [(robot.weight, *map(float, az[j]), 0.0) for j in range(mdl.n_jumps)]
    jumps = integrate_jumps(
        robot,
        start,
        segs[:-1],
        footholds[:-1],
        grf_x,
        grf_z,
        [float(t) for t in t_flt],
        [tuple(map(float, shift[j, :4])) for j in range(mdl.n_jumps)],
    )
    final = {"segment": segs[-1], "foothold": [float(v) for v in footholds[-1]]}
    return plan_of(
        prob,
        mdl,
        PlanStatus.OPTIMAL,
        build_s=0.0,
        solve_s=0.0,
        rounds=rounds,
        objective=objective,
        jumps=jumps,
        final=final,
    )
