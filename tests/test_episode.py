"""The one episode runner (leg_env.episode) and what demo and evaluate make of its episodes."""

import dataclasses

import pytest

from agents.evaluate import EpisodeResult, episode_result
from agents.policies import RandomPolicy
from leg_env.env import LegJumpEnv
from leg_env.episode import Expert, Reseedable, run_episode
from leg_env.terrain import load_terrain
from planners import MiqcpPlanner, TouchdownState
from planners.policy import PlannerPolicy
from planners.rollout import summary_lines


def test_random_policy_episode_is_seeded_and_recorded():
    env = LegJumpEnv(terrain="flat")
    policy = RandomPolicy(env)
    assert isinstance(policy, Reseedable) and not isinstance(policy, Expert)
    first = run_episode(env, policy, seed=3)
    again = run_episode(env, policy, seed=3)  # reseeded: the same actions, the same episode
    assert [j.foothold for j in first.jumps] == [j.foothold for j in again.jumps]
    assert len(first.decision_times_s) == len(first.jumps) >= 1
    assert not first.no_plan and not first.landing_errors  # no expectation, no error
    assert all(j.planned_foothold is None for j in first.jumps)
    assert first.reward == pytest.approx(sum(j.reward for j in first.jumps))
    last = first.jumps[-1]
    assert first.failure == (None if first.success else last.failure or "out_of_jumps")
    assert [j.index for j in first.jumps] == list(range(1, len(first.jumps) + 1))


def test_planner_episode_measures_landing_errors_and_summarises_alike():
    env = LegJumpEnv(terrain="paper-1")
    policy = PlannerPolicy(env, mode="replan")
    assert isinstance(policy, Expert) and not isinstance(policy, Reseedable)
    episode = run_episode(env, policy, seed=0)
    assert episode.success and episode.failure is None
    assert len(episode.landing_errors) == len(episode.jumps)
    assert all(j.planned_foothold is not None for j in episode.jumps)
    result = episode_result(7, episode)
    recorded = {f.name: getattr(result, f.name) for f in dataclasses.fields(result)}
    assert list(recorded.values())[:11] == list(
        dataclasses.astuple(
            EpisodeResult(
                7,
                "paper-1",
                True,
                False,
                None,
                len(episode.jumps),
                episode.reward,
                max(j.max_torque_ratio for j in episode.jumps),
                max(j.clamped_fraction for j in episode.jumps),
                episode.landing_errors,
                list(episode.decision_times_s),
            )
        )[:11]
    )
    # every jump of a success touched down: one speed and one contact force per landing
    assert len(result.touchdown_speeds) == len(result.landing_peak_forces) == len(episode.jumps)
    lines = summary_lines(episode)
    assert lines[-1] == f"outcome: SUCCESS after {len(episode.jumps)} jump(s)"
    assert len(lines) == 3 + len(episode.jumps)


def test_no_plan_ends_the_episode_before_a_jump():
    from leg_env.terrain import Segment, Terrain

    # the goal lies within step_margin past a step down: no foothold in it, no plan
    closed = Terrain(
        "closed", (Segment(-0.5, 0.0, 0.3, 0.0), Segment(0.3, -0.05, 1.2, -0.05)), (0.35, 0.45), 0.0
    )
    env = LegJumpEnv(terrain=closed)
    episode = run_episode(env, PlannerPolicy(env, mode="replan"))
    assert episode.no_plan and episode.failure == "no_plan" and episode.jumps == ()
    assert len(episode.decision_times_s) == 1  # the decision that found no plan counts
    result = episode_result(0, episode)
    assert (result.jumps, result.reward, result.max_torque_ratio) == (0, 0.0, 0.0)
    assert result.decision_times_s == list(episode.decision_times_s)


def test_planner_starts_at_rest_at_the_envs_stand_height(robot):
    env = LegJumpEnv(terrain="flat", stand_height=0.27)
    env.reset(seed=0)
    planner = PlannerPolicy(env).planner()
    assert planner.stand_height == 0.27
    plan = planner.plan()
    assert plan.feasible, plan.message
    start = TouchdownState.at_rest(planner.terrain, 0.27)
    assert plan.jumps[0].com_touchdown == pytest.approx(start.com)


def test_planner_without_stand_height_needs_a_start(robot):
    flat = load_terrain("flat")
    planner = MiqcpPlanner(robot, flat)
    with pytest.raises(ValueError, match="start: None needs the planner's stand_height"):
        planner.plan(n_jumps=1)
    start = TouchdownState.at_rest(flat, 0.25)
    assert planner.plan(start, n_jumps=1).feasible
