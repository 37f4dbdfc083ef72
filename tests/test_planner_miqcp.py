import dataclasses
import threading
import time
from concurrent.futures import ThreadPoolExecutor

import cvxpy as cp
import numpy as np
import pytest
import scipy.sparse as sp

from agents.suites import load_suite
from leg_env.config import ConfigError, config_dir, load_yaml
from leg_env.env_config import load_env_config
from leg_env.robot import GRAVITY, inverse_kinematics, joint_torques, torque_ratio, workspace_margin
from leg_env.terrain import Segment, Terrain, load_terrain
from planners import MiqcpPlanner, TouchdownState, check_plan, load_planner_config
from planners.miqcp import planner as planner_module
from planners.miqcp.builder import ProgramData
from planners.miqcp.highs import HighsProgram
from planners.miqcp.planner import _Bar, _Batch, _Half, _Sequence
from planners.miqcp.solvers import SIZE_LIMITS, SolverFailed, n_rows, solve, solver_options

STAND_HEIGHT = load_env_config().stand_height
"""m: the env's standing height, the planner's at-rest start."""

# a low obstacle and a near goal: one or two jumps, small enough for the slow solver checks
LOW_OBSTACLE = Terrain(
    "low-obstacle",
    (Segment(-0.5, 0.0, 0.3, 0.0), Segment(0.3, 0.12, 0.5, 0.12), Segment(0.5, 0.0, 1.4, 0.0)),
    (0.75, 1.0),
    0.0,
)


@pytest.fixture(scope="module")
def paper2(robot):
    terrain = load_terrain("paper-2")
    planner = MiqcpPlanner(robot, terrain, stand_height=STAND_HEIGHT)
    return planner, planner.plan()


def test_paper2_solves_and_passes_check(robot, paper2):
    planner, plan = paper2
    assert plan.status == "optimal"
    assert plan.stats["refinement_rows"] > 0  # the dense check added rows of the true model
    assert plan.final["segment"] == 2
    chk = check_plan(plan, robot, planner.terrain)
    assert chk.ok, chk.violations
    assert chk.worst_torque_ratio <= 1.0


def test_paper2_uses_the_stone_with_the_papers_rows(robot, paper2):
    """The paper's program (configs/planner/paper-only.yaml) lands on the sloped stone, as in
    the paper. legjump's rows (swing speed, final landing speed, clearance, steps) make both
    sequences dearer, the stone's more: by default the leg hops on the flat ground first."""
    terrain = paper2[0].terrain
    overrides = load_yaml(config_dir() / "planner" / "paper-only.yaml")
    plan = MiqcpPlanner(
        robot, terrain, load_planner_config(overrides=overrides), stand_height=STAND_HEIGHT
    ).plan()
    assert plan.status == "optimal" and check_plan(plan, robot, terrain).ok
    assert [j.segment for j in plan.jumps] == [0, 1]
    stone = terrain.segments[1]
    x, z = plan.jumps[1].foothold
    assert stone.x0 < x < stone.x1 and z == pytest.approx(stone.height_at(x))
    default = paper2[1]
    assert {j.segment for j in default.jumps} <= {0, 1}  # the start ground or the stone


def test_replans_from_perturbed_touchdowns_on_the_stone(robot, paper2):
    """Touchdowns on the stone ~1 cm and ~5 cm/s off the paper-program plan's: the torque
    limit binds early in the stance. Refinement candidates get rows of the true torque at
    their configuration, so these replan; with the cells' X_d bound there (1.5× the true
    torque at the first one) they were infeasible."""
    planner = paper2[0]
    for com, vel in [((0.323, 0.3643), (1.166, -0.718)), ((0.3067, 0.3748), (1.135, -0.757))]:
        start = TouchdownState((0.58, 0.2225), 1, com, vel)
        plan = planner.plan(start, n_jumps=1)
        assert plan.feasible, plan.message
        assert plan.stats["refinement_rows"] > 0
        assert check_plan(plan, robot, planner.terrain, start=start).ok


@pytest.mark.slow
@pytest.mark.parametrize("torque_model", ["polygon", "quadratic"])
def test_true_model_rows_reach_scip_through_cvxpy(robot, paper2, torque_model):
    """The refinement's rows go to cvxpy's solvers too: SCIP replans from a perturbed
    touchdown on the stone (where the torque limit binds) with them, and its plan passes."""
    cfg = load_planner_config(overrides={"solver": "SCIP", "torque_model": torque_model})
    planner = MiqcpPlanner(robot, paper2[0].terrain, cfg, stand_height=STAND_HEIGHT)
    start = TouchdownState((0.58, 0.2225), 1, (0.323, 0.3643), (1.166, -0.718))
    plan = planner.plan(start, n_jumps=1)
    assert plan.feasible and plan.stats["refinement_rows"] > 0
    assert check_plan(plan, robot, planner.terrain, start=start).ok


def test_start_between_the_cells_and_the_reach_circle_plans(robot):
    """Standing with the CoM 0.355 m above the foot: inside Ω (r_max = 0.36 m), outside every
    cell (their outer edges are chords). The start's sample has no cell rows, so it plans; it
    had none ("goal out of reach") while it had them."""
    planner = MiqcpPlanner(robot, load_terrain("flat"), stand_height=STAND_HEIGHT)
    p0 = np.array([0.0, 0.355])
    assert not planner.groups[0].workspace.cell_of(p0) and workspace_margin(robot, p0, 0.0) > 0
    start = TouchdownState((0.0, 0.0), 0, tuple(p0), (0.0, 0.0))
    plan = planner.plan(start)
    assert plan.feasible, plan.message
    assert check_plan(plan, robot, planner.terrain, start=start).ok


