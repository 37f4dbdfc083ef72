"""The planner as a policy: closed-loop success, plan-vs-simulation agreement, predict API."""

import dataclasses

import gymnasium as gym
import numpy as np
import pytest

import leg_env  # noqa: F401
from agents.suites import load_suite
from leg_env.episode import run_episode
from leg_env.robot import (
    com_offset,
    inverse_kinematics,
    knee_disc,
    load_robot,
    workspace_margin,
)
from planners import TouchdownState, check_plan
from planners.foot_target import compensated_foot_target
from planners.miqcp.groups.footholds import goal_footholds
from planners.policy import PlannerPolicy
from planners.policy_start import START_INSET, outruns_knee_clearance
from planners.rollout import plot_rollout, summary_lines


@pytest.mark.parametrize("terrain", ["paper-1", "paper-2"])
def test_planner_policy_reaches_goal_with_replanning(terrain, tmp_path):
    env = gym.make("LegJump-v3", terrain=terrain, record_trajectory=True)
    policy = PlannerPolicy(env, mode="replan")
    result = run_episode(env.unwrapped, policy)
    assert result.success, "\n".join(summary_lines(result))
    assert not result.no_plan and result.failure is None
    # the simulation lands where the plan said: median under 3 cm; the long jump off paper-2's
    # 37° stone loses ~3 % of its impulse and lands ~4-6 cm short
    assert np.median(result.landing_errors) < 0.03
    assert max(result.landing_errors) < 0.08
    if terrain == "paper-2":
        assert 1 in [j.segment for j in result.jumps], "paper-2 uses the sloped stone"
    png = plot_rollout(result, env.unwrapped.robot, tmp_path / "r.png", policy.executed)
    assert png.stat().st_size > 10_000


def test_step_down_landing_keeps_the_knee_off_the_edge():
    # mixed-030 steps down 0.1 m at x = 0.59; landing short of that edge put the knee on it
    terrain = load_suite("mixed").terrain(30)
    env = gym.make("LegJump-v3", terrain=terrain)
    result = run_episode(env.unwrapped, PlannerPolicy(env, mode="replan"))
    assert result.success, "\n".join(summary_lines(result))


def test_hop_onto_a_step_clears_its_wall():
    """steps-016's first flight lands on a 14 cm step past a lower one: the foot target, carried
    along the flight, meets the lower step's wall before any top. The swing is timed by the
    landing on the top (timed by the wall, the foot would hit it)."""
    terrain = load_suite("steps").terrain(16)
    env = gym.make("LegJump-v3", terrain=terrain)
    result = run_episode(env.unwrapped, PlannerPolicy(env, mode="replan"), seed=16)
    assert result.success, "\n".join(summary_lines(result))


def test_take_off_before_a_step_up_lifts_the_foot_clear_of_its_wall():
    """steps-014's second jump takes off before an 8.7 cm step up. The foothold keeps
    ``riser_margin`` from its wall and the foot lifts straight up in the world before it swings
    forward (lifted straight up from the base moving at 1.2 m/s, it hit the wall)."""
    terrain = load_suite("steps").terrain(14)
    env = gym.make("LegJump-v3", terrain=terrain)
    result = run_episode(env.unwrapped, PlannerPolicy(env, mode="replan"), seed=14)
    assert result.success, "\n".join(summary_lines(result))


def test_hop_onto_a_step_lands_where_planned():
    """steps-015: the plan's hop onto the 13 cm step comes down onto it (``landing_descent``):
    a plan landing while still rising makes the held foot land late and long."""
    terrain = load_suite("steps").terrain(15)
    env = gym.make("LegJump-v3", terrain=terrain)
    result = run_episode(env.unwrapped, PlannerPolicy(env, mode="replan"), seed=15)
    assert result.success, "\n".join(summary_lines(result))
    assert result.landing_errors and max(result.landing_errors) < 0.05


