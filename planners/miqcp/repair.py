"""Repairs: a round whose checks added rows is first solved again at the flight times of its
last solution, where only the cell binaries stay free — a few LPs with the cells fixed too,
then a small MILP — before a full round.

Rows only raise the optimum, so a repair within ``mip_gap`` of the last optimum (the
sequence's bound) is the next round's optimum; one above it but within ``repair_window`` is a
plan that can become the incumbent early.
"""

from __future__ import annotations

import enum
import heapq

import numpy as np

from planners.miqcp.problem import PlanningProblem
from planners.miqcp.refinement import TOL_CHECK, cut_rows
from planners.miqcp.sequences import FootholdSequence
from planners.miqcp.session import Solution, SolverSession
from planners.status import SolveStatus

TOL_SOLVER = 1e-7
"""Row violation (the rows' units) up to which a solution still meets a row: HiGHS's primal
feasibility tolerance."""


class RepairOutcome(enum.Enum):
    """What a repair left in its session (the sequence's next round)."""

    KEPT = "kept"
    """The last solution (a round's optimum) meets the new rows: it is the next optimum."""
    EXACT = "exact"
    """A solution within ``mip_gap`` of the bound: the next round's optimum."""
    FEASIBLE = "feasible"
    """A solution within ``repair_window`` above the bound and below the incumbent: a plan."""
    POINT = "point"
    """A feasible point above the window: the next full round's warm start."""
    NONE = "none"
    """Nothing; the session keeps its last solution."""


def cheapest_combinations(
    choices: list[list[tuple[float, int]]], k: int
) -> list[tuple[tuple[float, int], ...]]:
    """The ``k`` combinations of one entry per list with the least summed distance, in the
    order of ``sorted(itertools.product(*choices), key=summed distance)`` (ties by position).

    Each list must be sorted by distance. A best-first walk over index tuples from a heap: it
    visits O(k · len(choices)) tuples, where the product has exponentially many.
    """
    if k <= 0 or any(not c for c in choices):
        return []

    def cost(idx: tuple[int, ...]) -> float:
        return sum(choices[i][j][0] for i, j in enumerate(idx))

    first = (0,) * len(choices)
    heap = [(cost(first), first)]
    seen = {first}
    out = []
    while heap and len(out) < k:
        _, idx = heapq.heappop(heap)
        out.append(tuple(choices[i][j] for i, j in enumerate(idx)))
        for i in range(len(idx)):
            if idx[i] + 1 < len(choices[i]):
                nxt = (*idx[:i], idx[i] + 1, *idx[i + 1 :])
                if nxt not in seen:
                    seen.add(nxt)
                    heapq.heappush(heap, (cost(nxt), nxt))
    return out


def meets_rows(
    prob: PlanningProblem, session: SolverSession, base, sequence: FootholdSequence
) -> bool:
    """Whether the session's last solution meets every row of ``sequence``'s next round."""
    mdl = session.model
    theta = sequence.theta(mdl, base, prob.config.torque_model == "polygon")
    return mdl.data.satisfies(session.values(), theta, cut_rows(mdl, sequence), TOL_SOLVER)


def cell_fixings(
    prob: PlanningProblem, session: SolverSession, sequence: FootholdSequence, flights: np.ndarray
) -> list[np.ndarray]:
    """Values of every binary for a repair's LPs, near the last solution: the grid indices
    ``flights`` of the flight times, the segments of ``sequence``, and for each exact sample one
    cell — the one it lies in and whose torque bound its F meets, else one of its
    ``repair_lp_cells`` nearest (by the depth outside the cell, m, plus the excess over the
    cell's torque polygon, normalised). At most ``repair_lp_tries`` combinations, the
    nearest (least summed distance) first."""
    cfg, mdl = prob.config, session.model
    values = session.values()
    base = np.zeros(mdl.data.n_binaries)
    base[mdl.cols["lambda"][np.arange(mdl.n_jumps), flights]] = 1.0
    if mdl.cols["xi"] is not None:
        base[mdl.cols["xi"][np.arange(mdl.n_jumps - 1), list(sequence.segments)]] = 1.0
    p_all, f_all = values[mdl.cols["p"]], values[mdl.cols["F"]]
    choices = []
    for (idx, grp), columns in mdl.cells.items():
        if sequence.exact[idx] == 0 or grp != prob.point_group(mdl, values, idx):
            continue
        g = mdl.slope_groups[grp]
        ranked = []
        for d, cell in enumerate(g.workspace.cells):
            outside = np.max(cell.a @ p_all[idx] - cell.b + sequence.shrink[idx])
            c_mat, c0 = g.polygons[d]
            excess = np.max(c_mat @ f_all[idx] - c0 * sequence.kappa[idx])
            ranked.append((max(float(outside), 0.0) + max(float(excess), 0.0), columns[d]))
        ranked.sort()
        choices.append(ranked[: 1 if ranked[0][0] <= TOL_CHECK else cfg.repair_lp_cells])
    fixings = []
    for combo in cheapest_combinations(choices, cfg.repair_lp_tries):
        fixed = base.copy()
        fixed[[col for _, col in combo]] = 1.0
        fixings.append(fixed)
    return fixings


def repair(
    prob: PlanningProblem,
    session: SolverSession,
    base: np.ndarray,
    sequence: FootholdSequence,
    incumbent: float | None,
) -> tuple[RepairOutcome, str]:
    """Solve the next round of ``sequence`` with the flight times of the last solution fixed.

    The LPs of :func:`cell_fixings` come first (HiGHS): one within ``mip_gap`` of the bound
    is EXACT without the MILP, and the best of them below the window and the ``incumbent``
    is FEASIBLE without it too. Otherwise the best LP starts the MILP (whose cutoff is the
    window: a repair that cannot reach it ends fast), and is the POINT when the MILP finds
    nothing below it. Returns the outcome and how it was found ("LP" or "MILP"); the
    session's last solution is the repair's (or, with NONE, what it was)."""
    cfg, mdl = prob.config, session.model
    last = session.last
    flights = np.argmax(session.values()[mdl.cols["lambda"]], axis=1)
    theta = sequence.theta(mdl, base, cfg.torque_model == "polygon", flights)
    window = sequence.bound + max(cfg.repair_window, cfg.mip_gap) * abs(sequence.bound)
    limit = window if incumbent is None else min(window, incumbent)
    exact = sequence.bound + cfg.mip_gap * abs(sequence.bound)
    rows = cut_rows(mdl, sequence)
    best: Solution | None = None
    if session.highs is not None and cfg.repair_lp_tries:
        for fixed in cell_fixings(prob, session, sequence, flights):
            lp = session.solve_lp(theta, rows, fixed)
            if lp.status is SolveStatus.OPTIMAL and (best is None or lp.objective < best.objective):
                best = lp
                if lp.objective <= exact:
                    session.last = best
                    return RepairOutcome.EXACT, "LP"
        if best is not None:
            session.last = best  # the MILP's start, or a feasible point
            if best.objective < limit:
                return RepairOutcome.FEASIBLE, "LP"
    milp = session.solve(theta, limit, rows)
    if milp.status is SolveStatus.OPTIMAL and milp.objective < limit:
        outcome = RepairOutcome.EXACT if milp.objective <= exact else RepairOutcome.FEASIBLE
        return outcome, "MILP"
    if milp.found and milp.x is not None:
        return RepairOutcome.POINT, "MILP"
    if best is not None:  # above the cutoff: still a point of the next round
        session.last = best
        return RepairOutcome.POINT, "LP"
    session.last = last
    return RepairOutcome.NONE, "MILP"