def test_start_foothold_off_its_segment_is_named(robot):
    planner = MiqcpPlanner(robot, load_terrain("flat"), stand_height=STAND_HEIGHT)
    start = TouchdownState((0.0, 0.001), 0, (0.0, 0.25), (0.0, 0.0))
    with pytest.raises(ValueError, match=r"start.foothold: \(0.0, 0.001\) m is not on segment 0"):
        planner.plan(start)


def test_start_outside_the_workspace_is_infeasible(robot):
    planner = MiqcpPlanner(robot, load_terrain("flat"), stand_height=STAND_HEIGHT)
    start = TouchdownState((0.0, 0.0), 0, (0.0, 0.45), (0.0, 0.0))  # beyond r_max = 0.36 m
    plan = planner.plan(start)
    assert plan.status == "infeasible" and not plan.jumps
    assert plan.message == (
        "start: CoM offset (0.0000, 0.4500) m from the foothold is outside the workspace Ω "
        "(by 0.0900 m)"
    )


def test_replan_from_moving_state_reuses_model(robot, paper2):
    planner, plan = paper2
    j = plan.jumps[1]
    start = TouchdownState(j.foothold, j.segment, j.com_touchdown, j.vel_touchdown)
    again = planner.plan(start, n_jumps=1)
    assert again.feasible, again.message
    assert check_plan(again, robot, planner.terrain, start=start).ok
    # a perturbed start on the same segment re-solves the same built model: no build time
    j0 = plan.jumps[0]
    moved = TouchdownState(
        j0.foothold, 0, (j0.com_touchdown[0] + 0.02, j0.com_touchdown[1]), (0.1, 0.0)
    )
    replan = planner.plan(moved, n_jumps=2)
    assert replan.feasible and replan.build_time_s == 0.0
    assert check_plan(replan, robot, planner.terrain, start=moved).ok


def test_relax_and_check_is_exact(robot, paper2):
    """The hull relaxation with checked samples reaches the optimum of the exact cells."""
    planner, plan = paper2
    j = plan.jumps[1]
    start = TouchdownState(j.foothold, j.segment, j.com_touchdown, j.vel_touchdown)
    relaxed = planner.plan(start, n_jumps=1)  # relax_cells_min_jumps 1: the hull, checked
    exact = MiqcpPlanner(  # 1 jump < 2: the exact cells from the start
        robot,
        planner.terrain,
        load_planner_config(overrides={"relax_cells_min_jumps": 2}),
        stand_height=STAND_HEIGHT,
    ).plan(start, n_jumps=1)
    assert exact.feasible and relaxed.feasible
    assert relaxed.objective == pytest.approx(exact.objective, rel=2e-4)
    with pytest.raises(ValueError, match="relax_cells_min_jumps"):
        load_planner_config(overrides={"relax_cells_min_jumps": 0})


def test_sequence_search_order_does_not_change_the_optimum(robot, paper2):
    """Every sequence taking turns (window 1) does other work than the default window on
    paper-2 (the flat-ground and the stone sequences), and reaches the same optimum."""
    planner, plan = paper2
    turns = MiqcpPlanner(
        robot,
        planner.terrain,
        load_planner_config(overrides={"sequence_window": 1.0}),
        stand_height=STAND_HEIGHT,
    ).plan(n_jumps=2)
    assert turns.feasible and check_plan(turns, robot, planner.terrain).ok
    assert plan.stats["sequences"] == turns.stats["sequences"] == 3
    assert turns.objective == pytest.approx(plan.objective, rel=2e-4)
    with pytest.raises(ValueError, match="sequence_window"):
        load_planner_config(overrides={"sequence_window": -0.1})


def test_parallel_workers_are_deterministic(robot, monkeypatch):
    """Two workers solve batches of sequences; the plan does not depend on which solve ends
    first (the same plan twice, and again when free workers close no sequence beside a
    batch), and one worker reaches the same optimum."""
    terrain = load_terrain("paper-1")

    def plans(*workers):
        cfgs = [load_planner_config(overrides={"workers": w}) for w in workers]
        return [
            MiqcpPlanner(robot, terrain, c, stand_height=STAND_HEIGHT).plan(n_jumps=2) for c in cfgs
        ]

    first, again, one = plans(2, 2, 1)
    monkeypatch.setattr(MiqcpPlanner, "_dominated", lambda *args: False)
    (no_beside,) = plans(2)
    assert [p.stats["workers"] for p in (first, again, one)] == [2, 2, 1]
    assert first.jumps == again.jumps == no_beside.jumps
    assert no_beside.stats["closed_beside"] == 0
    assert one.objective == pytest.approx(first.objective, rel=2e-4)
    with pytest.raises(ValueError, match="workers"):
        load_planner_config(overrides={"workers": 0})


def _flat_search(planner):
    """paper-2's models (one per worker) at rest, θ, and its three unsolved sequences (the
    intermediate foothold on the flat ground, the stone, the platform)."""
    start = TouchdownState.at_rest(planner.terrain, planner.stand_height)
    models = [planner.model(2, 0, k) for k in range(2)]
    theta, hull, exact = planner._search_start(models[0], start)
    n_pts = len(hull)
    seqs = [
        _Sequence((k,), hull.copy(), exact.copy(), np.ones(n_pts), np.zeros(n_pts))
        for k in range(3)
    ]
    return start, models, theta, seqs


