import shutil

import numpy as np
import pytest
import yaml

from agents.cli import main
from agents.imitation import (
    EpisodeTask,
    ImitationConfig,
    LabelledData,
    cache_path,
    collect,
    expert_data,
    fit_bc,
    generated_tasks,
    load_imitation_config,
    save_learner,
    validation_split,
)
from agents.policies import make_policy
from leg_env.config import ConfigError, config_dir, from_dict
from leg_env.env import LegJumpEnv
from leg_env.terrain import Segment, Terrain

SMALL = {
    "features": ["flat", "step_up"],
    "difficulty": [0.0, 0.2],
    "episodes": 4,
    "expert_mode": "replan",
    "heldout": {"episodes": 2, "difficulty": 0.2},
    "bc": {
        "epochs": 150,
        "batch_size": 16,
        "learning_rate": 0.002,
        "validation_fraction": 0.25,
        "log_std_init": -2.0,
    },
    "dagger": {"rounds": 1, "episodes_per_round": 2, "beta0": 0.5, "beta_decay": 0.5},
}


@pytest.fixture(scope="module")
def small():
    return from_dict(ImitationConfig, SMALL, "small")


@pytest.fixture(scope="module")
def expert_set(small):
    """Expert rollouts on 10 easy terrains (about 15 labelled states)."""
    return collect(generated_tasks("imitation", 0, 10, small), progress=False)


def out_of_reach() -> Terrain:
    """A goal 20 m away: no plan from the start."""
    return Terrain("far", (Segment(-0.5, 0, 0.2, 0), Segment(19.5, 0, 21, 0)), (20, 20.5), 0.0)


def test_bundled_imitation_config_loads_and_rejects_bad_keys(tmp_path):
    cfg = load_imitation_config()
    assert cfg.episodes >= 1 and cfg.dagger.beta(1) == cfg.dagger.beta0
    assert cfg.dagger.beta(3) == pytest.approx(cfg.dagger.beta0 * cfg.dagger.beta_decay**2)
    bad = tmp_path / "bad.yaml"
    bad.write_text(yaml.safe_dump({**SMALL, "epoch": 3}))
    with pytest.raises(ConfigError, match=r"bad\.yaml: unknown key.*'epoch'"):
        load_imitation_config(bad)
    bad.write_text(yaml.safe_dump({**SMALL, "difficulty": [0.5, 0.2]}))
    with pytest.raises(ConfigError, match=r"difficulty: expected \[lo, hi\]"):
        load_imitation_config(bad)


def test_expert_data_is_deterministic_and_cached(small, monkeypatch, tmp_path):
    monkeypatch.setenv("LEGJUMP_CACHE", str(tmp_path))
    tasks = generated_tasks("imitation", 5, 2, small)
    assert tasks == generated_tasks("imitation", 5, 2, small)
    assert tasks != generated_tasks("imitation", 6, 2, small)
    first, cached = expert_data(tasks, 1, "replan", False, "")
    assert not cached and first.has_plan.any() and len(first.success) == 2
    again = collect(tasks, progress=False)
    for name in ("obs", "actions", "has_plan", "episode", "success"):
        np.testing.assert_array_equal(getattr(first, name), getattr(again, name))
    reused, cached = expert_data(tasks, 1, "replan", False, "")
    assert cached
    np.testing.assert_array_equal(reused.actions, first.actions)
    assert np.abs(first.actions[first.has_plan]).max() <= 1.0 + 1e-6  # in [-1, 1] units


def test_cache_key_changes_with_the_controller_config_and_code(small, monkeypatch, tmp_path):
    tasks = generated_tasks("imitation", 5, 2, small)
    key = cache_path(tasks, "replan")
    assert cache_path(tasks, "replan") == key
    configs = tmp_path / "configs"
    shutil.copytree(config_dir(), configs)
    env_yaml = configs / "env" / "legjump.yaml"
    env_yaml.write_text(env_yaml.read_text().replace("stance_kp: 300.0", "stance_kp: 299.0"))
    monkeypatch.setenv("LEGJUMP_CONFIGS", str(configs))
    assert cache_path(tasks, "replan") != key  # gains are settings
    monkeypatch.delenv("LEGJUMP_CONFIGS")
    monkeypatch.setattr("agents.expert_data.source_digest", lambda: "another controller")
    assert cache_path(tasks, "replan") != key  # so is the code that runs the rollouts


