import numpy as np
import pytest
import yaml

from agents.agent_config import ALGOS, algo_config_from_dict, load_algo_config
from agents.cli import main
from agents.curriculum import (
    STREAMS,
    CurriculumCallback,
    CurriculumConfig,
    GeneratedTerrains,
    stream_terrains,
)
from agents.evaluate import evaluate
from agents.policies import make_policy
from agents.suites import bundled_suites, load_suite
from agents.train import TrainSettings, checkpoint_steps, resume, train
from leg_env import ENV_ID
from leg_env.config import ConfigError
from leg_env.env import LegJumpEnv

TRAINING = """\
features: [flat, step_up, step_down]
terrain_repeats: 2
curriculum: {start: 0.0, step: 0.1, max: 1.0, threshold: 0.5, window: 10}
eval: {freq: 64, episodes: 2, difficulty: 0.2}
checkpoint_freq: 64
"""
TINY = {
    "ppo": "n_steps: 32\n  batch_size: 32\n  n_epochs: 1\n",
    "sac": "learning_starts: 32\n  batch_size: 32\n  buffer_size: 1000\n",
    "td3": "learning_starts: 32\n  batch_size: 32\n  buffer_size: 1000\n"
    "  noise_type: normal\n  noise_std: 0.1\n",
}


def tiny_config(tmp_path, algo, n_timesteps=128, n_envs=1, normalize=True):
    path = tmp_path / f"{algo}.yaml"
    path.write_text(
        f"LegJump-v3:\n  n_timesteps: {n_timesteps}\n  n_envs: {n_envs}\n"
        f"  normalize: {str(normalize).lower()}\n  policy: MlpPolicy\n  {TINY[algo]}"
        "  policy_kwargs: {net_arch: [16, 16]}\n"
    )
    return path


@pytest.fixture(scope="module")
def training_file(tmp_path_factory):
    path = tmp_path_factory.mktemp("training") / "training.yaml"
    path.write_text(TRAINING)
    return path


@pytest.fixture(scope="module")
def tiny_suite(tmp_path_factory):
    path = tmp_path_factory.mktemp("suite") / "tiny.yaml"
    path.write_text("name: tiny\nseed: 11\nn_terrains: 2\ndifficulty: 0.2\nfeatures: [flat]\n")
    return load_suite(path)


@pytest.fixture(scope="module")
def ppo_dir(tmp_path_factory, training_file):
    tmp = tmp_path_factory.mktemp("ppo")
    out = tmp / "run"
    cfg = tiny_config(tmp, "ppo", n_timesteps=96, n_envs=1)
    train(TrainSettings("ppo", out, None, None, 3, cfg, training_file))
    return out


def test_bundled_algo_configs_load():
    for algo in ALGOS:
        cfg = load_algo_config(algo)
        assert cfg.algo == algo and cfg.n_timesteps >= 1 and cfg.normalize
        assert set(cfg.to_zoo()) >= {"n_timesteps", "n_envs", "normalize", "policy_kwargs"}


@pytest.mark.parametrize(
    ("body", "match"),
    [
        ({"n_timesteps": 10, "n_envs": 1, "learning_rat": 0.1}, r"unknown key.*'learning_rat'"),
        ({"n_timesteps": 10, "n_envs": 1, "learning_rate": -1.0}, r"learning_rate: must be > 0"),
        ({"n_timesteps": 10, "n_envs": 1, "learning_rate": "lin_1e-3"}, "expected a number"),
        ({"n_timesteps": 10, "n_envs": 1, "gamma": 1.5}, r"gamma: must be in \(0, 1\]"),
        ({"n_timesteps": 10, "n_envs": 1, "n_steps": 2.5}, "n_steps: expected an integer"),
        ({"n_timesteps": 0, "n_envs": 1}, r"n_timesteps: expected an integer >= 1, found 0"),
        ({"n_envs": 1}, "missing key 'n_timesteps'"),
        ({"n_timesteps": 10, "n_envs": 1, "policy_kwargs": {"net_arch": "big"}}, "net_arch"),
        (
            {"n_timesteps": 10, "n_envs": 1, "policy_kwargs": {"activation_fn": "nn.ReLU"}},
            "activation_fn: expected one of",
        ),
        ({"n_timesteps": 10, "n_envs": 1, "noise_std": 0.1}, r"unknown key\(s\) \['noise_std'\]"),
    ],
)
def test_bad_ppo_config_names_file_and_key(body, match):
    with pytest.raises(ConfigError, match=match) as err:
        algo_config_from_dict("ppo", {"LegJump-v3": body}, "ppo.yaml")
    assert "ppo.yaml" in str(err.value)


