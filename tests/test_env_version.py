"""The env's version (Gymnasium's convention): only the current one is registered, the class
docstring keeps its history, agent directories record the version they were trained on, and
loading one of another version warns."""

import re
import shutil
import warnings
from pathlib import Path

import gymnasium as gym
import pytest
import yaml

import leg_env
from agents import agent_dir
from agents.agent_dir import EnvVersionWarning, read_agent_dir
from agents.behaviour_cloning import save_learner
from agents.policies import make_policy
from leg_env.config import ConfigError
from leg_env.env import LegJumpEnv

ROOT = Path(__file__).resolve().parent.parent
MODELS = ROOT / "models"
COMMITTED = sorted(p.name for p in MODELS.iterdir() if (p / "config.yaml").is_file())


@pytest.fixture(autouse=True)
def no_agent_warned_yet():
    """Each test starts as a fresh process would: no record warned of (an earlier test's
    read of the same agent would hold its warning back)."""
    agent_dir._VERSION_WARNED.clear()


def test_only_the_current_version_is_registered():
    assert leg_env.ENV_ID == "LegJump-v3"
    assert gym.spec(leg_env.ENV_ID).entry_point == "leg_env.env:LegJumpEnv"
    with pytest.raises(
        gym.error.DeprecatedEnv,
        match=r"version v1 for `LegJump` is deprecated\. Please use `LegJump-v3`",
    ):
        gym.make("LegJump-v1")


def test_the_version_history_names_every_version_up_to_the_current_one():
    doc = LegJumpEnv.__doc__
    history = doc[doc.index("**Version History**") :]
    current = int(leg_env.ENV_ID.rpartition("-v")[2])
    listed = [int(v) for v in re.findall(r"^\s*\* v(\d+):", history, re.M)]
    assert listed == list(range(current, -1, -1))


def _copy(name: str, dst: Path, edit=None) -> Path:
    """``models/NAME``'s config, model and statistics in ``dst``, ``edit`` applied to its
    config."""
    dst.mkdir()
    for f in ("config.yaml", "model.zip", "vecnormalize.npz"):
        shutil.copy(MODELS / name / f, dst / f)
    if edit is not None:
        cfg = yaml.safe_load((dst / "config.yaml").read_text())
        edit(cfg)
        (dst / "config.yaml").write_text(yaml.safe_dump(cfg, sort_keys=False))
    return dst


@pytest.mark.parametrize("name", COMMITTED)
def test_a_committed_agent_records_v0_and_loads_with_the_warning(name):
    cfg = yaml.safe_load((MODELS / name / "config.yaml").read_text())
    assert cfg["env_id"] == "LegJump-v0"
    with pytest.warns(EnvVersionWarning) as caught:
        read_agent_dir(MODELS / name)
    (message,) = [str(w.message) for w in caught]
    assert "trained on LegJump-v0; this is LegJump-v3" in message
    assert str(MODELS / name / "config.yaml") in message


def test_an_agent_read_again_or_copied_warns_once(tmp_path):
    copy = _copy("ppo", tmp_path / "copy")  # as a worker's landed copy
    with pytest.warns(EnvVersionWarning) as caught:
        for path in (MODELS / "ppo", MODELS / "ppo", copy, MODELS / "sac"):
            read_agent_dir(path)
    assert [str(w.message).split(":")[0] for w in caught] == [
        str(MODELS / "ppo" / "config.yaml"),
        str(MODELS / "sac" / "config.yaml"),
    ]


def test_a_directory_without_env_id_counts_as_v0(tmp_path):
    agent = _copy("bc", tmp_path / "old", lambda cfg: cfg.pop("env_id"))
    env = LegJumpEnv()
    with pytest.warns(EnvVersionWarning, match=r"trained on LegJump-v0 \(no env_id: .*LegJump-v3"):
        policy = make_policy(str(agent), env)
    obs, _ = env.reset(seed=0, options={"terrain": "flat"})
    assert env.action_space.contains(policy.predict(obs)[0])  # a warning, not a refusal


def test_an_agent_of_the_current_version_loads_without_a_warning(tmp_path):
    agent = _copy("bc", tmp_path / "new", lambda cfg: cfg.update(env_id=leg_env.ENV_ID))
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        assert read_agent_dir(agent).algo == "ppo"


@pytest.mark.parametrize("env_id", ["Hopper-v5", "LegJump", 1])
def test_an_env_id_that_is_no_legjump_version_is_a_one_line_error(tmp_path, env_id):
    agent = _copy("bc", tmp_path / "other", lambda cfg: cfg.update(env_id=env_id))
    with pytest.raises(
        ConfigError, match=rf"config\.yaml: env_id: expected LegJump-vN, found {env_id!r}"
    ):
        read_agent_dir(agent)


def test_an_imitation_learner_records_the_current_version(tmp_path):
    """What ``legjump imitate`` writes (``legjump train``'s: test_train's run directory)."""
    from stable_baselines3 import PPO
    from stable_baselines3.common.vec_env import VecNormalize

    from leg_env.wrappers import normalize_action

    model = PPO("MlpPolicy", normalize_action(LegJumpEnv()), policy_kwargs={"net_arch": [8]})
    save_learner(tmp_path / "bc", model, VecNormalize(model.get_env()), {"method": "bc"})
    cfg = yaml.safe_load((tmp_path / "bc" / "config.yaml").read_text())
    assert cfg["env_id"] == leg_env.ENV_ID and cfg["method"] == "bc"
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        assert read_agent_dir(tmp_path / "bc").network["policy_kwargs"]["net_arch"] == [8]