def test_free_workers_close_sequences_the_bar_beats(robot, paper2, monkeypatch):
    """A batch of paper-2's flat-ground sequence alone leaves the second worker free. With a
    bar (a plan's objective) below every sequence's first round (flat 7.19, stone 7.32,
    platform 8.26 N s), the flat round stops there without a plan or repair, and the free
    worker, while the batch runs (held here until it is done), closes the other two (their
    first rounds with the bar as cutoff), leaving them unsolved and its model's warm start as
    it was. With no bar at first, the flat round's repair finds the optimum's plan (7.192 N s),
    the bar the free worker may close the others with meanwhile. That plan's proof round
    follows at once when the free worker can try every never-solved sequence beside it (one
    here), and waits for a later batch when two never-solved sequences are to take turns. A
    first round above the bar is dominated, one below it is not; a try still running when
    the batch ends is stopped."""
    planner, plan = paper2
    start, models, theta, seqs = _flat_search(planner)
    warm = models[1].solution.copy()
    bar = _Bar()
    bar.lower(7.0)
    tried, both_tried = [], threading.Event()
    dominated_of, round_of = MiqcpPlanner._dominated, MiqcpPlanner._round

    def counted(self, *args):
        tried.append(dominated_of(self, *args))
        if len(tried) == 2:
            both_tried.set()
        return tried[-1]

    def held(self, *args):
        assert both_tried.wait(60)
        return round_of(self, *args)

    monkeypatch.setattr(MiqcpPlanner, "_dominated", counted)
    monkeypatch.setattr(MiqcpPlanner, "_round", held)
    with ThreadPoolExecutor(2) as pool:
        results, dominated = planner._run_batch(
            pool, models, seqs[:1], theta, start, None, bar, seqs
        )
    assert results == [("optimal", None, False, 0, 0)] and seqs[0].rounds == 1
    assert seqs[0].bound == pytest.approx(7.1887, abs=1e-3)
    assert dominated == seqs[1:] and [q.rounds for q in seqs[1:]] == [0, 0]
    assert np.array_equal(models[1].solution, warm)
    monkeypatch.undo()
    for others, proved in ((1, True), (2, False)):
        start, models, theta, seqs = _flat_search(planner)
        with ThreadPoolExecutor(2) as pool:
            results, dominated = planner._run_batch(
                pool, models, seqs[:1], theta, start, None, _Bar(), seqs[: 1 + others]
            )
        ((status, found, final, _, _),) = results
        assert status == "optimal" and final == proved
        assert all(q in seqs[1:] for q in dominated)
        assert found.objective == pytest.approx(plan.objective, rel=2e-4)
    stone = seqs[1]
    assert planner._dominated(models[1], theta, stone, 7.30)
    assert not planner._dominated(models[1], theta, stone, 7.35)
    assert np.array_equal(models[1].solution, warm)
    halt = threading.Event()  # set when the batch ends: a try still running stops
    halt.set()
    planner._set_theta(models[1], theta, stone)
    rows = planner._cut_rows(models[1], stone)
    assert solve(models[1], planner.config, None, rows, halt.is_set) == "interrupted"


def test_proof_round_stops_once_another_plan_beats_the_sequence(robot, paper2):
    """paper-2's flat-ground sequence finds its repair's plan (7.192 N s) and goes on to its
    proof round at once. Where another worker's plan reaches the flat sequence's bound
    (7.1887 N s) meanwhile (a bar that drops to 7.0 when the plan is reported, here), the
    proof stops, whole or in halves: the plan stays an incumbent, not the sequence's
    optimum, and the model keeps it as its last solution (the next round's warm start)."""

    class Beaten(_Bar):
        def lower(self, objective):
            super().lower(min(objective, 7.0))

    planner, plan = paper2
    for split in (False, True):
        start, models, theta, seqs = _flat_search(planner)
        batch = _Batch(Beaten(), go_on=True, split=split)
        status, kept, final, _, _ = planner._round(models[0], theta, seqs[0], start, None, batch)
        assert status == "feasible" and not final
        assert kept.objective == pytest.approx(plan.objective, rel=2e-4)
        assert models[0].objective == pytest.approx(kept.objective)
        assert models[0].solution is not None
        assert seqs[0].bound == pytest.approx(7.1887, abs=1e-3)


def test_batch_hands_out_each_half_once():
    """Halves offered by two rounds at once: a free worker claims the oldest, a round takes
    back only its own untaken one, and none is handed out twice."""
    batch = _Batch(_Bar(), go_on=True, split=True)
    rows = (sp.csr_matrix((0, 3)), np.zeros(0))
    first, second = (_Half(np.zeros(3), rows, 7.0) for _ in range(2))
    batch.offer(first)
    batch.offer(second)
    assert batch.take_back(second) and not batch.take_back(second)
    assert batch.claim() is first and batch.claim() is None
    assert not batch.take_back(first)