def test_unknown_algorithm_and_budget_errors(tmp_path, capsys):
    with pytest.raises(ConfigError, match="unknown algorithm 'a2c'"):
        load_algo_config("a2c")
    with pytest.raises(ConfigError, match="--timesteps: expected a budget >= 1 jumps, found 0"):
        TrainSettings("ppo", tmp_path, timesteps=0)
    assert main(["train", "--algo", "dqn", "--out", str(tmp_path / "x")]) == 2
    assert "unknown algorithm 'dqn'" in capsys.readouterr().err
    assert main(["train", "--algo", "ppo", "--out", str(tmp_path / "x"), "--timesteps", "-5"]) == 2
    assert "found -5" in capsys.readouterr().err


def test_terrain_streams_are_disjoint_from_every_suite():
    suites = [load_suite(name) for name in bundled_suites()]
    assert not set(STREAMS.values()) & {s.seed for s in suites}
    suite_terrains = {(t.segments, t.goal) for s in suites for t in s.terrains()}
    seen = {}
    for stream in STREAMS:
        ours = {(t.segments, t.goal) for t in stream_terrains(stream, 0, 40, 0.5)}
        assert len(ours) == 40
        assert not ours & suite_terrains, stream
        for other, theirs in seen.items():
            assert not ours & theirs, (stream, other)
        seen[stream] = ours
    # the same generator arguments a suite uses, in another stream, give other terrains
    mixed = load_suite("mixed")
    same_args = stream_terrains("train", 0, 20, mixed.difficulty, mixed.features)
    assert not {(t.segments, t.goal) for t in same_args} & suite_terrains


def test_generated_terrains_repeat_and_follow_difficulty():
    env = GeneratedTerrains(LegJumpEnv(), np.random.default_rng(0), 0.0, ("step_up",), repeats=2)
    names = []
    for _ in range(4):
        env.reset(seed=0)
        names.append(env.unwrapped.terrain)
    assert names[0] == names[1] != names[2] == names[3]
    env.set_difficulty(1.0)
    env.reset(seed=0)
    assert env.unwrapped.terrain.name == "generated-d1.00"


def test_curriculum_raises_difficulty_when_success_passes_threshold(tmp_path):
    from stable_baselines3 import PPO
    from stable_baselines3.common.logger import Logger
    from stable_baselines3.common.vec_env import DummyVecEnv

    from leg_env.wrappers import normalize_action

    rngs = [np.random.default_rng(i) for i in range(2)]
    venv = DummyVecEnv(
        [
            lambda r=r: normalize_action(GeneratedTerrains(LegJumpEnv(), r, 0.0, ("flat",)))
            for r in rngs
        ]
    )
    model = PPO("MlpPolicy", venv, n_steps=8, batch_size=16, device="cpu")
    model.set_logger(Logger(None, []))
    cb = CurriculumCallback(CurriculumConfig(0.2, 0.3, 0.6, 0.75, 4), 0.2, tmp_path / "c.json")
    cb.init_callback(model)
    cb.on_training_start({}, {})

    def episodes(successes):
        for s in successes:
            cb.update_locals({"dones": np.array([True, False]), "infos": [{"is_success": s}, {}]})
            cb.on_step()

    episodes([True, False, True, True])  # 3/4 = threshold
    assert cb.difficulty == pytest.approx(0.5)
    assert venv.get_attr("difficulty") == [0.5, 0.5]
    episodes([True, True, False, False])  # 1/2 < 0.75: stays
    assert cb.difficulty == pytest.approx(0.5)
    episodes([True] * 4)
    assert cb.difficulty == pytest.approx(0.6)  # capped at max
    assert CurriculumCallback.read_state(tmp_path / "c.json", 0.0) == pytest.approx(0.6)


