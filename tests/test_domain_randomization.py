"""Domain randomization of the simulated robot and of sensing (leg_env.domain_randomization),
and the training options that use it and the wide terrain distribution."""

import numpy as np
import pytest
import yaml

from agents.curriculum import CourseMix, TrainingConfig, draw_terrain, load_training_config
from agents.train import TrainSettings, make_vec_env, train
from leg_env.config import ConfigError, from_dict, load_yaml
from leg_env.course_gen import COURSE_FEATURES
from leg_env.env import LegJumpEnv
from leg_env.robot import GRAVITY
from leg_env.terrain import FEATURES, generate_terrain

RANGES = {
    "mass_scale": [0.85, 1.15],
    "link_mass_scale": [0.7, 1.6],
    "friction_scale": [0.6, 1.1],
    "torque_scale": [0.8, 1.05],
}


def draws(env, seed, n):
    """The robot draws of ``n`` resets from ``seed``."""
    out = [env.reset(seed=seed)[1]["domain_randomization"]]
    out += [env.reset()[1]["domain_randomization"] for _ in range(n - 1)]
    return out


def fixed(**scales):
    """A randomization that always draws ``scales`` (one value each)."""
    return {k: [v, v] for k, v in scales.items()}


def test_draws_are_reproducible_per_seed_within_range_and_leave_the_terrains_alone():
    a, b = (LegJumpEnv(domain_randomization=RANGES) for _ in range(2))
    first = draws(a, 5, 6)
    assert draws(b, 5, 6) == first
    assert draws(b, 6, 6) != first
    for d in first:
        for key, (lo, hi) in RANGES.items():
            assert all(lo <= v <= hi for v in np.atleast_1d(d[key])), (key, d[key])
    assert len({d["mass_scale"] for d in first}) == 6
    assert first[0]["torque_scale"][0] != first[0]["torque_scale"][1]  # a draw per joint
    # the draws come from a child of the seed: the random terrains are the nominal env's
    nominal = LegJumpEnv()
    for i in range(4):
        a.reset(seed=9 if i == 0 else None)
        nominal.reset(seed=9 if i == 0 else None)
        assert a.terrain == nominal.terrain


def test_the_model_takes_each_draw_from_its_nominal_values():
    nominal = LegJumpEnv(terrain="flat")
    nominal.reset(seed=0)
    m0 = nominal.io.model
    env = LegJumpEnv(terrain="flat", domain_randomization=RANGES)
    for seed in (1, None, 1, None):  # one model for the fixed terrain: no draw compounds
        d = env.reset(seed=seed)[1]["domain_randomization"]
        m = env.io.model
        base, thigh, shank = (m.body(n).id for n in ("base", "thigh", "shank"))
        total = nominal.sim_robot.mass
        links = m0.body_mass[thigh] + m0.body_mass[shank]
        assert m.body_mass[base] == pytest.approx(d["mass_scale"] * total - links, rel=1e-12)
        for body, s in zip((thigh, shank), d["link_mass_scale"]):
            assert m.body_mass[body] == pytest.approx(s * m0.body_mass[body], rel=1e-12)
            np.testing.assert_allclose(m.body_inertia[body], s * m0.body_inertia[body], 1e-12)
        drawn_links = np.dot(d["link_mass_scale"], m0.body_mass[[thigh, shank]])
        assert m.body_subtreemass[base] == pytest.approx(
            d["mass_scale"] * total - links + drawn_links, rel=1e-12
        )  # mj_setConst brought the derived constants along
        np.testing.assert_allclose(
            m.geom_friction[:, 0], d["friction_scale"] * m0.geom_friction[:, 0], 1e-12
        )
        # the standing foot's contact: MuJoCo's coefficient is the larger geom's, scaled
        contact = env.io.data.contact[0].friction[0]
        assert contact == pytest.approx(
            d["friction_scale"] * nominal.io.data.contact[0].friction[0]
        )
        limits = np.array(d["torque_scale"]) * 10.0
        np.testing.assert_allclose(m.actuator_ctrlrange[:, 1], limits, 1e-12)
        np.testing.assert_allclose(env.io.actuate(50.0, -50.0), [limits[0], -limits[1]], 1e-12)
    # the controller keeps the robot it believes in (as with the model-error robots)
    assert env.controller.robot == nominal.robot


@pytest.mark.parametrize("scale", [0.85, 1.15])
def test_a_standing_robot_carries_its_drawn_weight(scale):
    forces = {}
    for s in (1.0, scale):
        env = LegJumpEnv(terrain="flat", domain_randomization=fixed(mass_scale=s))
        env.reset(seed=0)
        cfg = env.config
        failure, _, _, _ = env.controller.stand(env.io, env.foothold, cfg.stand_height, 1.0)
        assert failure is None
        forces[s] = env.io.ground_force()
    assert forces[1.0] == pytest.approx(env.sim_robot.mass * GRAVITY, rel=0.02)
    assert forces[scale] / forces[1.0] == pytest.approx(scale, rel=0.02)