def test_split_proof_rounds_do_not_depend_on_where_halves_run(robot, paper2, monkeypatch):
    """paper-2's flat-ground sequence up to its repair's plan (7.192 N s, not yet proved),
    then its proof round three ways: whole, in two halves both on its own worker, and with
    the upper half taken by a free worker's model. The halves give the same status,
    objective and solution wherever they ran, the whole round's optimum within the MIP gap,
    and the free worker's model keeps its warm start. A half whose solver fails hands the
    error to its round, which raises it."""
    planner, plan = paper2
    start, models, theta, seqs = _flat_search(planner)
    flat, cfg = seqs[0], planner.config
    status, kept, final, _, _ = planner._round(
        models[0], theta, flat, start, None, _Batch(_Bar(), go_on=False, split=False)
    )
    assert status == "optimal" and not final
    assert kept.objective == pytest.approx(plan.objective, rel=2e-4)
    mdl, warm = models[0], models[0].solution.copy()
    models[1].solution = helper_warm = warm.copy()
    planner._set_theta(mdl, theta, flat)
    rows = planner._cut_rows(mdl, flat)

    def proof(how):
        mdl.solution = warm.copy()
        if how == "whole":
            return solve(mdl, cfg, kept.objective, rows), mdl.objective, mdl.solution.copy()
        batch = _Batch(_Bar(), go_on=True, split=True)
        if how == "helper":

            def take():
                while (half := batch.claim()) is None:
                    time.sleep(0.001)
                planner._solve_half(models[1], half)

            helper = threading.Thread(target=take)
            helper.start()
        status = planner._split_solve(mdl, kept.objective, rows, batch)
        if how == "helper":
            helper.join()
        return status, mdl.objective, mdl.solution.copy()

    whole, here, helped = proof("whole"), proof("here"), proof("helper")
    assert here[0] == helped[0] == whole[0] == "optimal"
    assert here[1] == helped[1] and np.array_equal(here[2], helped[2])
    assert here[1] == pytest.approx(whole[1], rel=cfg.mip_gap)
    assert np.array_equal(models[1].solution, helper_warm)
    # a solver failure in a half reaches its round (no worker waits for it forever)
    failed = SolverFailed("solver HIGHS failed on a model of 3242 rows: test")
    real, calls = planner_module.solve, []

    def second_fails(*args):
        calls.append(args)
        if len(calls) == 2:
            raise failed
        return real(*args)

    monkeypatch.setattr(planner_module, "solve", second_fails)
    half = _Half(mdl.theta.value.copy(), rows, kept.objective)
    calls.append(None)  # this half's solve is the second call
    planner._solve_half(models[1], half)
    assert half.done.is_set() and half.error is failed
    assert np.array_equal(models[1].solution, helper_warm)
    calls.clear()  # the lower half solves, the upper (here, on this worker) fails
    mdl.solution = warm.copy()
    with pytest.raises(SolverFailed, match="test"):
        planner._split_solve(mdl, kept.objective, rows, _Batch(_Bar(), go_on=True, split=True))
    assert len(calls) == 2


def test_earlier_calls_change_no_optimum(robot):
    # each worker's first solve starts from its last solution of an earlier call (replans from
    # nearby states get faster); among equal optima the plan may differ (seen on "gap"), the
    # optimum does not
    terrain = load_terrain("gap")
    used = MiqcpPlanner(robot, terrain, stand_height=STAND_HEIGHT)
    j0 = used.plan(n_jumps=2).jumps[0]
    com = (j0.com_touchdown[0] + 0.01, j0.com_touchdown[1])
    start = TouchdownState(j0.foothold, j0.segment, com, (0.05, 0.0))
    again = used.plan(start, n_jumps=2)
    fresh = MiqcpPlanner(robot, terrain, stand_height=STAND_HEIGHT).plan(start, n_jumps=2)
    assert again.feasible and again.objective == pytest.approx(fresh.objective, rel=1e-4)


def test_highs_api_solves_the_program_cvxpy_states(robot):
    """The program handed to HiGHS directly (planners.miqcp.highs) is the cvxpy problem: same
    optimum and a solution that meets every row; an infeasible θ gives no solution."""
    terrain = load_terrain("paper-1")
    planner = MiqcpPlanner(robot, terrain, stand_height=STAND_HEIGHT)
    assert planner.plan(n_jumps=2).feasible
    mdl, cfg = planner.model(2, 0), planner.config
    theta = mdl.theta.value.copy()
    theta[mdl.theta_slices["segment_off"]] = 0.0  # every sequence: the Ξ binaries free
    mdl.theta.value = theta
    assert solve(mdl, cfg) == "optimal"
    mdl.problem.solve(solver="HIGHS", **solver_options(cfg))
    assert mdl.objective == pytest.approx(mdl.problem.value, rel=2e-4)
    (a_in, b_in, r_in), (a_eq, b_eq, r_eq) = mdl.data.ineq, mdl.data.eq
    x = mdl.values()
    assert np.all(a_in @ x <= r_in + b_in @ theta + 1e-5)
    assert np.allclose(a_eq @ x, r_eq + b_eq @ theta, atol=1e-5)
    assert mdl.data.c @ x == pytest.approx(mdl.objective)
    # ProgramData.satisfies (the planner's test whether new rows cut a solution off) agrees
    none = (sp.csr_matrix((0, len(x))), np.zeros(0))
    assert mdl.data.satisfies(x, theta, none, 1e-5)
    row = sp.csr_matrix(mdl.data.c)  # c x <= 0.99 c x*: an extra row cutting x off
    assert not mdl.data.satisfies(x, theta, (row, np.array([0.99 * mdl.objective])), 1e-5)
    theta[mdl.theta_slices["flight_off"]] = 1.0  # no flight time allowed
    assert not mdl.data.satisfies(x, theta, none, 1e-5)
    mdl.theta.value = theta
    assert solve(mdl, cfg) == "infeasible" and mdl.solution is None


