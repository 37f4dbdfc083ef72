import dataclasses

import numpy as np
import pytest
from pinned import pinned_config

from agents.suites import load_suite
from leg_env.env_config import load_env_config
from leg_env.robot import GRAVITY, workspace_margin
from leg_env.terrain import Segment, Terrain, load_terrain
from planners import MiqcpPlanner, TouchdownState, check_plan, load_planner_config
from planners.miqcp import parallel, search

STAND_HEIGHT = load_env_config().stand_height  # the env robot's at-rest start (m)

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
    assert plan.stats.refinement_rows > 0  # the dense check added rows of the true model
    assert plan.final["segment"] == 2
    chk = check_plan(plan, robot, planner.terrain)
    assert chk.ok, chk.violations
    assert chk.worst_torque_ratio <= 1.0


def test_paper2_uses_the_stone_with_the_papers_rows(robot, paper2):
    """The paper's program (configs/planner/paper-only.yaml) lands on the sloped stone, as in
    the paper. legjump's rows (swing speed, final landing speed, clearance, steps) make both
    sequences dearer, the stone's more: by default the leg hops on the flat ground first."""
    terrain = paper2[0].terrain
    cfg = load_planner_config("paper-only")
    plan = MiqcpPlanner(robot, terrain, cfg, stand_height=STAND_HEIGHT).plan()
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
        assert plan.stats.refinement_rows > 0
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
    assert plan.feasible and plan.stats.refinement_rows > 0
    assert check_plan(plan, robot, planner.terrain, start=start).ok


def test_start_between_the_cells_and_the_reach_circle_plans(robot):
    """Standing with the CoM 0.355 m above the foot: inside Ω (r_max = 0.36 m), outside every
    cell (their outer edges are chords). The start's sample has no cell rows, so it plans; it
    had none ("goal out of reach") while it had them."""
    planner = MiqcpPlanner(robot, load_terrain("flat"), stand_height=STAND_HEIGHT)
    p0 = np.array([0.0, 0.355])
    assert not planner.slope_groups[0].workspace.cell_of(p0)
    assert workspace_margin(robot, p0, 0.0) > 0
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
    assert plan.stats.sequences == turns.stats.sequences == 3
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
    monkeypatch.setattr(parallel, "dominated", lambda *args: False)
    (no_beside,) = plans(2)
    assert [p.stats.workers for p in (first, again, one)] == [2, 2, 1]
    assert first.jumps == again.jumps == no_beside.jumps
    assert no_beside.stats.closed_beside == 0
    assert one.objective == pytest.approx(first.objective, rel=2e-4)
    with pytest.raises(ValueError, match="workers"):
        load_planner_config(overrides={"workers": 0})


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


def test_bad_highs_option_is_named(robot):
    cfg = load_planner_config(overrides={"highs_options.mip_no_such_option": 1})
    with pytest.raises(ValueError, match="highs_options: HiGHS rejects mip_no_such_option = 1"):
        MiqcpPlanner(robot, load_terrain("paper-1"), cfg, stand_height=STAND_HEIGHT)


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
    8.7 cm step up that ends it; with the plain ``edge_margin`` there the optimum goes closer
    (the footholds' rows alone: without the base clearance, which also keeps the body off that
    riser and moves this optimum onto the next step)."""
    terrain = load_suite("steps").terrain(14)
    riser = terrain.segments[2].x0
    edge = load_planner_config().edge_margin
    for margin in (0.08, edge):
        cfg = pinned_config(riser_margin=margin)
        plan = MiqcpPlanner(robot, terrain, cfg, stand_height=STAND_HEIGHT).plan(n_jumps=2)
        assert plan.feasible and check_plan(plan, robot, terrain).ok
        assert plan.jumps[1].segment == 1
        x = plan.jumps[1].foothold[0]
        assert x <= riser - margin + 1e-9
        assert (x > riser - 0.08) == (margin == edge)
    with pytest.raises(ValueError, match=rf"need riser_margin >= edge_margin, found 0\.01, {edge}"):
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

    monkeypatch.setattr(search, "why_infeasible", no_diagnosis)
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
    one jump instead of proving 2 and 3 jumps infeasible (4.3 s); 2 jumps are infeasible too."""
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
    without their LPs) reach a plan within 2 % of full rounds' on paper-2, with fewer full
    rounds, and the plan passes check_plan. The refinement rows the dense check adds depend
    on which of equal optima the solver returns, so the two paths may end at the optima of
    different programs: both 7.189 N s at a 3 cm margin with HiGHS 1.15, 7.299 against 7.189
    with 1.16."""
    terrain = paper2[0].terrain
    repaired, full = (
        MiqcpPlanner(
            robot,
            terrain,
            load_planner_config(overrides={**o, "edge_margin": 0.03}),
            stand_height=STAND_HEIGHT,
        ).plan(n_jumps=2)
        for o in ({"repair_lp_tries": 0}, {"repair": False})
    )
    assert repaired.feasible and full.feasible
    assert repaired.stats.repairs > 0 and full.stats.repairs == 0
    assert repaired.stats.rounds - repaired.stats.repairs < full.stats.rounds
    assert abs(repaired.objective - full.objective) <= 0.02 * full.objective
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
    full_rounds = [p.stats.rounds - p.stats.repairs for p in (retried, once)]
    assert full_rounds[0] < full_rounds[1]
    assert abs(retried.objective - once.objective) <= 1e-4 * once.objective
    assert check_plan(retried, robot, planner.terrain, start=start).ok
    with pytest.raises(ValueError, match=r"repair_retries must be >= 0, found -1"):
        load_planner_config(overrides={"repair_retries": -1})