def test_ppo_run_directory_reloads_and_evaluates(ppo_dir, tiny_suite):
    for name in (
        "model.zip",
        "best_model.zip",
        "vecnormalize.npz",
        "config.yaml",
        "progress.csv",
        "learning_curve.png",
        "curriculum.json",
    ):
        assert (ppo_dir / name).is_file(), name
    assert list(ppo_dir.glob("events.out.tfevents.*")), "TensorBoard events"
    assert sorted(checkpoint_steps(p) for p in (ppo_dir / "checkpoints").glob("*_steps.zip"))
    cfg = yaml.safe_load((ppo_dir / "config.yaml").read_text())
    assert cfg["algo"] == "ppo" and cfg["seed"] == 3 and cfg["normalize"] is True
    assert cfg["env_id"] == ENV_ID
    assert cfg["budget"]["timesteps"] == 96 and cfg["versions"]["stable-baselines3"]
    from agents.learning_curve import read_progress

    evals = [r for r in read_progress(ppo_dir / "progress.csv") if r.get("eval/success_rate")]
    assert [int(r["time/total_timesteps"]) for r in evals] == [64, 96]  # period, then the end
    assert "git_commit" in cfg and cfg["hyperparams"]["n_steps"] == 32
    summary = evaluate(str(ppo_dir), tiny_suite, progress=False)
    assert summary["episodes"] == 2 and summary["policy"] == str(ppo_dir)
    assert (ppo_dir / "learning_curve.png").read_bytes()[:4] == b"\x89PNG"


def test_loaded_agent_rejects_wrong_observation_shape(ppo_dir):
    env = LegJumpEnv()
    policy = make_policy(str(ppo_dir), env)
    obs, _ = env.reset(seed=0, options={"terrain": "flat"})
    action, _ = policy.predict(obs)
    assert env.action_space.contains(action)
    with pytest.raises(ValueError, match=r"expects shape \(29,\).*found \(5,\)"):
        policy.predict(obs[:5])


def test_bad_policy_directories_name_the_problem(tmp_path, ppo_dir):
    env = LegJumpEnv()
    with pytest.raises(ConfigError, match="not a directory"):
        make_policy(str(tmp_path / "nowhere") + "/", env)
    with pytest.raises(ConfigError, match=r"no config\.yaml"):
        make_policy(str(tmp_path), env)
    bad = tmp_path / "bad"
    bad.mkdir()
    (bad / "config.yaml").write_text("algo: dqn\nnormalize: false\n")
    with pytest.raises(ConfigError, match=r"algo: expected one of .* found 'dqn'"):
        make_policy(str(bad), env)
    (bad / "config.yaml").write_text("algo: ppo\nnormalize: true\n")
    (bad / "model.zip").write_bytes((ppo_dir / "model.zip").read_bytes())
    with pytest.raises(ConfigError, match=r"no network record.*--trust-pickle"):
        make_policy(str(bad), env)
    cfg = yaml.safe_load((ppo_dir / "config.yaml").read_text())
    (bad / "config.yaml").write_text(
        yaml.safe_dump({"algo": "ppo", "normalize": True, "network": cfg["network"]})
    )
    with pytest.raises(ConfigError, match=r"vecnormalize\.npz is missing"):
        make_policy(str(bad), env)