@pytest.mark.parametrize(
    ("scales", "robot"),
    [
        ({"mass_scale": 1.1}, "leg-mass-110"),
        ({"link_mass_scale": 1.5}, "leg-heavy-leg"),
        ({"torque_scale": 0.9}, "leg-torque-90"),
    ],
)
def test_fixed_scales_build_the_model_error_robots(scales, robot):
    env = LegJumpEnv(terrain="flat", domain_randomization=fixed(**scales))
    env.reset(seed=0)
    error = LegJumpEnv(terrain="flat", sim_robot=robot)
    error.reset(seed=0)
    for name in ("body_mass", "body_inertia", "body_subtreemass", "actuator_ctrlrange"):
        np.testing.assert_allclose(getattr(env.io.model, name), getattr(error.io.model, name), 1e-9)


def rollout(env, seed=3, episodes=3):
    """Observations, rewards and failures of random-action episodes from ``seed``."""
    env.action_space.seed(seed)
    out = []
    for ep in range(episodes):
        obs, _ = env.reset(seed=seed + ep)
        out.append(obs)
        done = False
        while not done:
            obs, reward, terminated, truncated, info = env.step(env.action_space.sample())
            out += [obs, reward, info["failure"]]
            done = terminated or truncated
    return out


def same(a, b):
    return len(a) == len(b) and all(np.array_equal(x, y) for x, y in zip(a, b))


def test_no_randomization_is_the_nominal_env_bit_for_bit():
    nominal = rollout(LegJumpEnv())
    assert LegJumpEnv().config.domain_randomization is None  # the default
    info = LegJumpEnv().reset(seed=0)[1]
    assert "domain_randomization" not in info
    # unit scales and no sensing errors: the model set from its copies is the compiled one
    assert same(rollout(LegJumpEnv(domain_randomization={})), nominal)
    assert not same(rollout(LegJumpEnv(domain_randomization=fixed(mass_scale=1.05))), nominal)


def test_sensing_errors_follow_their_groups():
    noise = {"base_position": 0.01, "base_velocity": 0.1, "slope": 0.02, "terrain": 0.03}
    env = LegJumpEnv(terrain="paper-2", domain_randomization={"observation_bias": noise})
    nominal = LegJumpEnv(terrain="paper-2")
    obs, info = env.reset(seed=1)
    exact, _ = nominal.reset(seed=1)
    bias = np.array(info["domain_randomization"]["observation_bias"])
    k = env.config.n_obs_segments
    present = np.repeat(exact[9 : 9 + 5 * k : 5], 5)  # a segment slot's presence flag
    expect = bias.copy()
    expect[5 : 5 + 5 * k] *= present
    np.testing.assert_allclose(obs - exact, expect, atol=1e-6)
    assert present.min() == 0  # paper-2 leaves a slot empty: it stays zero
    assert np.all(bias[[9, 14, 19, 24, -1]] == 0)  # flags and the jump budget are exact
    assert np.all(bias[[0, 1, 2, 3, 4, 5, -2]] != 0)
    # fresh noise at every observation: its spread per group is the configured std
    env = LegJumpEnv(terrain="flat", domain_randomization={"observation_noise": noise})
    errors = []
    for _ in range(300):
        obs, _ = env.reset(seed=None if errors else 2)
        exact, _ = nominal.reset(seed=2, options={"terrain": "flat"})
        errors.append(obs - exact)
    std = np.std(errors, axis=0)
    assert std[0:2] == pytest.approx([0.01] * 2, rel=0.15)
    assert std[2:4] == pytest.approx([0.1] * 2, rel=0.15)
    assert std[4] == pytest.approx(0.02, rel=0.15)
    assert std[5:9] == pytest.approx([0.03] * 4, rel=0.15)
    assert np.all(std[10:-4] == 0) and std[-1] == 0  # flat: one segment; the budget exact


@pytest.mark.parametrize(
    ("block", "message"),
    [
        ({"mass_scale": [1.2, 0.9]}, r"mass_scale: expected \[low, high\] with 0 < low <= high, "
         r"found \[1.2, 0.9\]"),
        ({"friction_scale": [-0.5, 1.0]}, r"friction_scale: .* found \[-0.5, 1.0\]"),
        ({"torque_scale": [float("nan"), 1.0]}, r"torque_scale\[0\]: must be finite, found nan"),
        ({"link_mass_scale": [1.0]}, r"link_mass_scale: expected 2 entries, found 1"),
        ({"observation_noise": {"slope": -0.1}}, r"slope: expected a standard deviation >= 0, "
         r"found -0.1"),
        ({"mass_scale": [0.05, 1.0]}, r"domain_randomization.mass_scale: low 0.05 leaves the "
         r"base -0.0095 kg"),
        ({"mass_scle": [1.0, 1.0]}, r"unknown key\(s\) \['mass_scle'\]"),
    ],
)  # fmt: skip
def test_a_bad_block_is_one_line_naming_field_and_value(block, message):
    with pytest.raises(ValueError, match=message) as exc:  # ConfigError where from a file
        LegJumpEnv(domain_randomization=block)
    assert "\n" not in str(exc.value)
    training = {**load_yaml("configs/agents/training.yaml"), "domain_randomization": block}
    with pytest.raises(ConfigError, match=message):
        from_dict(TrainingConfig, training, "training.yaml")


