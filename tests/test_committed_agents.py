"""The committed agents (``models/*/``) load on a fresh clone and still do what
``models/README.md`` and the comparison say, under the current env and controller."""

from pathlib import Path

import numpy as np
import pytest

from agents.evaluate import evaluate
from agents.policies import make_policy
from agents.suites import load_suite
from leg_env.env import LegJumpEnv

ROOT = Path(__file__).resolve().parent.parent
AGENTS = sorted(p.name for p in (ROOT / "models").iterdir() if (p / "config.yaml").is_file())


def test_every_agent_the_readme_lists_is_committed():
    readme = (ROOT / "models" / "README.md").read_text()
    assert {"bc", "dagger", "dagger_ppo", "ppo", "sac", "td3"} <= set(AGENTS)
    for name in AGENTS:
        assert f"| `{name}` |" in readme, name


@pytest.mark.parametrize("name", AGENTS)
def test_committed_agent_loads_and_acts_deterministically(name):
    env = LegJumpEnv()
    policy = make_policy(str(ROOT / "models" / name), env)
    obs, _ = env.reset(seed=0, options={"terrain": load_suite("mixed").terrain(0)})
    action, _ = policy.predict(obs)
    assert env.action_space.contains(action)
    np.testing.assert_array_equal(policy.predict(obs)[0], action)


@pytest.mark.slow
@pytest.mark.parametrize("name", ["td3", "dagger", "dagger_ppo"])
def test_the_best_committed_agents_still_land_on_mixed(name):
    """On the first 10 ``mixed`` terrains they succeeded on all (the comparison's 60 at 0.97
    or better): a change to the env or controller that costs them two shows here."""
    summary = evaluate(str(ROOT / "models" / name), load_suite("mixed"), 10, progress=False)
    assert summary["successes"] >= 9, summary


@pytest.mark.parametrize("name", AGENTS)
def test_committed_agent_acts_bit_for_bit_as_its_pickled_original(name):
    """The safe files (``network`` in config.yaml, ``vecnormalize.npz``) give exactly the
    actions of SB3's pickle-based load behind the pickled ``VecNormalize``."""
    import pickle

    from agents.agent_dir import load_pickled_model
    from agents.policies import SB3Policy

    agent = ROOT / "models" / name
    env = LegJumpEnv()
    with open(agent / "vecnormalize.pkl", "rb") as f:
        pickled_stats = pickle.load(f)
    model = load_pickled_model(yaml_algo(agent), agent / "model.zip", trust_pickle=True)
    original = SB3Policy(env, model.policy, pickled_stats)
    safe = make_policy(str(agent), env)
    suite = load_suite("mixed")
    for i in range(4):
        obs, _ = env.reset(seed=i, options={"terrain": suite.terrain(i)})
        np.testing.assert_array_equal(
            safe.normalizer.normalize_obs(obs), pickled_stats.normalize_obs(obs)
        )
        np.testing.assert_array_equal(safe.predict(obs)[0], original.predict(obs)[0])
    safe._numpy = original._numpy = None  # the torch forward pass too
    np.testing.assert_array_equal(safe.predict(obs)[0], original.predict(obs)[0])


def yaml_algo(agent: Path) -> str:
    import yaml

    return yaml.safe_load((agent / "config.yaml").read_text())["algo"]
