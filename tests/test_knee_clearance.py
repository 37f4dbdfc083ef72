"""planners.miqcp.groups.knee_clearance: a flight past a step-down corner lets the leg extend
only where its trailing knee cannot reach the corner."""

import numpy as np
import pytest

from leg_env.env import LegJumpEnv
from leg_env.episode import run_episode
from leg_env.terrain import Terrain
from planners.miqcp.config import load_planner_config
from planners.miqcp.groups.knee_clearance import (
    extension_start,
    knee_violations,
    step_down_corners,
)
from planners.plan_check import check_plan
from planners.policy import PlannerPolicy


def _drop(depth: float = 0.3) -> Terrain:
    """A platform ending at x = 0.5 m, then ground ``depth`` (m) lower, the goal 0.25-0.65 m
    past the edge: the least-impulse jump lands just past the edge."""
    return Terrain.from_dict(
        {
            "name": "drop",
            "segments": [[[-0.4, 0.0], [0.5, 0.0]], [[0.5, -depth], [1.5, -depth]]],
            "goal": [0.75, 1.15],
            "start": 0.0,
        }
    )


def _without_group():
    cfg = load_planner_config()
    return load_planner_config(
        overrides={"groups": [g for g in cfg.groups if g != "knee_clearance"]}
    )


def test_step_down_corners_are_ends_before_lower_ground_or_a_gap():
    t = Terrain.from_dict(
        {
            "name": "corners",
            "segments": [
                [[-0.4, 0.0], [0.3, 0.0]],
                [[0.3, -0.2], [0.6, -0.2]],  # its start: a step down after segment 0
                [[0.6, -0.19], [0.9, -0.19]],  # 1 cm up: no corner at 0.6
                [[1.1, 0.3], [1.4, 0.3]],  # after a gap: a corner at 0.9
                [[1.4, 0.29], [1.8, 0.29]],  # 1 cm down, within STEP_HEIGHT: none
            ],
            "goal": [1.5, 1.7],
            "start": 0.0,
        }
    )
    assert step_down_corners(t) == [(0, 0.3, 0.0), (2, 0.9, -0.19)]


def test_the_extension_starts_at_the_latest_the_swing_allows():
    """max(s0 T, s1 T - t_min): half the flight for short flights, else 40 ms before 0.85 T."""
    cfg = load_planner_config()
    t = np.array([0.08, 0.2, 0.4])
    expected = np.maximum(0.5 * t, 0.85 * t - 0.04)
    np.testing.assert_allclose(extension_start(cfg, t), expected)
    assert extension_start(cfg, t)[0] == pytest.approx(0.04)  # 0.5 T: 0.85 T - 0.04 is less


def test_the_extension_times_are_the_controllers():
    """The planner's latest extension start is the env's swing's (leg_env.swing.plan_swing)."""
    from leg_env.env_config import load_env_config

    ctrl, cfg = load_env_config().controller, load_planner_config()
    assert cfg.swing_extension == pytest.approx(
        (ctrl.swing_end - ctrl.swing_extend, ctrl.swing_end)
    )
    assert cfg.min_extend_time == pytest.approx(ctrl.min_extend_time)


def _first_plan(terrain: Terrain, cfg):
    """The planner policy's first plan on ``terrain`` (fewest jumps, from the env's standing
    start) with planner config ``cfg``, and that start."""
    env = LegJumpEnv(terrain=terrain)
    env.reset(seed=0)
    policy = PlannerPolicy(env, config=cfg)
    start = policy.touchdown_state()
    return policy.planner().plan(start), start, env.robot


def test_a_jump_down_lands_where_the_knee_clears_the_edge():
    """From rest on the platform: without the group the optimum lands so close past the edge
    that the leg must extend while its knee is still over the platform; with it the plan keeps
    the rule, passes check_plan and costs no less."""
    terrain, cfg = _drop(), load_planner_config()
    without, _, robot = _first_plan(terrain, _without_group())
    assert without.feasible
    assert knee_violations(without, terrain, robot, cfg)  # the case binds
    plan, start, _ = _first_plan(terrain, cfg)
    assert plan.feasible and len(plan.jumps) == len(without.jumps)
    assert knee_violations(plan, terrain, robot, cfg) == []
    assert check_plan(plan, robot, terrain, start=start).ok
    assert plan.objective >= without.objective - 1e-6


def test_a_flight_that_does_not_pass_a_corner_adds_no_constraint():
    """Flat ground: no corner, the same optimum with and without the group."""
    terrain = Terrain.from_dict(
        {
            "name": "flat-1m",
            "segments": [[[-0.4, 0.0], [1.5, 0.0]]],
            "goal": [0.6, 1.0],
            "start": 0.0,
        }
    )
    with_, _, _ = _first_plan(terrain, load_planner_config())
    without, _, _ = _first_plan(terrain, _without_group())
    assert with_.feasible and without.feasible
    assert with_.objective == pytest.approx(without.objective, rel=1e-6)


@pytest.mark.parametrize(("groups", "failure"), [("without", "knee_contact"), ("with", None)])
def test_the_knee_clears_the_edge_in_closed_loop(groups, failure):
    """The planner policy on the drop: without the group the knee hits the platform's edge
    as the leg extends; with it the robot reaches the goal."""
    terrain = _drop()
    env = LegJumpEnv(terrain=terrain)
    cfg = _without_group() if groups == "without" else load_planner_config()
    policy = PlannerPolicy(env, config=cfg)
    episode = run_episode(env, policy, 0, terrain)
    assert episode.failure == failure


@pytest.mark.parametrize(
    ("override", "message"),
    [
        ({"knee_clearance": -0.01}, "knee_clearance must be >= 0 m, found -0.01"),
        ({"swing_extension": [0.9, 0.85]}, "swing_extension needs lower < upper"),
        ({"swing_extension": [0.5, 1.2]}, "swing_extension must be in (0, 1], found [0.5, 1.2]"),
        ({"min_extend_time": 0.0}, "min_extend_time must be > 0 s, found 0.0"),
    ],
)
def test_bad_knee_clearance_settings_name_the_field(override, message):
    with pytest.raises(ValueError) as err:
        load_planner_config(overrides=override)
    assert message in str(err.value)