def test_model_files_in_a_directory_load_with_their_own_statistics(ppo_dir):
    """``DIR/best_model.zip`` and a checkpoint load that model with the observation
    statistics saved beside it, not the final model's."""
    from stable_baselines3 import PPO

    from agents.agent_dir import ObsStats

    env = LegJumpEnv()
    obs, _ = env.reset(seed=4)
    low, high = env.action_space.low, env.action_space.high
    steps = sorted(checkpoint_steps(p) for p in (ppo_dir / "checkpoints").glob("*_steps.zip"))
    cases = {
        "model.zip": "vecnormalize.npz",
        "best_model.zip": "best_vecnormalize.npz",
        f"checkpoints/rl_model_{steps[0]}_steps.zip": (
            f"checkpoints/rl_model_vecnormalize_{steps[0]}_steps.npz"
        ),
    }
    for model_file, stats_file in cases.items():
        model = PPO.load(ppo_dir / model_file, device="cpu")
        stats = ObsStats.load(ppo_dir / stats_file)
        expected, _ = model.predict(stats.normalize_obs(obs), deterministic=True)
        expected = low + (np.clip(expected, -1, 1) + 1) * 0.5 * (high - low)
        action, _ = make_policy(str(ppo_dir / model_file), env).predict(obs)
        np.testing.assert_allclose(action, expected, rtol=1e-5, atol=1e-5, err_msg=model_file)
    first = ObsStats.load(ppo_dir / cases[f"checkpoints/rl_model_{steps[0]}_steps.zip"])
    assert first.count < ObsStats.load(ppo_dir / "vecnormalize.npz").count
    with pytest.raises(ConfigError, match=r"'other\.zip': expected model\.zip, best_model"):
        make_policy(str(ppo_dir / "other.zip"), env)
    with pytest.raises(ConfigError, match=r"rl_model_7_steps\.zip is missing"):
        make_policy(str(ppo_dir / "checkpoints" / "rl_model_7_steps.zip"), env)


def test_critic_warmup_trains_the_value_function_alone_first(training_file):
    """Until ``critic_warmup`` jumps the actor (MLP, head, log_std) stays as it was and only
    the value network learns; the first update after it moves the actor too."""
    import torch
    from stable_baselines3 import PPO

    from agents.critic_warmup import CriticWarmupCallback
    from agents.curriculum import load_training_config
    from agents.train import make_vec_env

    venv = make_vec_env(1, 0, load_training_config(training_file), 0.0)
    model = PPO("MlpPolicy", venv, n_steps=32, batch_size=32, n_epochs=2, device="cpu", seed=0)
    policy = model.policy

    def snapshot(module):
        return [p.detach().clone() for p in module.parameters()]

    def same(a, b):
        return all(torch.equal(x, y) for x, y in zip(a, b, strict=True))

    actor = [policy.mlp_extractor.policy_net, policy.action_net]
    before = [snapshot(m) for m in actor], policy.log_std.detach().clone()
    critic = snapshot(policy.value_net)
    callback = CriticWarmupCallback(64)
    model.learn(64, callback=callback)
    assert all(same(b, snapshot(m)) for b, m in zip(before[0], actor, strict=True))
    assert torch.equal(before[1], policy.log_std) and callback.frozen
    assert not same(critic, snapshot(policy.value_net))
    model.learn(32, callback=callback, reset_num_timesteps=False)
    assert not callback.frozen
    assert not same(before[0][1], snapshot(policy.action_net))
    venv.close()


def test_critic_warmup_is_only_for_ppo(tmp_path, training_file):
    from agents.curriculum import load_training_config

    body = training_file.read_text() + "critic_warmup: 64\n"
    (tmp_path / "t.yaml").write_text(body)
    with pytest.raises(ConfigError, match=r"critic_warmup: 64 jumps freezes a PPO actor"):
        train(TrainSettings("sac", tmp_path / "run", 64, 1, 0, None, tmp_path / "t.yaml"))
    (tmp_path / "t.yaml").write_text(training_file.read_text() + "critic_warmup: -1\n")
    with pytest.raises(ConfigError, match=r"critic_warmup must be >= 0 jumps, found -1"):
        load_training_config(tmp_path / "t.yaml")