@pytest.mark.parametrize("suite, index", [("hard", 3), ("hard", 47), ("hard", 52), ("slopes", 38)])
def test_swing_timing_on_hard_terrain(suite, index):
    """hard-047 (a 15 cm platform 20 cm up) and hard-052 (a 32 cm step) are planned to land at
    the flight's apex. The take-off is 2 % slow in v_z and the held foot peaks 3 mm and 1 cm
    under the platform: it lands there, at the apex (it used to end in knee_contact and
    hit_wall). hard-003's foot rises through the slope it takes off from: not a landing.
    slopes-038's first hop skims over the corner where a slope down begins."""
    terrain = load_suite(suite).terrain(index)
    env = gym.make("LegJump-v3", terrain=terrain)
    result = run_episode(env.unwrapped, PlannerPolicy(env, mode="replan"), seed=index)
    assert result.success, "\n".join(summary_lines(result))
    assert result.landing_errors[0] < 0.015  # each lands its first jump where planned
    assert max(result.landing_errors) < 0.05  # slopes-038's second, down the slope: 4.5 cm


def test_replan_after_a_landing_skips_the_diagnosis():
    """mixed-029: the first plan explains itself, the replan after the first landing (1.4 cm
    off) does not ask why there is no plan and finds one at the count of jumps left. (Before the
    swing damped relative to its set-point that landing was 4 cm off, no count of jumps had a
    plan from it, and the policy checked the take-off and played on its last plan.)"""
    terrain = load_suite("mixed").terrain(29)
    env = gym.make("LegJump-v3", terrain=terrain)
    policy = PlannerPolicy(env, mode="replan")
    env.reset(seed=29)
    planner = policy.planner()  # the terrain's planner, kept across the rollout's reset
    calls = []
    plan = planner.plan

    def spy(start=None, n_jumps=None, explain=True):
        result = plan(start, n_jumps, explain)
        calls.append((n_jumps, explain, result.feasible))
        return result

    takes_off = planner.takes_off

    def spy_takes_off(start):
        result = takes_off(start)
        calls.append(("take-off", result))
        return result

    planner.plan, planner.takes_off = spy, spy_takes_off
    result = run_episode(env.unwrapped, policy, seed=29)
    assert result.success, "\n".join(summary_lines(result))
    # only the first plan's message is ever read: replans skip the diagnosis
    assert calls == [(None, True, True), (1, False, True)]
    assert result.landing_errors[0] < 0.02


def test_goal_margin_shrinks_the_part_of_the_goal_open_to_a_foothold():
    """easy-009's goal segment follows a step down: step_margin leaves only its last 2.7 cm
    to a foothold. The policy's goal margin shrinks that part (a quarter of it), so the first
    plan exists and ends inside it; the margin off the whole goal left no plan."""
    terrain = load_suite("easy").terrain(9)
    env = gym.make("LegJump-v3", terrain=terrain)
    env.reset(seed=9)
    policy = PlannerPolicy(env, mode="replan")
    planner = policy.planner()
    lo, hi = goal_footholds(terrain, policy.config)
    assert hi - lo == pytest.approx(0.027, abs=1e-3)
    aim = planner.terrain.goal
    assert aim == pytest.approx((lo + (hi - lo) / 4, hi - (hi - lo) / 4))
    plan = planner.plan(policy.planning_start(policy.touchdown_state()))
    assert plan.feasible, plan.message
    assert aim[0] - 1e-9 <= plan.final["foothold"][0] <= aim[1] + 1e-9


def test_goal_closed_to_footholds_gives_no_plan():
    """A goal lying within step_margin past a step down has no part open to a foothold: the
    policy falls back to the whole goal (less a quarter of it each side) and reports no plan
    (the margin must not build an empty goal interval, which the Terrain refuses)."""
    from leg_env.terrain import Segment, Terrain

    closed = Terrain(
        "closed", (Segment(-0.5, 0.0, 0.3, 0.0), Segment(0.3, -0.05, 1.2, -0.05)), (0.35, 0.45), 0.0
    )
    env = gym.make("LegJump-v3", terrain=closed)
    policy = PlannerPolicy(env, mode="replan")
    result = run_episode(env.unwrapped, policy)
    lo, hi = goal_footholds(closed, policy.config)
    assert lo > hi and policy.planner().terrain.goal == pytest.approx((0.375, 0.425))
    assert result.no_plan and not result.success