def test_highs_default_cutoff_keeps_a_solution_at_the_objectives_largest_value():
    """Without a cutoff, HighsProgram sets its own (it keeps HiGHS's root feasibility pump
    off): the objective's largest value over the column bounds, plus 1, so it cuts off
    nothing. A program whose one solution sits at that largest value still solves to it, and
    a column without cost may be unbounded."""
    # x = [binary b, x1 in [-1, 2], x2 in [-3, 0.5], x3 >= 0 without cost]; rows -b <= θ0,
    # x1 <= θ1, x2 <= θ2
    a = sp.csr_matrix(np.array([[-1.0, 0, 0, 0], [0, 1, 0, 0], [0, 0, 1, 0]]))
    data = ProgramData(
        n_binaries=1,
        lb=np.array([-1.0, -3.0, 0.0]),
        ub=np.array([2.0, 0.5, np.inf]),
        c=np.array([1.0, -2.0, -1.0, 0.0]),
        ineq=(a, sp.csr_matrix(np.eye(3)), np.zeros(3)),
        eq=(sp.csr_matrix((0, 4)), sp.csr_matrix((0, 3)), np.zeros(0)),
        quad=None,
        n_theta=3,
    )
    program, options = HighsProgram(data), {"output_flag": False, "mip_rel_gap": 0.0}
    # b = 1, x1 = -1, x2 = -3: every column where its cost is largest, 1 + 2 + 3
    status, objective, x = program.solve(np.array([-1.0, -1.0, -3.0]), options, None)
    assert status == "optimal" and objective == pytest.approx(6.0)
    assert x[:3] == pytest.approx([1.0, -1.0, -3.0])
    status, objective, x = program.solve(np.array([-1.0, -1.0, -4.0]), options, None)
    assert status == "infeasible" and x is None  # x2 <= -4 < its lower bound


def test_refinement_candidates_get_rows_of_the_true_model(robot):
    """Relax-and-check sends one of the paper's samples to its exact cells when its (p, F)
    fails the cells' X_d bound; a refinement candidate gets no cells: rows of the true torque
    at its configuration when that torque exceeds the limit, rows of Ω's boundary when it is
    outside Ω, and nothing when it meets both (X_d is conservative)."""
    planner = MiqcpPlanner(robot, load_terrain("paper-1"), stand_height=STAND_HEIGHT)
    assert planner.plan(n_jumps=2).feasible
    mdl, cfg = planner.model(2, 0), planner.config
    grp = mdl.groups[mdl.points[0].groups[0]]
    rng = np.random.default_rng(0)
    found = None
    for cell in grp.workspace.cells:
        p = cell.vertices.mean(axis=0)
        q = inverse_kinematics(robot, -p)
        for u in rng.normal(size=(20, 2)):
            u /= np.linalg.norm(u)
            ratio = torque_ratio(robot, joint_torques(robot, q, u, grp.slope_rad))
            force = u * 0.99 / ratio  # true torque at 99 % of the limit
            if not any(planner._torque_ok(grp, d, force, 1.0) for d in grp.workspace.cell_of(p)):
                found = p, force
                break
        if found:
            break
    assert found is not None, "X_d should be conservative somewhere"
    r = cfg.refinement(2)
    index = {(pt.jump, pt.candidate): i for i, pt in enumerate(mdl.points)}
    sample, candidate = index[(0, r)], index[(0, 1)]
    n_pts = len(mdl.points)

    def check(p, force):
        values = np.zeros(mdl.data.n_binaries + len(mdl.data.lb))
        for i in (sample, candidate):
            values[mdl.cols["p"][i]] = p
            values[mdl.cols["F"][i]] = force
        hull = np.zeros(n_pts)
        hull[[sample, candidate]] = 1.0
        seq = _Sequence((0,), hull, np.zeros(n_pts), np.ones(n_pts), np.zeros(n_pts))
        return planner._check_samples(mdl, values, seq), seq

    p, force = found
    changed, seq = check(p, force)
    assert changed and np.flatnonzero(seq.exact).tolist() == [sample] and not seq.cuts
    changed, seq = check(p, force * 1.02 / 0.99)  # true torque 2 % over the limit
    (cut,) = seq.cuts
    assert cut.sample == candidate and cut.column == "F"
    assert np.max(cut.a @ (force * 1.02 / 0.99)) == pytest.approx(1.02)  # G F = τ / τ_max
    assert np.max(cut.a @ force) == pytest.approx(0.99)
    knee = np.array([-0.2, 0.2])  # 4 cm inside the knee-clearance disc (3b), r = 0.24 m
    changed, seq = check(knee, force * 0.0)
    (cut,) = [c for c in seq.cuts if c.sample == candidate]
    assert cut.column == "p" and np.all(cut.a @ knee > cut.b)  # cuts the point off


def test_bad_highs_option_is_named(robot):
    cfg = load_planner_config(overrides={"highs_options.mip_no_such_option": 1})
    with pytest.raises(ValueError, match="highs_options: HiGHS rejects mip_no_such_option = 1"):
        MiqcpPlanner(robot, load_terrain("paper-1"), cfg, stand_height=STAND_HEIGHT)


def test_solver_over_a_free_licence_limit_is_named(robot, monkeypatch):
    """A cvxpy solver failing on a model over its free licence's row limit (Gurobi's pip
    licence: 2000 rows) says so with the model's size; under the limit it says the size and
    the solver's reason. (The solver's failure is simulated: gurobipy is not a dependency.)"""
    planner = MiqcpPlanner(robot, load_terrain("paper-2"), stand_height=STAND_HEIGHT)
    mdl = planner.model(2, 0).copy()  # a cvxpy problem (no HiGHS program)
    mdl.theta.value = np.zeros(mdl.theta.shape)
    rows = n_rows(mdl.problem)
    assert rows > SIZE_LIMITS["GUROBI"]

    def fail(self, *args, **kwargs):
        raise cp.SolverError("Solver 'GUROBI' failed.")

    monkeypatch.setattr(cp.Problem, "solve", fail)
    cfg = dataclasses.replace(planner.config, solver="GUROBI")
    limit = f"the model has {rows} rows, over the 2000-row limit of GUROBI's free"
    with pytest.raises(SolverFailed, match=limit + r".*use HIGHS or SCIP"):
        solve(mdl, cfg)
    cfg = dataclasses.replace(planner.config, solver="MOSEK")  # no row limit
    with pytest.raises(SolverFailed, match=f"MOSEK failed on a model of {rows} rows: Solver"):
        solve(mdl, cfg)