def test_randomization_needs_the_built_in_simulator():
    from leg_env.sim import MujocoIO
    from leg_env.terrain import load_terrain

    env = LegJumpEnv()
    io = MujocoIO(env.robot, load_terrain("flat"), env.config.timestep)
    with pytest.raises(ValueError, match="domain_randomization: only for the built-in simulator"):
        LegJumpEnv(io=io, domain_randomization=RANGES)


def test_course_mix_draws_courses_of_its_lengths_and_nothing_else_changes():
    rng = np.random.default_rng
    mix = CourseMix(1.0, COURSE_FEATURES, (3.0, 4.0))
    for i in range(5):
        t = draw_terrain(rng(i), 0.5, FEATURES, mix)
        # the goal lies past the drawn length, by at most a feature, a platform and the goal's
        assert t.name.startswith("course-") and 3.0 < t.goal[0] - t.start < 4.0 + 2.5
    half = [draw_terrain(rng([7, i]), 0.5, FEATURES, CourseMix(0.5, COURSE_FEATURES, (2, 3)))
            for i in range(40)]  # fmt: skip
    courses = sum(t.name.startswith("course-") for t in half)
    assert 10 < courses < 30
    # without courses the short generator's own draws, unchanged
    for i in range(5):
        assert draw_terrain(rng(i), 0.5, FEATURES) == generate_terrain(rng(i), 0.5, FEATURES)
    with pytest.raises(ConfigError, match=r"courses.length: expected \[low, high\] m .* found "
                       r"\[3.0, 2.0\]"):  # fmt: skip
        from_dict(CourseMix, {"share": 0.5, "features": ["gap"], "length": [3, 2]}, "x")
    with pytest.raises(ConfigError, match=r"courses.features: unknown \['stones'\]"):
        from_dict(CourseMix, {"share": 0.5, "features": ["stones"], "length": [1, 2]}, "x")


def test_the_bundled_training_options_load():
    wide = load_training_config("configs/agents/training_wide.yaml")
    assert set(wide.features) == set(FEATURES)  # every kind of both generators
    assert set(wide.courses.features) == set(COURSE_FEATURES)
    assert wide.domain_randomization is None
    dr = load_training_config("configs/agents/training_dr.yaml")
    assert dr.courses is None and dr.domain_randomization.torque_scale[0] < 0.9
    plain = load_training_config()
    assert plain.courses is None and plain.domain_randomization is None


TINY_PPO = """\
LegJump-v3:
  n_timesteps: 64
  n_envs: 1
  normalize: true
  policy: MlpPolicy
  n_steps: 32
  batch_size: 32
  n_epochs: 1
  policy_kwargs: {net_arch: [16, 16]}
"""
TRAINING = """\
features: [flat, step_up]
terrain_repeats: 2
curriculum: {start: 0.0, step: 0.1, max: 1.0, threshold: 0.5, window: 10}
eval: {freq: 64, episodes: 2, difficulty: 0.2}
checkpoint_freq: 64
courses: {share: 0.5, features: [gap, ledge], length: [1.0, 2.0]}
domain_randomization:
  mass_scale: [0.9, 1.1]
  torque_scale: [0.9, 1.0]
  observation_noise: {base_velocity: 0.05}
"""


def test_a_training_run_with_randomization_and_courses_completes(tmp_path):
    cfg, training_file = tmp_path / "ppo.yaml", tmp_path / "training.yaml"
    cfg.write_text(TINY_PPO)
    training_file.write_text(TRAINING)
    training = load_training_config(training_file)
    venv = make_vec_env(1, 0, training, 0.0)
    venv.reset()
    assert set(venv.reset_infos[0]["domain_randomization"]) >= {"mass_scale", "torque_scale"}
    venv.close()
    out = tmp_path / "run"
    result = train(TrainSettings("ppo", out, None, None, 0, cfg, training_file))
    assert result.timesteps == 64 and (out / "best_model.zip").is_file()
    recorded = yaml.safe_load((out / "config.yaml").read_text())["training"]
    assert from_dict(TrainingConfig, recorded, "config.yaml") == training  # what --resume reads


def test_a_randomized_env_passes_gymnasiums_checker():
    from gymnasium.utils.env_checker import check_env

    noise = {"base_velocity": 0.05, "terrain": 0.01}
    block = {**RANGES, "observation_noise": noise, "observation_bias": noise}
    check_env(LegJumpEnv(domain_randomization=block), skip_render_check=True)