def test_predict_follows_sb3_convention_and_records_decision_time():
    env = gym.make("LegJump-v3", terrain="flat")
    obs, _ = env.reset(seed=0)
    policy = PlannerPolicy(env, mode="open_loop")
    action, state = policy.predict(obs, None, np.array([True]), deterministic=True)
    assert state is None
    assert action.dtype == np.float32 and action.shape == (10,)
    assert env.action_space.contains(action)
    assert len(policy.decision_times_s) == 1 and policy.decision_times_s[0] > 0
    assert policy.initial_plan is not None and policy.initial_plan.feasible


def test_no_plan_on_unreachable_goal():
    from leg_env.terrain import Segment, Terrain

    far = Terrain(
        "far", (Segment(-0.5, 0.0, 0.3, 0.0), Segment(2.5, 0.0, 3.5, 0.0)), (2.8, 3.2), 0.0
    )
    env = gym.make("LegJump-v3", terrain=far)
    obs, _ = env.reset(seed=0)
    policy = PlannerPolicy(env, max_jumps=2)
    action, _ = policy.predict(obs)
    assert policy.no_plan
    assert env.action_space.contains(action)


def test_bad_mode_and_env():
    with pytest.raises(ValueError, match=r"mode: expected one of \['replan', 'open_loop'\]"):
        PlannerPolicy(gym.make("LegJump-v3"), mode="greedy")
    with pytest.raises(TypeError, match="needs a LegJump-v3 env"):
        PlannerPolicy(gym.make("CartPole-v1"))


def test_leg_mass_compensation_puts_foot_on_target():
    robot = load_robot()
    com = np.array([0.3, 0.25])
    foothold = np.array([0.45, 0.0])
    f = compensated_foot_target(robot, com, foothold, iterations=5)
    q = inverse_kinematics(robot, f)
    base = com - com_offset(robot, q)
    np.testing.assert_allclose(base + f, foothold, atol=1e-5)


def test_touchdown_just_outside_the_workspace_is_moved_in_to_replan():
    # steps-049's first touchdown in closed loop: the CoM 3.7 mm into the knee clearance (3b),
    # which the planner keeps free; planned from as it is, there is no plan
    env = gym.make("LegJump-v3", terrain=load_suite("steps").terrain(49))
    env.reset(seed=0)
    policy = PlannerPolicy(env)
    base = env.unwrapped
    foot = (0.32083, base.terrain.segments[1].height_at(0.32083))
    start = TouchdownState(foot, 1, (0.24337, 0.35041), (1.136, -0.473))
    slope = base.terrain.slope_angle(1)
    depth = -workspace_margin(base.robot, np.subtract(start.com, start.foothold), slope)
    assert 0.003 < depth < 0.004
    assert "outside the workspace" in policy.planner().plan(start).message
    moved = policy.planning_start(start)
    p = np.subtract(moved.com, moved.foothold)
    assert workspace_margin(base.robot, p, slope) == pytest.approx(START_INSET, abs=1e-9)
    assert np.linalg.norm(np.subtract(moved.com, start.com)) == pytest.approx(depth + START_INSET)
    assert moved.com_vel == start.com_vel and moved.foothold == start.foothold
    plan = policy.planner().plan(moved)
    assert plan.feasible and check_plan(plan, base.robot, policy.planner().terrain, start=moved).ok
    far = dataclasses.replace(start, com=(start.com[0], start.com[1] - 0.02))  # 2 cm: as it is
    assert policy.planning_start(far) is far
    inside = dataclasses.replace(start, com=(start.com[0], start.com[1] + 0.02))
    assert policy.planning_start(inside) is inside


