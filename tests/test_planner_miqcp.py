import dataclasses

import numpy as np
import pytest

from leg_env.config import ConfigError
from leg_env.terrain import load_terrain
from planners import MiqcpPlanner, TouchdownState, check_plan, load_planner_config


@pytest.fixture(scope="module")
def paper2(robot):
    terrain = load_terrain("paper-2")
    planner = MiqcpPlanner(robot, terrain)
    return planner, planner.plan()


def test_paper2_uses_sloped_stone_and_passes_check(robot, paper2):
    planner, plan = paper2
    assert plan.status == "optimal"
    assert plan.final["segment"] == 2
    chk = check_plan(plan, robot, planner.terrain)
    assert chk.ok, chk.violations
    assert chk.worst_torque_ratio <= 1.0


@pytest.mark.xfail(reason="with mccormick_t=16 the optimum hops on the ground first", strict=False)
def test_paper2_uses_the_stone(paper2):
    assert [j.segment for j in paper2[1].jumps] == [0, 1]


def test_replan_from_moving_state_reuses_model(robot, paper2):
    planner, plan = paper2
    j = plan.jumps[1]
    start = TouchdownState(j.foothold, j.segment, j.com_touchdown, j.vel_touchdown)
    again = planner.plan(start, n_jumps=1)
    assert again.feasible and again.build_time_s < 0.05
    assert check_plan(again, robot, planner.terrain, start=start).ok


def test_paper1_solves(robot):
    terrain = load_terrain("paper-1")
    plan = MiqcpPlanner(robot, terrain).plan(n_jumps=2)
    assert plan.status == "optimal"
    assert check_plan(plan, robot, terrain).ok
    assert terrain.in_goal(plan.final["foothold"][0])


def test_out_of_reach_goal_is_infeasible(robot):
    terrain = dataclasses.replace(load_terrain("flat"), goal=(1.8, 1.95))
    plan = MiqcpPlanner(robot, terrain).plan(n_jumps=1)
    assert plan.status == "infeasible"
    assert "out of reach" in plan.message and not plan.jumps


@pytest.mark.xfail(reason="refinement loop does not yet converge at 4 N m", strict=False)
def test_torque_binding_plan_respects_true_limit(robot):
    weak = dataclasses.replace(
        robot, torque_limit=dataclasses.replace(robot.torque_limit, hip=4.0, knee=4.0)
    )
    terrain = load_terrain("paper-1")
    plan = MiqcpPlanner(weak, terrain).plan(n_jumps=2)
    assert plan.feasible, plan.message
    chk = check_plan(plan, weak, terrain)
    assert chk.ok, chk.violations
    assert chk.worst_torque_ratio > 0.8  # the limit binds


@pytest.mark.slow
def test_quadratic_model_on_scip(robot):
    terrain = load_terrain("paper-1")
    cfg = load_planner_config(overrides={"solver": "SCIP", "torque_model": "quadratic"})
    plan = MiqcpPlanner(robot, terrain, cfg).plan(n_jumps=2)
    assert plan.status == "optimal" and check_plan(plan, robot, terrain).ok


def test_config_errors_name_the_key():
    with pytest.raises(ConfigError, match="n_rr"):
        load_planner_config(overrides={"n_rr": 3})
    with pytest.raises(ConfigError, match="quadratic"):
        load_planner_config(overrides={"torque_model": "quadratic", "solver": "HIGHS"})
    assert load_planner_config(overrides={"flight_time": "[0.1, 0.5]"}).flight_time == (0.1, 0.5)
    assert np.isclose(load_planner_config().mip_gap, 1e-4)