def test_no_plan_states_are_recorded_and_left_out_of_training(expert_set):
    task = EpisodeTask(out_of_reach(), 1.0, None, 0, (0, 0, 0))
    data = collect([task], progress=False)
    assert data.has_plan.tolist() == [False] and not data.success[0]
    both = LabelledData.concatenate([expert_set, data])
    train, val = validation_split(both, 0.25, 0)
    assert not train[-1] and not val[-1]  # the no-plan row is in neither
    assert train.sum() + val.sum() == expert_set.has_plan.sum()
    assert both.episode[-1] == len(expert_set.success)  # renumbered after the others


def test_bc_lowers_heldout_action_error(expert_set, small):
    _, normalizer, losses = fit_bc(expert_set, small.bc, seed=0)
    assert losses["val_mse"] < 0.5 * losses["untrained_val_mse"]
    assert losses["train_mse"] < losses["val_mse"] + 0.05
    assert np.abs(normalizer.obs_rms.mean).max() > 0  # statistics of the data, not zeros


def test_dagger_round_labels_the_states_the_learner_visits(expert_set, small, tmp_path):
    model, normalizer, _ = fit_bc(expert_set, small.bc, seed=0)
    learner = save_learner(tmp_path / "learner", model, normalizer, {"method": "bc"})
    tasks = generated_tasks("dagger", 0, 2, small, round_=1, beta=0.0, learner=str(learner))
    visited = collect(tasks, progress=False)
    # β = 0: the learner acts everywhere, so the states are those of the learner alone
    env = LegJumpEnv()
    policy = make_policy(str(learner), env)
    for i, task in enumerate(tasks):
        obs, _ = env.reset(seed=task.env_seed, options={"terrain": task.terrain})
        alone = [obs]
        while True:
            obs, _, terminated, truncated, _ = env.step(policy.predict(obs)[0])
            if terminated or truncated:
                break
            alone.append(obs)
        np.testing.assert_allclose(visited.obs[visited.episode == i], np.array(alone), atol=1e-6)
    assert visited.has_plan[0]  # the expert labels the learner's states (from the true state)
    grown = LabelledData.concatenate([expert_set, visited])
    assert grown.has_plan.sum() == expert_set.has_plan.sum() + visited.has_plan.sum()


def test_imitate_input_errors(tmp_path, capsys):
    assert main(["imitate", "--method", "bc", "--out", str(tmp_path), "--episodes", "0"]) == 2
    assert "--episodes: expected >= 1, found 0" in capsys.readouterr().err
    assert main(["imitate", "--method", "bc", "--out", str(tmp_path), "--rounds", "2"]) == 2
    assert "--rounds applies to --method dagger only" in capsys.readouterr().err
    assert main(["imitate", "--method", "dagger", "--out", str(tmp_path), "--jobs", "0"]) == 2
    assert "--jobs: expected >= 1" in capsys.readouterr().err


