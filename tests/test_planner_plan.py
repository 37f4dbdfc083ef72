import dataclasses

import numpy as np
import pytest

from leg_env import bezier
from leg_env.env_config import load_env_config
from leg_env.terrain import load_terrain
from planners import MiqcpPlanner, Plan, check_plan

STAND_HEIGHT = load_env_config().stand_height
"""m: the env's standing height, the planner's at-rest start."""


@pytest.fixture(scope="module")
def plan_flat(robot):
    terrain = load_terrain("flat")
    return terrain, MiqcpPlanner(robot, terrain, stand_height=STAND_HEIGHT).plan(n_jumps=1)


def test_json_round_trip(plan_flat):
    _, plan = plan_flat
    text = plan.to_json()
    again = Plan.from_json(text)
    assert again == plan or again.to_json() == text
    assert again.to_json() == text
    keys = set(plan.to_dict())
    assert {"status", "solver", "solve_time_s", "build_time_s", "objective", "robot",
            "terrain", "jumps", "final"} <= keys  # fmt: skip


def test_actions_reproduce_takeoff(robot, plan_flat):
    _, plan = plan_flat
    for j, a in zip(plan.jumps, plan.actions()):
        acc = np.stack([a.grf_x_coeffs(), a.grf_z_coeffs(robot.weight)]) / robot.mass
        acc[1] -= 9.81
        vel = bezier.integrate(acc, j.stance_time, np.array(j.vel_touchdown))
        pos = bezier.integrate(vel, j.stance_time, np.array(j.com_touchdown))
        np.testing.assert_allclose(pos[:, -1], j.com_takeoff, atol=1e-9)
        np.testing.assert_allclose(vel[:, -1], j.vel_takeoff, atol=1e-9)
    nxt = plan.final["foothold"]
    np.testing.assert_allclose(
        plan.actions()[-1].foot_target, np.subtract(nxt, plan.jumps[-1].com_landing)
    )


def test_check_plan_reports_violations(robot, plan_flat):
    terrain, plan = plan_flat
    j = plan.jumps[0]
    strong = (*(v * 3 for v in j.grf_z[:5]), 0.0)
    bad = dataclasses.replace(plan, jumps=(dataclasses.replace(j, grf_z=strong),))
    chk = check_plan(bad, robot, terrain)
    assert not chk.ok
    assert any("take-off" in v for v in chk.violations)
    moved = dataclasses.replace(plan, final={"segment": 0, "foothold": [0.1, 0.0]})
    assert any("goal" in v for v in check_plan(moved, robot, terrain).violations)
