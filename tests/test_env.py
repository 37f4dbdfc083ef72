import gymnasium as gym
import numpy as np
import pytest
from gymnasium.utils.env_checker import check_env
from stable_baselines3.common.env_checker import check_env as sb3_check_env

import leg_env
from leg_env.backend import IOBackend
from leg_env.config import ConfigError
from leg_env.env import LegJumpEnv
from leg_env.wrappers import normalize_action

HOP = np.array([4, 4, 4, 4, 20, 20, 20, 20, 0.08, -0.27], dtype=np.float32)


def test_registered_and_makes_with_terrain_path():
    path = leg_env.config.config_dir() / "terrains" / "gap.yaml"
    env = gym.make(leg_env.ENV_ID, terrain=str(path))
    obs, info = env.reset(seed=0)
    assert info["terrain"] == "gap"
    assert env.observation_space.contains(obs)
    assert env.action_space.shape == (10,)


def test_gymnasium_check_env():
    check_env(gym.make("LegJump-v3").unwrapped, skip_render_check=True)


def test_sb3_check_env_on_normalised_actions():
    env = normalize_action(gym.make("LegJump-v3"))
    assert np.all(env.action_space.low == -1) and np.all(env.action_space.high == 1)
    sb3_check_env(env, warn=True)


def test_normalised_action_maps_onto_bounds():
    env = normalize_action(gym.make("LegJump-v3", terrain="flat"))
    base = env.unwrapped
    assert np.allclose(env.action(np.ones(10, np.float32)), base.action_space.high)
    assert np.allclose(env.action(-np.ones(10, np.float32)), base.action_space.low)


def test_reward_is_sum_of_terms():
    env = gym.make("LegJump-v3", terrain="flat")
    env.reset(seed=0)
    for _ in range(3):
        _, reward, terminated, truncated, info = env.step(HOP)
        terms = [v for k, v in info.items() if k.startswith("reward_")]
        assert len(terms) == 4
        assert reward == pytest.approx(sum(terms))
        if terminated or truncated:
            break


def test_info_keys_and_progress():
    env = gym.make("LegJump-v3", terrain="flat")
    env.reset(seed=0)
    _, _reward, terminated, _, info = env.step(HOP)
    for key in (
        "is_success",
        "failure",
        "foothold",
        "segment",
        "com",
        "com_vel",
        "flight_time",
        "max_torque_ratio",
        "clamped_fraction",
    ):
        assert key in info
    assert info["failure"] is None and not terminated
    assert info["foothold"][0] > 0.15 and info["segment"] == 0
    assert info["reward_progress"] == pytest.approx(10.0 * info["foothold"][0])
    assert 0.15 < info["flight_time"] < 0.4


def test_same_seed_same_terrain_and_trajectory_bit_for_bit():
    def run(seed):
        env = gym.make("LegJump-v3", record_trajectory=True)
        obs, _ = env.reset(seed=seed)
        out = [obs]
        infos = []
        for _ in range(2):
            obs, _r, te, tr, info = env.step(HOP)
            out.append(obs)
            infos.append(info)
            if te or tr:
                break
        return env.unwrapped.terrain, out, infos

    t1, o1, i1 = run(11)
    t2, o2, i2 = run(11)
    assert t1 == t2
    for a, b in zip(o1, o2):
        assert np.array_equal(a, b)
    for a, b in zip(i1, i2):
        ta, tb = a.pop("trajectory"), b.pop("trajectory")
        assert a == b
        for field in ("t", "base", "base_vel", "q", "tau", "grf", "phase"):
            assert np.array_equal(getattr(ta, field), getattr(tb, field))
    t3, _, _ = run(12)
    assert t3 != t1


def test_reset_options_terrain_and_rebuild():
    env = gym.make("LegJump-v3", terrain="flat")
    env.reset(seed=0)
    _, info = env.reset(options={"terrain": "paper-2"})
    assert info["terrain"] == "paper-2"
    assert env.unwrapped.io.model.ngeom > 0
    with pytest.raises(ValueError, match=r"unknown key\(s\) \['map'\]"):
        env.reset(options={"map": "x"})