def test_cutoff_keeps_the_optimum_and_cell_shrink_holds(robot):
    """A cutoff above the optimum keeps it (the search prunes with the incumbent's objective);
    θ's shrink keeps the sample that far inside its cell."""
    terrain = load_terrain("paper-1")
    planner = MiqcpPlanner(robot, terrain, stand_height=STAND_HEIGHT)
    assert planner.plan(n_jumps=2).feasible
    mdl = planner.model(2, 0)  # θ: the last round's switches; now with every segment allowed
    theta = mdl.theta.value.copy()
    theta[mdl.theta_slices["segment_off"]] = 0.0
    mdl.theta.value = theta
    cfg = planner.config
    assert solve(mdl, cfg) == "optimal"
    best = mdl.objective
    assert solve(mdl, cfg, cutoff=best * 1.001) == "optimal"
    assert mdl.objective == pytest.approx(best, rel=2e-4)
    theta[mdl.theta_slices["shrink"].stop - 1] = 0.01  # the final touchdown: exact cells
    mdl.theta.value = theta
    assert solve(mdl, cfg) == "optimal"
    p = mdl.values()[mdl.cols["p"]][-1]
    depth = max(-np.max(c.a @ p - c.b) for c in planner.groups[0].workspace.cells)
    assert depth >= 0.01 - 1e-6
    assert mdl.objective >= best * (1 - 2e-4)


def test_paper1_solves(robot):
    terrain = load_terrain("paper-1")
    plan = MiqcpPlanner(robot, terrain, stand_height=STAND_HEIGHT).plan(n_jumps=2)
    assert plan.status == "optimal"
    assert check_plan(plan, robot, terrain).ok
    assert terrain.in_goal(plan.final["foothold"][0])


def test_landing_after_a_step_down_passes_its_edge(robot):
    terrain = load_suite("mixed").terrain(30)  # the goal segment starts 0.1 m below, x = 0.59
    edge = terrain.segments[terrain.goal_segment].x0
    margin = load_planner_config().step_down_com_margin
    plan = MiqcpPlanner(robot, terrain, stand_height=STAND_HEIGHT).plan(n_jumps=2)
    assert plan.feasible and plan.jumps[-1].com_landing[0] >= edge + margin - 1e-6
    free = load_planner_config(overrides={"step_down_com_margin": -1000.0})
    short = MiqcpPlanner(robot, terrain, free, stand_height=STAND_HEIGHT).plan(n_jumps=2)
    assert short.feasible and short.jumps[-1].com_landing[0] < edge + margin - 1e-3


def test_footholds_keep_the_riser_margin_before_a_step_up(robot):
    """steps-014: the intermediate foothold on the 16 cm step stays ``riser_margin`` before the
    8.7 cm step up that ends it; with the plain ``edge_margin`` there the optimum goes closer."""
    terrain = load_suite("steps").terrain(14)
    riser = terrain.segments[2].x0
    for margin in (0.08, 0.03):
        cfg = load_planner_config(overrides={"riser_margin": margin})
        plan = MiqcpPlanner(robot, terrain, cfg, stand_height=STAND_HEIGHT).plan(n_jumps=2)
        assert plan.feasible and check_plan(plan, robot, terrain).ok
        assert plan.jumps[1].segment == 1
        x = plan.jumps[1].foothold[0]
        assert x <= riser - margin + 1e-9
        assert (x > riser - 0.08) == (margin == 0.03)
    with pytest.raises(ValueError, match=r"need riser_margin >= edge_margin, found 0\.01, 0\.03"):
        load_planner_config(overrides={"riser_margin": 0.01})


def test_every_touchdown_comes_down(robot):
    """steps-015: without ``landing_descent`` the cheapest plan lands on the step while still
    rising (the env's swing then carries the foot up and lands 9 cm long); with it every
    touchdown, the final one included, comes down."""
    terrain = load_suite("steps").terrain(15)
    for descent in (-1000.0, 0.0):
        cfg = load_planner_config(overrides={"landing_descent": descent})
        plan = MiqcpPlanner(robot, terrain, cfg, stand_height=STAND_HEIGHT).plan(n_jumps=2)
        assert plan.feasible and check_plan(plan, robot, terrain).ok
        vz = [j.vel_takeoff[1] - GRAVITY * j.flight_time for j in plan.jumps]
        assert (max(vz) <= 1e-9) == (descent == 0.0), vz


def test_out_of_reach_goal_is_infeasible(robot):
    terrain = dataclasses.replace(load_terrain("flat"), goal=(1.8, 1.95))
    planner = MiqcpPlanner(robot, terrain, stand_height=STAND_HEIGHT)
    plan = planner.plan(n_jumps=1)
    assert plan.status == "infeasible"
    assert plan.message == "1 jump(s) infeasible: goal out of reach (kinematics, friction)"
    assert not plan.jumps


def test_infeasible_without_explain_solves_no_diagnosis(robot, monkeypatch):
    """explain=False (the closed-loop policy's replans): the same answer, without the
    diagnosis's re-solves, and a message without the reason."""
    terrain = dataclasses.replace(load_terrain("flat"), goal=(1.8, 1.95))
    planner = MiqcpPlanner(robot, terrain, stand_height=STAND_HEIGHT)

    def no_diagnosis(*args):
        raise AssertionError("diagnosed with explain=False")

    monkeypatch.setattr(planner, "_why_infeasible", no_diagnosis)
    plan = planner.plan(n_jumps=1, explain=False)
    assert plan.status == "infeasible" and plan.message == "1 jump(s) infeasible"
    assert not plan.jumps


