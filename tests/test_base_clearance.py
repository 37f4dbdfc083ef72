"""planners.miqcp.groups.base_clearance: the base box passes a step-up corner only above it,
and the receding horizon's window shows the planner the riser past its landing."""

import dataclasses

import numpy as np
import pytest
from pinned import pinned_config

from agents.suites import load_suite
from leg_env.action import load_action_bounds
from leg_env.env import LegJumpEnv
from leg_env.episode import run_episode
from leg_env.terrain import Terrain, load_terrain
from planners.miqcp.builder import build_model
from planners.miqcp.config import load_planner_config
from planners.miqcp.groups.base_clearance import corner_violations, step_up_corners
from planners.miqcp.model import make_slope_groups
from planners.plan import TouchdownState
from planners.plan_check import check_plan
from planners.policy import PlannerPolicy
from planners.rollout import summary_lines


def _riser(height: float) -> Terrain:
    """Flat ground to x = 1 m, then a step ``height`` (m) up to the goal's platform."""
    return Terrain.from_dict(
        {
            "name": "riser",
            "segments": [[[-0.4, 0.0], [1.0, 0.0]], [[1.0, height], [1.8, height]]],
            "goal": [1.3, 1.7],
            "start": 0.0,
        }
    )


def test_step_up_corners_are_the_starts_of_higher_segments():
    t = Terrain.from_dict(
        {
            "name": "corners",
            "segments": [
                [[-0.4, 0.0], [0.3, 0.0]],
                [[0.3, 0.2], [0.6, 0.2]],  # step up: a corner
                [[0.6, 0.1], [0.9, 0.1]],  # step down: none
                [[1.1, 0.3], [1.4, 0.3]],  # far side of a gap, higher: a corner
                [[1.4, 0.3], [1.8, 0.5]],  # a ramp starting level: none
            ],
            "goal": [1.5, 1.7],
            "start": 0.0,
        }
    )
    assert [(b, x, z) for b, x, z in step_up_corners(t)] == [(1, 0.3, 0.2), (3, 1.1, 0.3)]


@pytest.mark.parametrize("height", [0.2, 0.25])
def test_a_landing_before_a_riser_plans_its_base_over_the_corner(robot, make_planner, height):
    """Landed 10 cm before a riser and moving toward it (a touchdown of a course): without the
    group the optimum pushes the base box into the riser's wall below its top; with it the
    base stays behind the corner until it is above it, at every moment of the model, and the
    plan still passes check_plan."""
    terrain = _riser(height)
    start = TouchdownState((0.9, 0.0), 0, (0.85, 0.22), (1.2, -0.6))
    cfg = load_planner_config()
    phases = np.linspace(0, 1, cfg.n_candidates(1))
    without = make_planner(terrain, pinned_config()).plan(start, 1)
    assert without.feasible
    assert corner_violations(without, terrain, robot, cfg, phases)  # the case binds
    plan = make_planner(terrain, cfg).plan(start, 1)
    assert plan.feasible
    assert corner_violations(plan, terrain, robot, cfg, phases) == []
    assert check_plan(plan, robot, terrain, start=start).ok
    assert plan.objective >= without.objective - 1e-6  # a constraint: never cheaper


def test_a_corner_behind_the_stance_adds_no_constraint(robot, make_planner):
    """From the platform's top (past the corner) the rows are switched off: the same optimum
    with and without the group."""
    terrain = _riser(0.2)
    start = TouchdownState((1.1, 0.2), 1, (1.08, 0.42), (0.3, -0.3))
    cfg = load_planner_config()
    with_ = make_planner(terrain, cfg).plan(start, 1)
    without = make_planner(terrain, pinned_config()).plan(start, 1)
    assert with_.feasible and without.feasible
    assert with_.objective == pytest.approx(without.objective, rel=1e-6)


def test_footholds_never_lie_past_the_goals_segment(robot):
    """Segments beyond the goal's are ground to fly over, not footholds: the model's
    candidate segments end at the goal's."""
    terrain = Terrain.from_dict(
        {
            "name": "beyond",
            "segments": [
                [[-0.4, 0.0], [0.5, 0.0]],
                [[0.7, 0.0], [1.2, 0.0]],
                [[1.4, 0.3], [2, 0.3]],
            ],
            "goal": [0.8, 1.1],
            "start": 0.0,
        }
    )
    cfg = load_planner_config()
    groups = make_slope_groups(robot, terrain, cfg)
    mdl = build_model(robot, terrain, cfg, load_action_bounds(), groups, 2, 0)
    assert list(mdl.segment_ids) == [0, 1]