def test_a_touchdown_farther_off_than_the_stale_jump_s_start_is_moved_in_to_replan():
    """long-009's fourth touchdown: the CoM 2.02 cm past Ω's reach, beyond
    ``start_into_workspace``, while the plan's next jump was made for a touchdown 2 cm and
    0.45 m/s away. Moved onto Ω the start is nearer the robot's state than the stale jump's,
    so the policy replans from it; with the stale start as near as the move, it stays as it
    is (and the policy plays on)."""
    env = gym.make("LegJump-v3", terrain="flat")
    env.reset(seed=0)
    policy = PlannerPolicy(env)
    base = env.unwrapped
    x = 0.6
    p = np.array([-0.2366, 0.2977])  # |p| = 0.380 m: r_max is 0.36 m
    start = TouchdownState((x, 0.0), 0, (x + p[0], p[1]), (2.14, -0.86))
    depth = -workspace_margin(base.robot, p, 0.0)
    assert policy.policy_config.start_into_workspace < depth < 0.021
    assert policy.planning_start(start) is start  # no plan in play: the configured allowance
    plan = policy.planner().plan(
        TouchdownState((0.0, 0.0), 0, (-0.02, 0.25), (0.0, 0.0)), 2, explain=False
    )
    assert plan.feasible
    stale = dataclasses.replace(
        plan.jumps[1],
        com_touchdown=(start.com[0] + 0.02, start.com[1]),
        vel_touchdown=(2.39, -1.24),
    )
    policy.plan, policy._step_in_plan = dataclasses.replace(plan, jumps=(plan.jumps[0], stale)), 1
    moved = policy.planning_start(start)
    assert workspace_margin(base.robot, np.subtract(moved.com, moved.foothold), 0.0) >= 0
    assert np.linalg.norm(np.subtract(moved.com, start.com)) < 0.021
    assert moved.com_vel == start.com_vel
    near = dataclasses.replace(stale, com_touchdown=start.com, vel_touchdown=start.com_vel)
    policy.plan = dataclasses.replace(plan, jumps=(plan.jumps[0], near))
    assert policy.planning_start(start) is start


def test_a_landing_without_a_plan_is_rescued_within_the_knee_s_own_limit():
    """The touchdown the receding horizon's plans favour on long courses (the CoM 0.234 m
    behind the foot, on the edge of Ω's knee disc, coming down at 1 m/s), met a few mm off:
    from there Ω with the robot's knee clearance has no plan, and the recovery hop folded the
    leg onto the knee (long-039 with the swing's retraction). The rescue planner, whose knee
    disc is the thigh alone, has one; the policy plays its first jump. Off, the policy hops."""
    env = gym.make("LegJump-v3", terrain="flat")
    base = env.unwrapped
    obs, _ = env.reset(seed=0)
    forward = np.array([4.0] * 4 + [20.0] * 4 + [0.08, -0.27], np.float32)
    obs, _, terminated, _, _ = env.step(forward)
    assert not terminated
    x = base.foothold[0]
    start = TouchdownState((x, 0.0), 0, (x - 0.234, 0.237), (1.16, -1.0))
    policy = PlannerPolicy(env)
    policy.touchdown_state = lambda: start
    assert not policy.planner().plan(start, explain=False).feasible
    assert policy.horizon().plan(start) is None
    action, _ = policy.predict(obs)
    assert policy.rescues == 1 and not policy.no_plan
    plan = policy.plans[-1]
    knee = policy.policy_config.rescue_knee_clearance
    rescue_robot = dataclasses.replace(
        base.robot, workspace=dataclasses.replace(base.robot.workspace, knee_clearance=knee)
    )
    planned = policy.planning_start(start)  # moved into Ω: it lay 0.6 mm outside
    assert check_plan(plan, rescue_robot, base.terrain, start=planned).ok
    own = check_plan(plan, base.robot, base.terrain, start=planned)
    assert not own.ok and any("Ω" in v or "workspace" in v for v in own.violations), own
    assert not np.allclose(action, policy.recovery_action())

    # off, or no wider than the robot's own Ω (nothing new to plan): the hop
    for knee_off in (None, base.robot.workspace.knee_clearance):
        config = dataclasses.replace(policy.policy_config, rescue_knee_clearance=knee_off)
        off = PlannerPolicy(env, policy_config=config)
        off.touchdown_state = lambda: start
        action, _ = off.predict(obs)
        assert off.rescues == 0
        np.testing.assert_array_equal(action, off.recovery_action())


