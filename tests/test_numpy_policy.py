"""agents.numpy_policy: SB3 MLP actors as numpy forward passes, the same actions as torch."""

import gymnasium as gym
import numpy as np
import pytest
import stable_baselines3 as sb3
import torch

import leg_env  # noqa: F401  (registers LegJump-v3)
from agents.numpy_policy import matches_torch, numpy_actor
from agents.policies import SB3Policy
from leg_env.wrappers import normalize_action


@pytest.fixture(scope="module")
def env():
    return normalize_action(gym.make("LegJump-v3"))


@pytest.mark.parametrize(
    ("algo", "kwargs"),
    [
        ("PPO", {"policy_kwargs": {"net_arch": [32, 16]}}),
        ("PPO", {"policy_kwargs": {"net_arch": [8], "activation_fn": torch.nn.ReLU}}),
        ("SAC", {"policy_kwargs": {"net_arch": [16, 16]}}),
        ("TD3", {"policy_kwargs": {"net_arch": [16]}}),
    ],
)
def test_numpy_actor_gives_torchs_deterministic_actions(env, algo, kwargs):
    model = getattr(sb3, algo)("MlpPolicy", env, seed=0, device="cpu", **kwargs)
    forward = numpy_actor(model.policy)
    assert forward is not None
    assert matches_torch(model.policy, forward, model.observation_space, seed=1)
    broken = lambda o: forward(o) + 1e-3  # noqa: E731
    assert not matches_torch(model.policy, broken, model.observation_space, seed=1)


def test_policies_it_does_not_read_keep_torch(env):
    sde = sb3.SAC("MlpPolicy", env, use_sde=True, seed=0, device="cpu")
    assert numpy_actor(sde.policy) is None
    squashed = sb3.PPO("MlpPolicy", env, use_sde=True, seed=0, device="cpu")
    assert numpy_actor(squashed.policy) is None  # a gSDE head, not the Gaussian one


def test_sb3_policy_acts_through_numpy_with_torchs_actions(env, tmp_path):
    model = sb3.PPO("MlpPolicy", env, seed=0, device="cpu", policy_kwargs={"net_arch": [16]})
    policy = SB3Policy(env, model.policy)
    assert policy._numpy is not None
    obs, _ = env.reset(seed=3)
    fast, _ = policy.predict(obs)
    policy._numpy = None
    slow, _ = policy.predict(obs)
    assert fast.dtype == slow.dtype == np.float32
    assert np.allclose(fast, slow, atol=1e-4)  # N and m: float64 against torch's float32
