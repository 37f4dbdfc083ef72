"""What an episode costs (agents.evaluate), checked against physics, and the landing limits of
the robot YAML that the env reports and, switched on, enforces (``hard_landing``)."""

import dataclasses

import numpy as np
import pytest

from agents.evaluate import episode_result, positive_work, stance_impulse
from leg_env import bezier
from leg_env.action import JumpAction
from leg_env.env import LegJumpEnv
from leg_env.episode import run_episode
from leg_env.robot import GRAVITY, LandingLimits, load_robot
from planners.policy import PlannerPolicy

HOP = JumpAction((3.0, 3.0, 3.0, 3.0), (25.0, 25.0, 25.0, 25.0), (0.0, -0.27))
"""A short forward hop on flat ground (about 2 m/s at touchdown)."""


def hop_array() -> np.ndarray:
    return np.array([*HOP.grf_x, *HOP.grf_z, *HOP.foot_target])


def bezier_impulse(action: JumpAction, weight: float, duration: float) -> float:
    """∫‖F(t)‖ dt (N s) of the action's Bézier GRF, by the trapezoid rule on a fine grid."""
    t = np.linspace(0.0, duration, 20001)
    fx = bezier.evaluate(np.array(action.grf_x_coeffs()), t, duration)
    fz = bezier.evaluate(np.array(action.grf_z_coeffs(weight)), t, duration)
    return float(np.trapezoid(np.hypot(fx, fz), t))


@pytest.mark.parametrize("feedback", [False, True])
def test_a_stance_impulse_is_the_actions_bezier_impulse(feedback):
    gains = {} if feedback else {"controller": {"stance_kp": 0.0, "stance_kd": 0.0}}
    env = LegJumpEnv(terrain="flat", record_trajectory=True, **gains)
    env.reset(seed=0)
    _, _, _, _, info = env.step(hop_array())
    assert info["failure"] is None
    want = bezier_impulse(HOP, env.robot.weight, env.robot.stance_time)
    # the measured contact force, not the command: the leg's own inertia and the contact's
    # compliance take about 1 % of it
    assert stance_impulse(info["trajectory"]) == pytest.approx(want, rel=0.03)


def test_a_standing_robot_does_no_work_and_carries_its_weight():
    env = LegJumpEnv(terrain="flat", record_trajectory=True)
    env.reset(seed=0)
    cfg = env.config
    failure, _, trajectory, peak = env.controller.stand(
        env.io, env.foothold, cfg.stand_height, 1.0, record=True
    )
    assert failure is None
    # the reset's last settling: millijoules, against a hop's ~4 J
    assert positive_work(trajectory) == pytest.approx(0.0, abs=5e-3)
    weight = env.sim_robot.mass * GRAVITY  # the mass is all of it, links included
    assert peak == pytest.approx(weight, rel=0.02)  # the touch sensor reads the weight
    assert np.linalg.norm(trajectory.grf[-1]) == pytest.approx(weight, rel=0.02)


def test_a_hops_work_covers_its_kinetic_energy_and_its_costs_are_recorded():
    env = LegJumpEnv(terrain="flat", record_trajectory=True)
    env.reset(seed=0)
    _, _, _, _, info = env.step(hop_array())
    mass = env.sim_robot.mass
    kinetic = 0.5 * mass * info["touchdown_speed"] ** 2  # landing at take-off height
    assert positive_work(info["trajectory"]) > kinetic > 1.0

    class Hop:
        def predict(self, obs, state=None, episode_start=None, deterministic=True):
            return hop_array(), state

    env = LegJumpEnv(terrain="flat", record_trajectory=True, max_jumps=2)
    episode = run_episode(env, Hop())
    result = episode_result(0, episode, mass)
    # the second hop, from a 2 m/s touchdown, falls (base_contact): one landing
    assert result.jumps == 2 and result.failure is not None
    assert result.touchdown_speeds == [episode.jumps[0].touchdown_speed]
    # the landing's peak force is that of the contact it begins: the second stance's
    assert result.landing_peak_forces == [episode.jumps[1].stance_peak_force]
    assert result.landing_peak_forces[0] > env.sim_robot.mass * GRAVITY
    assert result.distance_m == pytest.approx(episode.jumps[-1].foothold[0] - env.terrain.start)
    assert result.cost_of_transport == pytest.approx(
        result.work_j / (mass * GRAVITY * result.distance_m)
    )
    assert result.sim_time_s == pytest.approx(episode.jumps[-1].touchdown_time - 0.2)


def test_the_env_reports_a_landing_past_the_limits_and_enforces_them_when_asked():
    robot = load_robot()
    assert robot.landing_limits == LandingLimits(touchdown_speed=2.0, peak_force=80.0)
    soft = dataclasses.replace(robot, landing_limits=LandingLimits(4.0, 1000.0))
    strict = dataclasses.replace(robot, landing_limits=LandingLimits(1.0, 1000.0))
    infos = {}
    for name, r, enforce in (
        ("soft", soft, False),
        ("strict", strict, False),
        ("enforced", strict, True),
    ):
        env = LegJumpEnv(terrain="flat", robot=r, enforce_landing_limits=enforce)
        env.reset(seed=0)
        _, _, terminated, _, info = env.step(hop_array())
        infos[name] = (terminated, info)
    speed = infos["soft"][1]["touchdown_speed"]
    assert 1.0 < speed < 4.0
    assert infos["soft"][1]["landing_violations"] == []
    assert infos["strict"][1]["landing_violations"] == ["touchdown_speed"]
    assert infos["strict"][1]["failure"] is None and not infos["strict"][0]
    terminated, info = infos["enforced"]
    assert terminated and info["failure"] == "hard_landing"
    assert info["touchdown_speed"] == speed  # the same physics, judged differently
    assert info["reward_failure"] < 0


def test_success_with_the_limits_is_the_enforced_envs_outcome():
    """One unenforced episode gives both outcomes: an enforced env runs the same physics and
    fails it at the first landing past a limit."""
    strict = dataclasses.replace(load_robot(), landing_limits=LandingLimits(1.0, 1000.0))
    outcomes = {}
    for enforce in (False, True):
        env = LegJumpEnv(terrain="paper-1", robot=strict, enforce_landing_limits=enforce)
        episode = run_episode(env, PlannerPolicy(env))
        outcomes[enforce] = episode_result(0, episode, env.sim_robot.mass)
    free, enforced = outcomes[False], outcomes[True]
    assert free.success and not free.success_enforced
    assert not enforced.success and enforced.failure == "hard_landing"
    first = next(i for i, v in enumerate(free.landing_violations) if v)
    assert enforced.jumps == first + 1
