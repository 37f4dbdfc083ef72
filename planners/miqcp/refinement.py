"""Relax-and-check and the dense refinement of a solved round: where the solution leaves the
model it was solved with, the sequence gets more of its rows for the next round.

The **dense program** is the samples' program with the exact cell disjunction (and its torque
bound) at every sample point: the paper's ``n_t`` samples and the ``refine_factor``
refinement candidates between each two of them.

1. **Relax-and-check** (:func:`check_samples`): each point of the program (with the dense
   refinement: every point; without it: the paper's samples) must lie in a cell whose torque
   bound its GRF meets, else its hull rows and exact cell disjunction are switched on. Exact:
   the reduced model relaxes the full one, so its optimum, once every point checks, is the full
   model's (path-independent up to ties).
2. **Dense check** (:func:`refine`): the true torques (by IK) and Ω are checked at
   ``dense_check`` instants of each stance. A solution that passes relax-and-check keeps every
   point inside a cell, so a violation lies between points the dense program holds, where it
   is too coarse: the neighbouring points get their exact cells (a no-op for the solution),
   and the **fallback** rows: around a torque excess, true-torque rows ±Jᵀ(p) F / τ_max ≤ κ
   at each neighbour's configuration with κ lowered by ``torque_tighten``; outside Ω, the
   neighbours' cells move in by the depth and ``cell_shrink``. Those rows depend on the
   solution they were made at (the path); the sequence records the bound it had when it first
   got one (:attr:`planners.miqcp.sequences.FootholdSequence.dense_bound`). A returned plan
   never exceeds τ_max nor leaves Ω at the dense instants.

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


def check_samples(
    prob: PlanningProblem, mdl: BuiltModel, values, sequence: FootholdSequence
) -> bool:
    """Relax-and-check of a solved round (``values``): each point of the program (every point
    with cells where the problem has the dense refinement, else those whose hull is on: the
    paper's samples) without its exact cells, outside its cells' model (in no cell whose
    torque bound its GRF meets), gets its hull and exact cells. Returns whether anything was
    added."""
    cfg = prob.config
    p_all, f_all = values[mdl.cols["p"]], values[mdl.cols["F"]]
    changed = False
    for idx in sorted({i for i, _ in mdl.cells}):
        if sequence.exact[idx] == 1 or not (prob.refine or sequence.hull[idx] == 1):
            continue
        grp = mdl.slope_groups[prob.point_group(mdl, values, idx)]
        p, force = p_all[idx], f_all[idx]
        if not any(
            torque_ok(cfg, grp, d, force, sequence.kappa[idx])
            for d in grp.workspace.cell_of(p, TOL_CHECK)
        ):
            sequence.hull[idx] = sequence.exact[idx] = 1.0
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
    """Dense true-torque and Ω check of ``plan`` (the round's solution ``values``, which passed
    :func:`check_samples`): the points next to a violation get their exact cells and the
    fallback rows (:func:`_tighten`). Returns whether anything changed (then the model is
    solved again)."""
    cfg = prob.config
    nc = cfg.n_candidates(mdl.n_jumps)
    index = {(pt.jump, pt.candidate): i for i, pt in enumerate(mdl.points)}
    excess: dict[int, float] = {}
    depth: dict[int, float] = {}  # worst depth outside Ω (m)
    for j, jump, times, _, margin, ratio, _ in _violations(prob, plan):
        outside, over = margin < TOL_REFINE, ratio > 1.0 - TOL_REFINE
        for k in np.flatnonzero(outside | over):
            phase = times[k] / jump.stance_time * (nc - 1)
            near = sorted({int(np.floor(phase)), int(np.ceil(phase))})
            near = [index[(j, c)] for c in near if 0 <= c < nc]
            near = [i for i in near if i != START_SAMPLE]  # fixed by the start
            sequence.hull[near] = sequence.exact[near] = 1.0
            for i in near:
                if over[k]:
                    excess[i] = max(excess.get(i, 0.0), float(ratio[k]))
                else:
                    depth[i] = max(depth.get(i, 0.0), TOL_REFINE - float(margin[k]))
    if (excess or depth) and sequence.dense_bound is None:
        sequence.dense_bound = sequence.bound
    return _tighten(prob, mdl, sequence, values, excess, depth)


def _tighten(prob, mdl, sequence, values, excess, depth) -> bool:
    """The fallback rows. Points next to a torque excess: true-torque rows at each one's
    configuration (unless it has them there), with κ lowered by the worst excess and
    ``torque_tighten`` (the rows hold at the points, the excess is between them). Points next
    to an instant outside Ω, where the path bulges out between them: their cells move in by
    the worst depth and ``cell_shrink``. Returns whether anything changed."""
    cfg = prob.config
    p_all = values[mdl.cols["p"]]
    for i, worst in excess.items():
        slope = mdl.slope_groups[prob.point_group(mdl, values, i)].slope_rad
        add_torque_cut(prob, sequence, i, p_all[i], slope)
        sequence.kappa[i] *= cfg.torque_tighten / max(worst, 1.0)
    for i, worst in depth.items():
        sequence.shrink[i] += worst + cfg.cell_shrink
    return bool(excess or depth)