@pytest.mark.parametrize(
    ("override", "message"),
    [
        ({"base_clearance": -0.01}, "base_clearance must be >= 0 m, found -0.01"),
        (
            {"base_clearance_fractions": [0.3, 0.2]},
            "base_clearance_fractions must be increasing, found [0.3, 0.2]",
        ),
        (
            {"base_clearance_fractions": [0.1, 1.0]},
            "base_clearance_fractions must be in (0, 1), found [0.1, 1.0]",
        ),
    ],
)
def test_bad_base_clearance_settings_name_the_field(override, message):
    with pytest.raises(ValueError) as err:
        load_planner_config(overrides=override)
    assert message in str(err.value)


def test_the_receding_window_holds_the_riser_past_its_landing():
    """A window toward a cell on the tread before a riser also holds the riser's segment (the
    robot's reach past the tread), so the tread's footholds keep ``riser_margin`` and the
    stance there clears the corner; nothing past the target opens a foothold."""
    from planners.course import Cell, Target

    terrain = Terrain.from_dict(
        {
            "name": "stairs",
            "segments": [
                [[-0.4, 0.0], [0.8, 0.0]],
                [[0.8, 0.2], [1.1, 0.2]],
                [[1.1, 0.4], [1.4, 0.4]],
                [[1.4, 0.6], [3.0, 0.6]],
            ],
            "goal": [2.5, 2.9],
            "start": 0.0,
        }
    )
    env = LegJumpEnv(terrain=terrain)
    env.reset(seed=0)
    policy = PlannerPolicy(env)
    planner, offset = policy.horizon().window_planner(0, Target(Cell(1, 0.9, 1.0), 1, 1))
    window = planner.problem.terrain
    assert offset == 0
    assert [s.x0 for s in window.segments] == [-0.4, 0.8, 1.1, 1.4]  # reach ahead: 2 risers
    assert window.goal == (0.9, 1.0) and window.goal_segment == 1
    env.close()


@pytest.mark.parametrize("height", [0.4, 0.46])
def test_the_tucked_foot_clears_a_ledge_the_base_clears(robot, make_planner, height):
    """Before a 40–46 cm ledge the base alone may pass its corner just above it while the foot,
    tucked under the hip, meets the wall: without the foot's fractions the optimum does so
    (the case binds), with them every moment of base and foot keeps the rule."""
    terrain = Terrain.from_dict(
        {
            "name": "ledge",
            "segments": [
                [[-0.4, 0.0], [0.75, 0.0]],
                [[0.75, height], [1.2, height]],
                [[1.45, height - 0.15], [2.2, height - 0.15]],
            ],
            "goal": [1.6, 2.0],
            "start": 0.39,
        }
    )
    cfg = load_planner_config()
    base_only = make_planner(terrain, dataclasses.replace(cfg, tucked_foot_fractions=())).plan()
    plan = make_planner(terrain, cfg).plan()
    assert base_only.feasible and plan.feasible
    phases = np.linspace(0, 1, cfg.n_candidates(len(base_only.jumps)))
    found = corner_violations(base_only, terrain, robot, cfg, phases)
    assert found and all("tucked foot" in line for line in found)
    phases = np.linspace(0, 1, cfg.n_candidates(len(plan.jumps)))
    assert corner_violations(plan, terrain, robot, cfg, phases) == []
    assert plan.objective >= base_only.objective - 1e-6


def test_the_tucked_foot_depth_is_the_controllers_tuck_and_the_foots_radius(robot):
    """The planner's tucked foot is where the env's swing puts it (leg_env.swing): its
    ``swing_tuck_depth`` under the hip, to the foot's bottom, over the tucked part of the
    flight."""
    from leg_env.env_config import load_env_config

    ctrl, cfg = load_env_config().controller, load_planner_config()
    assert cfg.tucked_foot_depth == pytest.approx(ctrl.swing_tuck_depth + robot.foot_radius)
    assert cfg.tucked_foot_fractions[0] == pytest.approx(ctrl.swing_retract)
    assert cfg.tucked_foot_fractions[-1] == pytest.approx(ctrl.swing_end - ctrl.swing_extend)


@pytest.mark.parametrize(
    "where",
    [
        "stairs-narrow",  # the base box on a 0.2 m tread's riser in the stance
        ("wild", 8, 8),  # the tucked foot against a 46 cm ledge's wall, the base above its corner
        ("wild", 22, 20),  # the base box met a riser's corner
    ],
)
def test_courses_the_base_and_foot_once_hit_now_succeed_in_closed_loop(where):
    """Closed loop, planner policy (replanning): terrains where the base box or the tucked foot
    met a step's corner before the base clearance (each failed so at 70315c1). A course is a
    suite's generator draw (which stays the same when the suite is rebuilt) and the episode's
    seed."""
    if isinstance(where, str):
        terrain, seed = load_terrain(where), 0
    else:
        name, draw, seed = where
        terrain = load_suite(name).draw(draw)
    env = LegJumpEnv(terrain=terrain)
    result = run_episode(env, PlannerPolicy(env, mode="replan"), seed=seed)
    env.close()
    assert result.success, "\n".join(summary_lines(result))
