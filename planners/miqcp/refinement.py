"""Relax-and-check and the dense refinement of a solved round: where the solution leaves the
model it was solved with, the sequence gets more of its rows for the next round.

1. **Relax-and-check** (:func:`check_samples`): each used sample of the paper's (the
   ``n_t``) must lie in a cell whose torque bound its GRF meets, else its exact cell
   disjunction is switched on. Exact: the reduced model relaxes the full one, so its optimum,
   once every sample checks, is the full model's.
2. **Dense refinement** (:func:`refine`): the true torques (by IK) and Ω are checked at
   ``dense_check`` instants of each stance. The refinement candidates between the ``n_t``
   samples are not the paper's model: a violation switches on the neighbouring candidates'
   hull rows, and a used candidate that leaves Ω or exceeds the limit gets rows of the true
   model at its configuration (the boundary of the Ω rows it crosses; ±Jᵀ(p) F / τ_max ≤ κ).
   Where a violation lies between used samples, their κ is lowered by ``torque_tighten`` and,
   outside Ω, the boundary rows (candidates) or the cells (the paper's samples) move in by the
   depth and ``cell_shrink``. So a returned plan never exceeds τ_max nor leaves Ω.

All functions change only the :class:`planners.miqcp.sequences.FootholdSequence` they are given.
"""

from __future__ import annotations

import numpy as np
import scipy.sparse as sp

from leg_env.robot import com_jacobian, stance_torque_ratio, workspace_margin
from planners.miqcp.config import PlannerConfig
from planners.miqcp.model import START_SAMPLE, BuiltModel, SlopeGroup
from planners.miqcp.problem import PlanningProblem
from planners.miqcp.sequences import Cut, FootholdSequence
from planners.miqcp.workspace import boundary_rows
from planners.plan import Plan, stance_profile

TOL_CHECK = 1e-7
"""Slack (m, or normalised torque) accepted when testing a sample against a cell."""
TOL_REFINE = 1e-9
"""Torque-ratio / workspace-margin slack of the dense refinement (stricter than check_plan)."""
CUT_SLACK = 1e-6
"""Normalised torque a true-torque row keeps below κ (above the solver's row tolerance, so the
solution it returns passes the refinement's check at the row's configuration)."""


def torque_ok(cfg: PlannerConfig, grp: SlopeGroup, d: int, force: np.ndarray, kappa: float) -> bool:
    """Whether ``force`` (N) meets cell ``d``'s torque bound (polygon or ellipse) scaled by κ."""
    if cfg.torque_model == "polygon":
        c_mat, c0 = grp.polygons[d]
        return bool(np.all(c_mat @ force <= c0 * kappa + TOL_CHECK))
    return float(force @ grp.x[d] @ force) <= kappa**2 + TOL_CHECK


def is_candidate(mdl: BuiltModel, cfg: PlannerConfig, idx: int) -> bool:
    """Whether sample point ``idx`` is a refinement candidate (not one of the paper's)."""
    return mdl.points[idx].is_candidate(mdl.n_jumps, cfg.refinement(mdl.n_jumps))


def check_samples(
    prob: PlanningProblem, mdl: BuiltModel, values, sequence: FootholdSequence
) -> bool:
    """Relax-and-check of a solved round (``values``). Each used sample of the paper's outside
    its cells' model (in no cell whose X_d bound it meets) gets its exact cells; each used
    refinement candidate outside Ω gets rows of Ω's boundary, and one whose true torque
    exceeds κ true-torque rows, both at its configuration. Returns whether anything was
    added."""
    robot, cfg = prob.robot, prob.config
    p_all, f_all = values[mdl.cols["p"]], values[mdl.cols["F"]]
    changed = False
    for idx in range(len(mdl.points)):
        if sequence.hull[idx] == 0:
            continue
        grp = mdl.slope_groups[prob.point_group(mdl, values, idx)]
        p, force = p_all[idx], f_all[idx]
        if is_candidate(mdl, cfg, idx):
            slope = grp.slope_rad
            if workspace_margin(robot, p, slope) < TOL_REFINE:
                changed |= add_workspace_cut(prob, sequence, idx, p, slope, cfg.cell_shrink)
            elif stance_torque_ratio(robot, p, force, slope) > sequence.kappa[idx] - TOL_REFINE:
                changed |= add_torque_cut(prob, sequence, idx, p, slope)
        elif sequence.exact[idx] == 0 and not any(
            torque_ok(cfg, grp, d, force, sequence.kappa[idx])
            for d in grp.workspace.cell_of(p, TOL_CHECK)
        ):
            sequence.exact[idx] = 1.0
            changed = True
    return changed


def add_torque_cut(
    prob: PlanningProblem, sequence: FootholdSequence, idx: int, p: np.ndarray, slope: float
) -> bool:
    """True-torque rows ±G F ≤ κ for sample ``idx`` at CoM offset ``p`` (m), G = Jᵀ/τ_max
    there (IK), unless it has them at that configuration; none outside Ω (the workspace
    check adds its rows first). Returns whether rows were added."""
    robot = prob.robot
    if workspace_margin(robot, p, slope) < TOL_REFINE:
        return False
    g = com_jacobian(robot, p, slope).T / robot.tau_max[:, None]
    a = np.vstack([g, -g])
    if any(c.sample == idx and c.column == "F" and np.allclose(c.a, a) for c in sequence.cuts):
        return False
    sequence.cuts.append(Cut(idx, "F", a, np.ones(len(a))))
    return True