def _weak(robot, tau):
    return dataclasses.replace(
        robot, torque_limit=dataclasses.replace(robot.torque_limit, hip=tau, knee=tau)
    )


def test_torque_binding_plan_respects_true_limit(robot):
    terrain = LOW_OBSTACLE
    nominal = MiqcpPlanner(robot, terrain, stand_height=STAND_HEIGHT).plan(n_jumps=2)
    weak = _weak(robot, 5.0)
    plan = MiqcpPlanner(weak, terrain, stand_height=STAND_HEIGHT).plan(n_jumps=2)
    assert plan.feasible, plan.message
    chk = check_plan(plan, weak, terrain)
    assert chk.ok, chk.violations
    assert chk.worst_torque_ratio <= 1.0
    assert plan.objective > nominal.objective + 1e-3  # the limit binds: a costlier plan


@pytest.mark.slow
def test_torque_binding_refinement_converges_at_low_torque(robot):
    # 4.25 N m: with the flight-clearance and step rows, 4.0 N m has no 2-jump plan here
    weak = _weak(robot, 4.25)
    terrain = LOW_OBSTACLE
    plan = MiqcpPlanner(weak, terrain, stand_height=STAND_HEIGHT).plan(n_jumps=2)
    assert plan.feasible, plan.message
    assert check_plan(plan, weak, terrain).ok


def test_torque_too_weak_is_infeasible_with_reason(robot):
    plan = MiqcpPlanner(_weak(robot, 1.0), load_terrain("flat"), stand_height=STAND_HEIGHT).plan(
        n_jumps=1
    )
    assert plan.status == "infeasible" and not plan.jumps
    assert plan.message.startswith("torque limits: start: CoM offset (0.0000, 0.2500) m")
    assert plan.message.endswith("needs 1.394 τ_max to carry the weight")
    plan = MiqcpPlanner(_weak(robot, 1.5), load_terrain("flat"), stand_height=STAND_HEIGHT).plan(
        n_jumps=1
    )
    assert plan.status == "infeasible" and "torque limits" in plan.message  # it stands, no jump


def test_fewest_jumps_says_why_each_count_failed(robot):
    # the diagnosis runs only once no count has a plan, and names each count's reason
    cfg = load_planner_config(overrides={"max_jumps": 2})
    plan = MiqcpPlanner(
        _weak(robot, 1.5), load_terrain("flat"), cfg, stand_height=STAND_HEIGHT
    ).plan()
    assert plan.status == "infeasible" and not plan.jumps
    assert plan.message.startswith("no plan with 1 to 2 jumps: 1 jump(s) infeasible: torque")
    assert "; 2 jump(s) infeasible: torque limits" in plan.message


def test_touchdown_without_a_take_off_ends_the_fewest_jumps_search(robot):
    """An open-loop landing on mixed-040 (CoM 21 cm behind the foot, falling at 0.84 m/s): no
    first stance from it stays within τ_max and Ω, whatever the landing. The take-off model
    (the first jump of any plan, no landing rows) says so, and fewest-jumps mode stops after
    one jump instead of proving 2 and 3 jumps infeasible; 2 jumps are infeasible too."""
    terrain = load_suite("mixed").terrain(40)
    planner = MiqcpPlanner(robot, terrain, stand_height=STAND_HEIGHT)
    start = TouchdownState((0.60676, 0.0), 1, (0.39383, 0.23975), (0.77917, -0.84356))
    assert not planner.takes_off(start)
    plan = planner.plan(start)
    assert plan.status == "infeasible" and not plan.jumps
    assert plan.message.startswith("no plan with 1 to 3 jumps: 1 jump(s) infeasible: torque")
    assert plan.message.endswith(
        "no take-off from this start (to a landing anywhere) meets the torque limits and Ω, "
        "so more jumps cannot help"
    )
    assert planner.plan(start, 2).status == "infeasible"
    slower = dataclasses.replace(start, com=(0.58, 0.26), com_vel=(0.3, -0.3))
    assert planner.takes_off(slower) and planner.plan(slower).feasible
    with pytest.raises(ValueError, match="n_jumps: a take-off model has 1 jump, found 2"):
        planner.model(2, 0, to_goal=False)


@pytest.mark.slow
def test_quadratic_model_on_scip(robot):
    terrain = LOW_OBSTACLE
    cfg = load_planner_config(overrides={"solver": "SCIP", "torque_model": "quadratic"})
    plan = MiqcpPlanner(robot, terrain, cfg, stand_height=STAND_HEIGHT).plan(n_jumps=2)
    assert plan.status == "optimal" and plan.solver == "SCIP"
    chk = check_plan(plan, robot, terrain)
    assert chk.ok, chk.violations
    milp = MiqcpPlanner(robot, terrain, stand_height=STAND_HEIGHT).plan(
        n_jumps=2
    )  # the quadratic model is less conservative
    assert plan.objective <= milp.objective + 1e-3


def test_config_errors_name_the_key():
    with pytest.raises(ConfigError, match="n_rr"):
        load_planner_config(overrides={"n_rr": 3})
    with pytest.raises(ConfigError, match="quadratic"):
        load_planner_config(overrides={"torque_model": "quadratic", "solver": "HIGHS"})
    assert load_planner_config(overrides={"flight_time": "[0.1, 0.5]"}).flight_time == (0.1, 0.5)
    with pytest.raises(ConfigError, match="flight_time_step"):
        load_planner_config(overrides={"flight_time_step": 0})
    assert np.isclose(load_planner_config().mip_gap, 1e-4)