@pytest.mark.parametrize(
    ("action", "message"),
    [
        (np.zeros(9, np.float32), r"expected shape \(10,\), found \(9,\)"),
        (np.zeros((2, 10), np.float32), r"expected shape \(10,\), found \(2, 10\)"),
        (np.array([np.nan] + [0] * 9, np.float32), r"action\[0\] \(grf_x\[1\]\) is not finite"),
        (
            np.array([0] * 4 + [-1] + [0] * 3 + [0, -0.3], np.float32),
            r"action\[4\] \(grf_z\[1\]\) = -1\.0 outside \[0\.0, 80\.0\]",
        ),
        (np.array([0] * 8 + [0.0, 0.5], np.float32), r"action\[9\] \(foot_target\[z\]\)"),
    ],
)
def test_bad_actions_raise(action, message):
    env = gym.make("LegJump-v3", terrain="flat")
    env.reset(seed=0)
    with pytest.raises(ValueError, match=message):
        env.step(action)


def test_step_after_end_raises():
    env = LegJumpEnv(terrain="gap")
    env.reset(seed=0)
    _, _, terminated, _, info = env.step(np.array([8] * 4 + [20] * 4 + [0.1, -0.27], np.float32))
    assert terminated and info["failure"] == "fell_in_gap"
    assert info["reward_failure"] == -10.0
    with pytest.raises(RuntimeError, match=r"call reset\(\)"):
        env.step(HOP)


def test_unknown_terrain_and_override_errors():
    with pytest.raises(ConfigError, match=r"unknown terrain 'nowhere'"):
        gym.make("LegJump-v3", terrain="nowhere")
    with pytest.raises(ConfigError, match=r"unknown key\(s\) \['gravity'\]"):
        gym.make("LegJump-v3", gravity=3.0)
    with pytest.raises(ConfigError, match=r"difficulty must be in \[0, 1\], found 3"):
        gym.make("LegJump-v3", difficulty=3.0)


def test_stance_shorter_than_ten_ticks_is_refused_at_construction(tmp_path):
    text = (leg_env.config.config_dir() / "robot" / "leg.yaml").read_text()
    robot = tmp_path / "robot.yaml"
    robot.write_text(text.replace("stance_time: 0.15", "stance_time: 0.0005"))
    with pytest.raises(ValueError, match=r"stance_time: 0.0005 s is 0.5 ticks of timestep 0.001"):
        LegJumpEnv(terrain="flat", robot=robot)
    robot.write_text(text.replace("stance_time: 0.15", "stance_time: 0.05"))
    with pytest.raises(ValueError, match=r"is 5 ticks of timestep 0.01 s; a stance needs at least"):
        LegJumpEnv(terrain="flat", timestep=0.01, robot=robot)


def test_overrides_reach_config():
    env = LegJumpEnv(terrain="flat", max_jumps=1, reward={"failure": -3.0})
    assert env.config.max_jumps == 1 and env.config.reward.failure == -3.0
    env.reset(seed=0)
    _, _, terminated, truncated, _ = env.step(HOP)
    assert truncated and not terminated


def test_rgb_render_shows_leg_on_terrain():
    env = gym.make(
        "LegJump-v3", terrain="paper-2", render_mode="rgb_array", render_width=160, render_height=96
    )
    env.reset(seed=0)
    frame = env.render()
    assert frame.shape == (96, 160, 3) and frame.dtype == np.uint8
    assert frame.std() > 5  # not a blank image


def test_one_long_jump_reaches_flat_goal_and_settles():
    env = LegJumpEnv(terrain="flat")
    env.reset(seed=0)
    action = np.array([12] * 4 + [24] * 4 + [0.12, -0.27], np.float32)
    _, _reward, terminated, _, info = env.step(action)
    assert terminated and info["is_success"] and info["failure"] is None
    assert 0.5 <= info["foothold"][0] <= 0.8
    assert info["reward_success"] == 10.0
    # it stands at the configured height over the foothold after the settle
    s = env.sensors
    assert s.z - info["foothold"][1] == pytest.approx(env.config.stand_height, abs=0.01)
    assert abs(s.vx) < 0.05 and abs(s.vz) < 0.05


def test_settle_failure_is_not_success():
    """Landing in the goal too fast to hold: the settle fails and it is no success."""
    env = LegJumpEnv(terrain="flat", controller={"stand_kp_z": 5.0, "stand_kd_z": 0.5})
    env.reset(seed=0)
    action = np.array([12] * 4 + [24] * 4 + [0.12, -0.27], np.float32)
    _, _, terminated, _, info = env.step(action)
    assert terminated and not info["is_success"]
    assert info["failure"] in {"fell", "base_contact", "knee_contact", "slip"}