def add_workspace_cut(
    prob: PlanningProblem,
    sequence: FootholdSequence,
    idx: int,
    p: np.ndarray,
    slope: float,
    inset: float,
) -> bool:
    """Rows keeping sample ``idx``'s CoM offset ``inset`` (m) inside each row of Ω that ``p``
    (m) violates (:func:`planners.miqcp.workspace.boundary_rows`). Returns whether rows were
    added."""
    a, b = boundary_rows(prob.robot, slope, p, inset)
    if not len(b):
        return False
    sequence.cuts.append(Cut(idx, "p", a, b))
    return True


def cut_rows(mdl: BuiltModel, sequence: FootholdSequence) -> tuple[sp.csr_matrix, np.ndarray]:
    """(A, u) of ``sequence``'s cuts over the stacked x (torque rows scaled by κ)."""
    n_x = mdl.data.n_columns
    if not sequence.cuts:
        return sp.csr_matrix((0, n_x)), np.zeros(0)
    a = np.concatenate([c.a for c in sequence.cuts])
    cols = np.concatenate(
        [np.tile(mdl.cols[c.column][c.sample], (len(c.b), 1)) for c in sequence.cuts]
    )
    upper = np.concatenate(
        [
            sequence.kappa[c.sample] * c.b - CUT_SLACK if c.column == "F" else c.b
            for c in sequence.cuts
        ]
    )
    matrix = sp.csr_matrix(
        (a.ravel(), (np.repeat(np.arange(len(a)), 2), cols.ravel())), shape=(len(a), n_x)
    )
    return matrix, upper


def _violations(prob: PlanningProblem, plan: Plan):
    """(jump, instant times, CoM offsets, margins, torque ratios, slope) of each stance of
    ``plan`` at ``dense_check`` instants."""
    robot = prob.robot
    for j, jump in enumerate(plan.jumps):
        times = np.linspace(0, jump.stance_time, prob.config.dense_check)
        p, _, f = stance_profile(robot, jump, times)
        rel = p - np.array(jump.foothold)
        slope = prob.terrain.slope_angle(jump.segment)
        margin = workspace_margin(robot, rel, slope)
        outside = margin < TOL_REFINE
        ratio = np.zeros(len(times))
        if (~outside).any():
            ratio[~outside] = stance_torque_ratio(robot, rel[~outside], f[~outside], slope)
        yield j, jump, times, rel, margin, ratio, slope


def refine(
    prob: PlanningProblem, mdl: BuiltModel, plan: Plan, sequence: FootholdSequence, values
) -> bool:
    """Dense true-torque and Ω check of ``plan`` (the round's solution ``values``); enforce or
    tighten the samples next to violations, one level per round. Returns whether anything
    changed (then the model is solved again)."""
    cfg = prob.config
    nc = cfg.n_candidates(mdl.n_jumps)
    index = {(pt.jump, pt.candidate): i for i, pt in enumerate(mdl.points)}
    changed = False
    hull0, exact0 = sequence.hull.copy(), sequence.exact.copy()
    candidate = [is_candidate(mdl, cfg, i) for i in range(len(mdl.points))]
    excess: dict[int, float] = {}
    depth: dict[int, tuple[float, np.ndarray, float]] = {}  # worst (depth, p there, slope)
    for j, jump, times, rel, margin, ratio, slope in _violations(prob, plan):
        outside, over = margin < TOL_REFINE, ratio > 1.0 - TOL_REFINE
        for k in np.flatnonzero(outside | over):
            phase = times[k] / jump.stance_time * (nc - 1)
            near = sorted({int(np.floor(phase)), int(np.ceil(phase))})
            near = [index[(j, c)] for c in near if 0 <= c < nc]
            near = [i for i in near if i != START_SAMPLE]  # fixed by the start
            # one level up per round (levels as they were when the round started): unused
            # candidates get their workspace rows; around a torque excess, used samples get
            # true-torque rows; outside Ω, their exact cells
            new_hull = [i for i in near if hull0[i] == 0]
            new_exact = [i for i in near if exact0[i] == 0 and not candidate[i]]
            if new_hull:
                sequence.hull[new_hull] = 1.0
                changed = True
            elif over[k]:
                for i in near:
                    excess[i] = max(excess.get(i, 0.0), float(ratio[k]))
            elif new_exact:
                sequence.exact[new_exact] = 1.0
                changed = True
            else:
                for i in near:
                    d = TOL_REFINE - float(margin[k])
                    if d > depth.get(i, (0.0,))[0]:
                        depth[i] = (d, rel[k], slope)
    return _tighten(prob, mdl, sequence, values, excess, depth, candidate) or changed


def _tighten(prob, mdl, sequence, values, excess, depth, candidate) -> bool:
    """Used samples next to a torque excess: true-torque rows at each one's configuration
    (unless it has them there), with κ lowered by the worst excess and ``torque_tighten``
    (the rows hold at the samples, the excess is between them). Used samples still next to a
    point outside Ω, where the path bulges out between them: candidates get rows of the
    boundary crossed there, that far inside; the paper's samples' cells shrink. Returns
    whether anything changed."""
    cfg = prob.config
    p_all = values[mdl.cols["p"]]
    changed = bool(excess)
    for i, worst in excess.items():
        slope = mdl.slope_groups[prob.point_group(mdl, values, i)].slope_rad
        add_torque_cut(prob, sequence, i, p_all[i], slope)
        sequence.kappa[i] *= cfg.torque_tighten / max(worst, 1.0)
    for i, (worst, at, slope) in depth.items():
        if candidate[i]:
            changed |= add_workspace_cut(prob, sequence, i, at, slope, worst + cfg.cell_shrink)
        else:
            sequence.shrink[i] += worst + cfg.cell_shrink
            changed = True
    return changed