def test_one_jump_models_take_their_own_refinement_grid(robot):
    """1-jump models (the replans after each landing) get ``refine_factor_one_jump``
    candidate samples per interval, longer ones ``refine_factor``; both plan feasibly."""
    cfg = load_planner_config(overrides={"refine_factor": 2, "refine_factor_one_jump": 5})
    terrain = load_terrain("flat")
    planner = MiqcpPlanner(robot, terrain, cfg, stand_height=STAND_HEIGHT)
    for n, r in ((1, 5), (2, 2)):
        first_stance = {p.candidate for p in planner.model(n, 0).points if p.jump == 0}
        assert first_stance == set(range((cfg.n_t - 1) * r + 1))
        plan = planner.plan(n_jumps=n)
        assert plan.feasible, plan.message
        assert check_plan(plan, robot, terrain).ok
    with pytest.raises(ValueError, match="refine_factor_one_jump must be >= 1, found 0"):
        load_planner_config(overrides={"refine_factor_one_jump": 0})


def test_repairs_at_fixed_flight_times_keep_the_optimum(robot, paper2):
    """Rounds re-solved first at their flight times as MILPs in the cell binaries (repairs,
    without their LPs) reach the optimum of full rounds on paper-2, with fewer full rounds,
    and the plan passes check_plan."""
    terrain = paper2[0].terrain
    repaired, full = (
        MiqcpPlanner(
            robot, terrain, load_planner_config(overrides=o), stand_height=STAND_HEIGHT
        ).plan(n_jumps=2)
        for o in ({"repair_lp_tries": 0}, {"repair": False})
    )
    assert repaired.feasible and full.feasible
    assert repaired.stats["repairs"] > 0 and full.stats["repairs"] == 0
    assert repaired.stats["rounds"] - repaired.stats["repairs"] < full.stats["rounds"]
    assert abs(repaired.objective - full.objective) <= 1e-4 * full.objective
    assert check_plan(repaired, robot, terrain).ok
    with pytest.raises(ValueError, match=r"repair_window must be >= 0, found -0\.5"):
        load_planner_config(overrides={"repair_window": -0.5})


def test_repair_retries_keep_the_optimum_with_fewer_full_rounds(robot, paper2):
    """From a moving start on paper-2 a repair's plan fails the check; retried with the rows
    the check added, at the same flight times, it is repaired without one of the full rounds,
    and the plan is the one of full rounds (within the MIP gap), passing check_plan."""
    planner, plan = paper2
    j0 = plan.jumps[0]
    com = (j0.com_touchdown[0] + 0.02, j0.com_touchdown[1] - 0.01)
    start = TouchdownState(j0.foothold, j0.segment, com, (0.05, 0.0))
    retried, once = (
        MiqcpPlanner(
            robot, planner.terrain, load_planner_config(overrides=o), stand_height=STAND_HEIGHT
        ).plan(start, 2)
        for o in ({"workers": 1}, {"workers": 1, "repair_retries": 0})
    )
    assert retried.feasible and once.feasible
    full_rounds = [p.stats["rounds"] - p.stats["repairs"] for p in (retried, once)]
    assert full_rounds[0] < full_rounds[1]
    assert abs(retried.objective - once.objective) <= 1e-4 * once.objective
    assert check_plan(retried, robot, planner.terrain, start=start).ok
    with pytest.raises(ValueError, match=r"repair_retries must be >= 0, found -1"):
        load_planner_config(overrides={"repair_retries": -1})


def test_repair_lps_give_points_of_the_repair_milp(robot, paper2, monkeypatch):
    """Each repair is solved both ways on paper-2: its LPs (every binary fixed near the last
    solution) and the MILP in the cell binaries. An LP's point is a point of the MILP, so it
    is never below the MILP's optimum, and it is "exact" only where the MILP is; the LPs do
    repair some rounds, and the plan passes check_plan."""
    planner = MiqcpPlanner(
        robot,
        paper2[0].terrain,
        load_planner_config(overrides={"workers": 1}),
        stand_height=STAND_HEIGHT,
    )
    lp_cfg = planner.config
    milp_cfg = dataclasses.replace(lp_cfg, repair_lp_tries=0)
    repair = MiqcpPlanner._repair
    seen = []

    def both(self, mdl, theta, seq, incumbent):
        saved = mdl.objective, mdl.solution
        self.config = milp_cfg
        milp = repair(self, mdl, theta, seq, incumbent)[0], mdl.objective
        self.config = lp_cfg
        mdl.objective, mdl.solution = saved
        outcome, how = repair(self, mdl, theta, seq, incumbent)
        seen.append((milp, outcome, how, mdl.objective))
        return outcome, how

    monkeypatch.setattr(MiqcpPlanner, "_repair", both)
    plan = planner.plan(n_jumps=2)
    assert plan.feasible and check_plan(plan, robot, planner.terrain).ok
    by_lp = [s for s in seen if s[2] == "LP"]
    assert by_lp and any(outcome == "exact" for _, outcome, _, _ in by_lp)
    for (milp, milp_value), outcome, _, value in by_lp:
        if milp in ("exact", "feasible"):  # the MILP's optimum below its cutoff
            assert value >= milp_value * (1 - lp_cfg.mip_gap)
        if outcome == "exact":
            assert milp == "exact"
        if milp == "none":  # nothing below the cutoff
            assert outcome == "point"
        if outcome == "feasible":  # a plan below the window: the MILP has one too
            assert milp in ("exact", "feasible")
    with pytest.raises(ValueError, match=r"repair_lp_cells must be >= 1, found 0"):
        load_planner_config(overrides={"repair_lp_cells": 0})
    with pytest.raises(ValueError, match=r"repair_lp_tries must be >= 0, found -1"):
        load_planner_config(overrides={"repair_lp_tries": -1})