def test_given_backend_runs_the_same_as_the_default():
    from leg_env.robot import load_robot
    from leg_env.sim import MujocoIO
    from leg_env.terrain import load_terrain

    robot, flat = load_robot(), load_terrain("flat")
    default = LegJumpEnv(terrain=flat)
    given = LegJumpEnv(terrain=flat, io=MujocoIO(robot, flat, default.config.timestep))
    for env in (default, given):
        env.reset(seed=0)
    _, r1, *_, i1 = default.step(HOP)
    _, r2, *_, i2 = given.step(HOP)
    assert r1 == r2 and i1 == i2
    with pytest.raises(ValueError, match=r"timestep 0.002 s differs from the config's 0.001 s"):
        LegJumpEnv(terrain=flat, io=MujocoIO(robot, flat, 0.002))


class _StoppingIO(IOBackend):
    """A MujocoIO that stops the robot after ``after`` ticks, as the rig's watchdog does."""

    def __init__(self, inner, after):
        self.inner, self.after, self.timestep = inner, after, inner.timestep
        self.ticks, self.closed = 0, False

    def reset(self, qpos):
        return self.inner.reset(qpos)

    def sense(self):
        return self.inner.sense()

    def actuate(self, th, tk):
        return self.inner.actuate(th, tk)

    def advance(self):
        from leg_env.backend import BackendStop

        self.ticks += 1
        if self.ticks > self.after:
            raise BackendStop("link_lost", "no reading for 20 ms")
        self.inner.advance()

    def step_info(self):
        return {"link_dropped": 0}

    def close(self):
        self.closed = True


def test_backend_stop_ends_the_episode_with_its_failure():
    from leg_env.robot import load_robot
    from leg_env.sim import MujocoIO
    from leg_env.terrain import load_terrain

    robot, flat = load_robot(), load_terrain("flat")
    io = _StoppingIO(MujocoIO(robot, flat, 0.001), after=300)
    env = LegJumpEnv(terrain=flat, io=io)
    env.reset(seed=0)
    _, reward, terminated, truncated, info = env.step(HOP)
    assert terminated and not truncated
    assert info["failure"] == "link_lost" and not info["is_success"]
    assert info["reward_failure"] == reward == -10.0
    assert info["link_dropped"] == 0
    with pytest.raises(RuntimeError, match="finished episode"):
        env.step(HOP)
    env.close()
    assert io.closed


def test_sim_robot_changes_the_simulated_robot_not_the_planners():
    from leg_env.robot import load_robot
    from planners.policy import PlannerPolicy

    nominal, heavy = load_robot(), load_robot("leg-mass-110")
    runs = {}
    for name, sim_robot in (("nominal", None), ("heavy", "leg-mass-110")):
        feedforward = {"stance_kp": 0.0, "stance_kd": 0.0}  # no feedback to make up for it
        env = LegJumpEnv(terrain="flat", sim_robot=sim_robot, controller=feedforward)
        env.reset(seed=0)
        mass = float(env.io.model.body_mass.sum())
        assert env.robot == nominal  # the controller's robot
        assert PlannerPolicy(env).planning_robot() == nominal  # the planner's
        action = np.array([0, 0, 0, 0, 20, 20, 20, 20, 0.0, -0.28])
        _, _, _, _, info = env.step(action)
        runs[name] = (mass, info["foothold"], env.sensors)
        env.close()
    assert runs["nominal"][0] == pytest.approx(nominal.mass, rel=1e-6)
    assert runs["heavy"][0] == pytest.approx(heavy.mass, rel=1e-6)
    # the same impulse lifts 10 % more mass: a shorter flight, landing sooner
    assert runs["heavy"][2].time < runs["nominal"][2].time - 0.01


def test_sim_robot_with_a_backend_is_refused():
    from leg_env.robot import load_robot
    from leg_env.sim import MujocoIO
    from leg_env.terrain import load_terrain

    io = MujocoIO(load_robot(), load_terrain("flat"), 0.001)
    with pytest.raises(ValueError, match="sim_robot: only for the built-in simulator"):
        LegJumpEnv(terrain="flat", io=io, sim_robot="leg-mass-110")


@pytest.mark.parametrize("how", ["deepcopy", "copy", "pickle"])
def test_copying_an_env_is_refused_rather_than_diverging(how):
    import copy
    import pickle

    env = gym.make("LegJump-v3", terrain="flat")
    env.reset(seed=0)
    copier = {"deepcopy": copy.deepcopy, "copy": copy.copy, "pickle": pickle.dumps}[how]
    target = env if how != "copy" else env.unwrapped  # a wrapper's shallow copy shares its env
    with pytest.raises(TypeError, match=r"LegJumpEnv cannot be copied or pickled.*same seed"):
        copier(target)
    env.close()