@pytest.mark.slow
def test_imitate_dagger_end_to_end_and_fine_tune(tmp_path, monkeypatch):
    monkeypatch.setenv("LEGJUMP_CACHE", str(tmp_path / "cache"))
    cfg = tmp_path / "imitation.yaml"
    cfg.write_text(yaml.safe_dump(SMALL))
    out = tmp_path / "dagger"
    args = ["imitate", "--method", "dagger", "--out", str(out), "--config", str(cfg)]
    assert main([*args, "--jobs", "2"]) == 0
    for name in (
        "model.zip",
        "vecnormalize.npz",
        "config.yaml",
        "progress.csv",
        "learning_curve.png",
    ):
        assert (out / name).is_file(), name
    record = yaml.safe_load((out / "config.yaml").read_text())
    assert record["algo"] == "ppo" and record["method"] == "dagger"
    assert [r["round"] for r in record["rounds"]] == [0, 1]
    assert record["rounds"][1]["samples"] > record["rounds"][0]["samples"]
    # a second run on the same settings reuses the expert data set
    assert main([*args[:4], str(tmp_path / "again"), *args[5:], "--method", "bc"]) == 0
    again = yaml.safe_load((tmp_path / "again" / "config.yaml").read_text())
    assert again["expert_dataset"]["cached"] is True
    assert (
        main(
            [
                "evaluate",
                "--policy",
                str(out),
                "--suite",
                "easy",
                "--episodes",
                "2",
                "--out",
                str(tmp_path / "eval"),
            ]
        )
        == 0
    )
    ppo = tmp_path / "ppo.yaml"
    ppo.write_text(
        "LegJump-v3:\n  n_timesteps: 64\n  n_envs: 1\n  normalize: true\n  n_steps: 32\n"
        "  batch_size: 32\n  n_epochs: 1\n  policy_kwargs: {log_std_init: -2.0}\n"
    )
    tuned = tmp_path / "tuned"
    assert (
        main(
            [
                "train",
                "--algo",
                "ppo",
                "--init",
                str(out),
                "--out",
                str(tuned),
                "--config",
                str(ppo),
            ]
        )
        == 0
    )
    assert (tuned / "model.zip").is_file()
    assert yaml.safe_load((tuned / "config.yaml").read_text())["init"] == str(out)


def _tiny_data() -> LabelledData:
    """Two labelled rows of one episode: what a stubbed collection returns."""
    return LabelledData(
        np.arange(58, dtype=np.float32).reshape(2, 29),
        np.zeros((2, 10), np.float32),
        np.array([True, False]),
        np.zeros(2, np.int64),
        np.array([True]),
        np.array([0.5]),
    )


@pytest.mark.parametrize("bad", ["garbage", "missing_keys"])
def test_an_invalid_expert_cache_entry_is_collected_again_with_a_warning(
    bad, small, monkeypatch, tmp_path, caplog
):
    monkeypatch.setenv("LEGJUMP_CACHE", str(tmp_path))
    collected = []
    monkeypatch.setattr(
        "agents.expert_data.collect", lambda *a, **k: collected.append(1) or _tiny_data()
    )
    tasks = generated_tasks("imitation", 5, 2, small)
    path = cache_path(tasks, "replan")
    path.parent.mkdir(parents=True)
    if bad == "garbage":
        path.write_bytes(b"not an npz at all " * 10)
    else:  # an npz of the old layout's arrays but without obs
        data = _tiny_data()
        np.savez(path, actions=data.actions, has_plan=data.has_plan)
    with caplog.at_level("WARNING", logger="agents.expert_data"):
        data, cached = expert_data(tasks, 1, "replan", False, "")
    assert not cached and collected == [1]
    np.testing.assert_array_equal(data.obs, _tiny_data().obs)
    assert str(path) in caplog.text and "invalid" in caplog.text
    again, cached = expert_data(tasks, 1, "replan", False, "")  # the entry was replaced
    assert cached and collected == [1]
    np.testing.assert_array_equal(again.obs, data.obs)


def test_an_edited_expert_cache_entry_fails_its_checksum(small, monkeypatch, tmp_path):
    monkeypatch.setenv("LEGJUMP_CACHE", str(tmp_path))
    path = tmp_path / "entry.npz"
    _tiny_data().save(path, "k")
    with np.load(path) as f:
        fields = dict(f)
    fields["actions"] = fields["actions"] + 1.0
    np.savez(path, **fields)
    with pytest.raises(ValueError, match="checksum mismatch"):
        LabelledData.load(path, "k")
    _tiny_data().save(path, "k")
    with pytest.raises(ValueError, match="key 'k', expected 'other'"):
        LabelledData.load(path, "other")