@pytest.mark.slow
def test_a_long_course_lands_on_the_knee_disc_s_edge_and_is_rescued():
    """long-039's third landing (a swept touchdown 7 mm ahead of its plan, the CoM on the edge
    of Ω's knee disc coming down at 1 m/s) has no plan within the knee's margin; before the
    rescue the recovery hop folded the leg onto the knee there. Closed loop it is rescued and
    the course is cleared."""
    suite = load_suite("long")
    env = gym.make("LegJump-v3", terrain=suite.terrain(39), max_jumps=suite.max_jumps)
    policy = PlannerPolicy(env)
    result = run_episode(env.unwrapped, policy, seed=39)
    assert result.success, "\n".join(summary_lines(result))
    assert policy.rescues >= 1


def test_recovery_hop_brakes_a_landing_to_a_hop_in_place():
    """Without a plan the policy hops in place: from a landing coming down at ~1 m/s and
    moving forward, the stance's impulse brakes the CoM to ``recovery_hop_speed`` straight up,
    and the robot lands again next to its foothold (a GRF of the weight alone let such a
    descent fold the leg onto the ground: long-035)."""
    env = gym.make("LegJump-v3", terrain="flat")
    base = env.unwrapped
    policy = PlannerPolicy(env)
    env.reset(seed=0)
    forward = np.array([4.0] * 4 + [20.0] * 4 + [0.08, -0.27], np.float32)
    _, _, terminated, _, info = env.step(forward)
    assert not terminated
    vx, vz = policy.touchdown_state().com_vel
    assert vx > 0.3 and vz < -0.5  # a real landing: forward and down
    foothold = base.foothold[0]
    _, _, terminated, _, info = env.step(policy.recovery_action())
    assert not terminated, info
    assert abs(base.foothold[0] - foothold) < 0.02  # m: in place
    # braked to rest horizontally; it comes down from a hop of millimetres onto the leg held
    # at the middle of the action's height range, slower than it landed
    vx2, vz2 = policy.touchdown_state().com_vel
    assert abs(vx2) < 0.1 and -0.9 < vz2 < 0.0 and abs(vz2) < abs(vz)


def test_a_start_moving_into_the_knee_disc_faster_than_a_stance_stops_it_has_no_plan(
    robot, flat, make_planner
):
    """long-002's seventh touchdown (relative to its foothold): moved onto Ω, 0.08 mm out of
    the knee disc, moving into it at 0.14 m/s, which takes 131 m/s² to stop there, against
    50 m/s² from the largest GRF the torques allow. The planner has no plan from it; the
    rescue planner's narrower disc (no clearance) leaves room and has one. Farther from the
    disc, or moving out of it, the same start is not flagged."""
    start = TouchdownState((0.0, 0.0), 0, (-0.0678, 0.2004), (1.708, -1.297))
    assert 0 < workspace_margin(robot, np.subtract(start.com, start.foothold), 0.0) < 1e-4
    assert outruns_knee_clearance(robot, 0.0, start)
    assert not make_planner(flat).plan(start).feasible
    rescue = dataclasses.replace(robot.workspace, knee_clearance=0.0)
    assert (
        make_planner(flat, robot_=dataclasses.replace(robot, workspace=rescue)).plan(start).feasible
    )
    centre, _ = knee_disc(robot, 0.0)
    away = np.subtract(start.com, centre) / np.linalg.norm(np.subtract(start.com, centre))
    farther = dataclasses.replace(start, com=tuple(np.add(start.com, 0.005 * away)))  # 5 mm
    assert not outruns_knee_clearance(robot, 0.0, farther)
    leaving = dataclasses.replace(start, com_vel=(-1.708, 1.297))
    assert not outruns_knee_clearance(robot, 0.0, leaving)