def test_reloaded_policy_acts_as_trained_with_vecnormalize(tmp_path, training_file):
    """The directory's policy gives the actions of the in-memory model behind the in-memory
    VecNormalize it was trained with, on the same raw observations."""
    from stable_baselines3 import PPO

    from agents.agent_dir import network_of, write_config
    from agents.curriculum import load_training_config
    from agents.train import _learn, _wrap_normalize, make_vec_env

    cfg = load_algo_config("ppo", tiny_config(tmp_path, "ppo"))
    training = load_training_config(training_file)
    venv = _wrap_normalize(make_vec_env(1, 0, training, 0.0), cfg, None, train=True)
    model = PPO("MlpPolicy", venv, n_steps=32, batch_size=32, n_epochs=1, device="cpu", seed=0)
    _learn(model, tmp_path, 64, False, None, reset=True)
    write_config(tmp_path, {"algo": "ppo", "normalize": True, "network": network_of(model)})
    loaded = make_policy(str(tmp_path), LegJumpEnv())
    env = LegJumpEnv()
    low, high = env.action_space.low, env.action_space.high
    rng = np.random.default_rng(0)
    assert np.abs(venv.obs_rms.mean).max() > 0.01  # the statistics matter
    for _ in range(5):
        obs, _ = env.reset(seed=int(rng.integers(1000)))
        a_trained, _ = model.predict(venv.normalize_obs(obs), deterministic=True)
        a_trained = low + (np.clip(a_trained, -1, 1) + 1) * 0.5 * (high - low)
        a_loaded, _ = loaded.predict(obs)
        np.testing.assert_allclose(a_loaded, a_trained, rtol=1e-5, atol=1e-5)
    raw, _ = model.predict(obs, deterministic=True)
    assert not np.allclose(low + (np.clip(raw, -1, 1) + 1) * 0.5 * (high - low), a_loaded)


@pytest.mark.slow
@pytest.mark.parametrize("algo", ["sac", "td3"])
def test_off_policy_algorithms_train_reload_and_evaluate(algo, tmp_path, training_file, tiny_suite):
    out = tmp_path / algo
    cfg = tiny_config(tmp_path, algo, 96, n_envs=2)  # worker processes (SubprocVecEnv)
    train(TrainSettings(algo, out, None, None, 0, cfg, training_file))
    assert (out / "model.zip").is_file() and (out / "best_model.zip").is_file()
    assert list((out / "checkpoints").glob("*replay_buffer*"))
    summary = evaluate(str(out), tiny_suite, progress=False)
    assert summary["episodes"] == 2


@pytest.mark.slow
def test_resume_continues_from_the_checkpoint_step(tmp_path, training_file):
    out = tmp_path / "run"
    train(TrainSettings("ppo", out, None, None, 1, tiny_config(tmp_path, "ppo", 96), training_file))
    assert yaml.safe_load((out / "config.yaml").read_text())["budget"]["timesteps"] == 96
    ckpt = out / "checkpoints" / "rl_model_64_steps.zip"
    assert ckpt.is_file()
    spent = out / "checkpoints" / "rl_model_960_steps.zip"  # past the budget: never loaded
    spent.write_bytes(b"")
    with pytest.raises(ConfigError, match="budget of 96 jumps was spent"):
        resume(spent)
    spent.unlink()
    result = resume(ckpt)
    assert result.timesteps == 64 + 32 * ((96 - 64 + 31) // 32)
    from agents.learning_curve import read_progress

    steps = [
        int(r["time/total_timesteps"])
        for r in read_progress(out / "progress.csv")
        if r.get("time/total_timesteps")
    ]
    assert steps == sorted(steps) and steps[-1] == result.timesteps
    cfg = yaml.safe_load((out / "config.yaml").read_text())
    assert cfg["resumed_from"] == str(ckpt) and cfg["start_timesteps"] == 64
