"""Why there is no plan: checks of the start, and, when every foothold-segment sequence came
out infeasible, re-solves of relaxed versions of the model that say which part is the
reason."""

from __future__ import annotations

import dataclasses

import numpy as np

from leg_env.robot import stance_torque_ratio, workspace_margin
from planners.miqcp.groups import GROUPS
from planners.miqcp.problem import PlanningProblem
from planners.miqcp.refinement import TOL_CHECK
from planners.miqcp.sequences import FootholdSequence
from planners.miqcp.session import SolverSession
from planners.plan import TouchdownState


def start_problem(prob: PlanningProblem, start: TouchdownState) -> str | None:
    """Why no plan can start at ``start``, or None: its CoM offset must lie in Ω and carry
    the robot's weight within τ_max (the first GRF coefficient is m g up)."""
    robot = prob.robot
    p = np.subtract(start.com, start.foothold)
    slope = prob.terrain.slope_angle(start.segment)
    margin = float(workspace_margin(robot, p, slope))
    where = f"start: CoM offset ({p[0]:.4f}, {p[1]:.4f}) m from the foothold"
    if margin < -TOL_CHECK:
        return f"{where} is outside the workspace Ω (by {-margin:.4f} m)"
    ratio = float(stance_torque_ratio(robot, p, np.array([0.0, robot.weight]), slope))
    if ratio > 1.0 + TOL_CHECK:
        return f"torque limits: {where} needs {ratio:.3f} τ_max to carry the weight"
    return None


def why_infeasible(
    prob: PlanningProblem,
    session: SolverSession,
    base: np.ndarray,
    hull: np.ndarray,
    exact: np.ndarray,
    closed: list[FootholdSequence],
) -> str:
    """The reason every sequence of ``session``'s model came out infeasible, from ``base``
    (the start's θ) and the sample levels each sequence started with (``hull``, ``exact``).

    Re-solves with every sequence allowed: first with every cell disjunction but the final
    touchdown's relaxed to the hull and without the refinement's rows (feasible: the cells
    with their torque rows, or the rows of the true torque and Ω, are the reason), then also
    with the torque bound lifted (κ = 10⁶; feasible: the torque limit, not the kinematics,
    is the reason)."""
    kappa = min(float(q.kappa.min()) for q in closed)
    if kappa < 1.0:
        return (
            "torque limits (the true-torque refinement tightened the bound to "
            f"{kappa:.2f} τ_max at some samples)"
        )
    layout = session.model.layout
    relaxed = base.copy()
    relaxed[layout.slice("kappa")] = 1.0
    relaxed[layout.slice("segment_off")] = 0.0
    relaxed[layout.slice("shrink")] = 0.0
    relaxed[layout.slice("hull_off")] = 1.0 - hull
    sl = layout.slice("exact_off")
    relaxed[sl.start : sl.stop - 1] = 1.0
    cells = any((q.exact > exact).any() for q in closed)  # exact cells the search added
    added = {c.column for q in closed for c in q.cuts}
    reasons = [
        name
        for name, found in (("torque limits", "F" in added), ("the workspace Ω", "p" in added))
        if found or cells
    ]
    if reasons and session.solve(relaxed).found:
        return " or ".join(reasons)
    relaxed[layout.slice("kappa")] = 1e6
    if session.solve(relaxed).found:
        return "torque limits (even standing at the landing needs more than τ_max)"
    blocking = blocking_groups(prob, session, relaxed)
    if blocking:
        return f"goal out of reach with legjump's {' and '.join(blocking)} rows (feasible without)"
    return "goal out of reach (kinematics, friction)"


def blocking_groups(prob: PlanningProblem, session: SolverSession, theta: np.ndarray) -> list[str]:
    """legjump's constraint groups of the config without whose rows the model is feasible at
    ``theta`` (each left out alone; the paper's groups are never left out). A group that also
    narrows another group's rows (``step_margins``' foothold intervals) is judged by its own
    rows only."""
    mdl = session.model
    out = []
    for name in prob.config.groups:
        if GROUPS[name].paper or name not in mdl.rows:
            continue
        reduced = dataclasses.replace(mdl, data=mdl.data.without_rows(*mdl.rows[name]))
        if SolverSession(reduced, prob.config).solve(theta).found:
            out.append(name)
    return out
