"""planners.miqcp.refinement: relax-and-check sends failing samples to their exact cells, and
refinement candidates get rows of the true torque and Ω; the dense check tightens."""

import dataclasses

import numpy as np
import pytest
from pinned import pinned_config

from leg_env.robot import inverse_kinematics, joint_torques, torque_ratio
from leg_env.terrain import load_terrain
from planners import TouchdownState, check_plan
from planners.miqcp.extract import extract
from planners.miqcp.refinement import check_samples, cut_rows, refine, torque_ok
from planners.miqcp.search import Search
from planners.miqcp.sequences import FootholdSequence
from planners.miqcp.session import SolverSession


@pytest.fixture(scope="module")
def paper1(make_planner):
    planner = make_planner(load_terrain("paper-1"))
    return planner, planner.model(2, 0)


def _conservative_point(robot, planner, grp):
    """A (p, F) in a cell with the true torque at 99 % of the limit that the cell's X_d
    bound rejects (X_d is conservative somewhere)."""
    rng = np.random.default_rng(0)
    for cell in grp.workspace.cells:
        p = cell.vertices.mean(axis=0)
        q = inverse_kinematics(robot, -p)
        for u in rng.normal(size=(20, 2)):
            u /= np.linalg.norm(u)
            ratio = torque_ratio(robot, joint_torques(robot, q, u, grp.slope_rad))
            force = u * 0.99 / ratio
            cells = grp.workspace.cell_of(p)
            if not any(torque_ok(planner.config, grp, d, force, 1.0) for d in cells):
                return p, force
    raise AssertionError("X_d should be conservative somewhere")


def test_refinement_candidates_get_rows_of_the_true_model(robot, paper1):
    """Relax-and-check sends one of the paper's samples to its exact cells when its (p, F)
    fails the cells' X_d bound; a refinement candidate gets no cells: rows of the true torque
    at its configuration when that torque exceeds the limit, rows of Ω's boundary when it is
    outside Ω, and nothing when it meets both (X_d is conservative)."""
    planner, mdl = paper1
    grp = mdl.slope_groups[mdl.points[0].slope_groups[0]]
    p, force = _conservative_point(robot, planner, grp)
    r = planner.config.refinement(2)
    index = {(pt.jump, pt.candidate): i for i, pt in enumerate(mdl.points)}
    sample, candidate = index[(0, r)], index[(0, 1)]
    n_pts = len(mdl.points)

    def check(p, force):
        values = np.zeros(mdl.data.n_columns)
        for i in (sample, candidate):
            values[mdl.cols["p"][i]] = p
            values[mdl.cols["F"][i]] = force
        hull = np.zeros(n_pts)
        hull[[sample, candidate]] = 1.0
        sequence = FootholdSequence((0,), hull, np.zeros(n_pts), np.ones(n_pts), np.zeros(n_pts))
        return check_samples(planner.problem, mdl, values, sequence), sequence

    changed, sequence = check(p, force)
    assert changed and np.flatnonzero(sequence.exact).tolist() == [sample] and not sequence.cuts
    changed, sequence = check(p, force * 1.02 / 0.99)  # true torque 2 % over the limit
    (cut,) = sequence.cuts
    assert cut.sample == candidate and cut.column == "F"
    assert np.max(cut.a @ (force * 1.02 / 0.99)) == pytest.approx(1.02)  # G F = τ / τ_max
    assert np.max(cut.a @ force) == pytest.approx(0.99)
    # the cut as rows over x: κ·1 − slack at the candidate's F columns
    a, u = cut_rows(mdl, sequence)
    x = np.zeros(mdl.data.n_columns)
    x[mdl.cols["F"][candidate]] = force * 1.02 / 0.99
    assert np.max(a @ x - u) == pytest.approx(0.02, abs=1e-5)
    knee = np.array([-0.2, 0.2])  # 4 cm inside the knee-clearance disc (3b), r = 0.24 m
    changed, sequence = check(knee, force * 0.0)
    (cut,) = [c for c in sequence.cuts if c.sample == candidate]
    assert cut.column == "p" and np.all(cut.a @ knee > cut.b)  # cuts the point off


def test_dense_check_switches_on_rows_where_a_round_leaves_the_model(robot, make_planner):
    """A first round solved with the paper's samples only (5 N m on paper-1) leaves Ω between
    the samples, which check_plan flags; the dense check switches on the neighbouring
    candidates' rows (it only adds rows or lowers bounds) and says the round must be solved
    again."""
    weak = dataclasses.replace(
        robot, torque_limit=dataclasses.replace(robot.torque_limit, hip=5.0, knee=5.0)
    )
    planner = make_planner(load_terrain("paper-1"), pinned_config(), robot_=weak)
    mdl = planner.model(2, 0)
    start = TouchdownState.at_rest(planner.terrain, planner.stand_height)
    session = SolverSession(mdl, planner.config)
    search = Search(planner.problem, [session], start, 0.0)
    sequence = search.open_[1]  # the foothold on the obstacle
    sol = session.solve(sequence.theta(mdl, search.base, True))
    assert sol.found
    plan = extract(
        planner.problem, mdl, sol.x, sol.objective, start, 1, mdl.layout.flight_shift(search.base)
    )
    assert any(
        "leaves the workspace" in v for v in check_plan(plan, weak, planner.terrain).violations
    )
    hull, kappa = sequence.hull.copy(), sequence.kappa.copy()
    assert refine(planner.problem, mdl, plan, sequence, sol.x)
    assert (sequence.hull >= hull).all() and (sequence.kappa <= kappa).all()
    assert (sequence.hull > hull).any() or (sequence.kappa < kappa).any() or sequence.cuts
