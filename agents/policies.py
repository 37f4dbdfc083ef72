"""Policies that ``legjump evaluate`` can run, all with SB3's ``predict`` convention.

``make_policy(spec, env)`` understands:

* ``random`` — uniform samples from the env's action box (seeded by the episode);
* ``planner`` / ``planner:replan`` / ``planner:open_loop`` — the MIQCP expert
  (:class:`planners.policy.PlannerPolicy`);
* ``ppo:PATH.zip``, ``sac:PATH.zip``, ``td3:PATH.zip`` … — a Stable-Baselines3 checkpoint
  trained on :func:`leg_env.wrappers.normalize_action` actions;
* ``DIR`` — an output directory of ``legjump train`` or ``legjump imitate``
  (:mod:`agents.agent_dir`): its ``config.yaml`` names the algorithm, and its
  ``vecnormalize.pkl`` normalises the observations as in training.
"""

from __future__ import annotations

from pathlib import Path
from typing import Any, Protocol

import gymnasium as gym
import numpy as np


class PolicyPredictor(Protocol):
    """SB3's calling convention (``stable_baselines3.common.type_aliases.PolicyPredictor``)."""

    def predict(
        self,
        observation: np.ndarray,
        state: tuple[np.ndarray, ...] | None = None,
        episode_start: np.ndarray | None = None,
        deterministic: bool = False,
    ) -> tuple[np.ndarray, tuple[np.ndarray, ...] | None]: ...


class RandomPolicy:
    """Uniform random jump actions from the env's (physical) action box."""

    def __init__(self, env: gym.Env, seed: int = 0) -> None:
        self.space = env.unwrapped.action_space
        self.rng = np.random.default_rng(seed)

    def reseed(self, seed: int) -> None:
        self.rng = np.random.default_rng(seed)

    def predict(self, observation, state=None, episode_start=None, deterministic=False):
        low, high = self.space.low, self.space.high
        return (low + (high - low) * self.rng.random(low.shape)).astype(np.float32), state


class SB3Policy:
    """A Stable-Baselines3 model trained in [-1, 1]; its actions are mapped to physical units.

    Args:
        env: the env it acts in (its action box gives the physical units).
        algo: SB3 algorithm name (ppo, sac, td3).
        path: the model's ``.zip``.
        normalizer: a saved ``VecNormalize`` whose ``normalize_obs`` the model was trained
            behind, or None.
    """

    def __init__(self, env: gym.Env, algo: str, path: str, normalizer: Any = None) -> None:
        import stable_baselines3 as sb3

        name = algo.upper()
        if not hasattr(sb3, name):
            raise ValueError(f"policy: unknown SB3 algorithm {algo!r}; e.g. ppo, sac, td3")
        import torch

        # one observation at a time: torch's thread pool only adds overhead (a 256x256 MLP's
        # decision took 21 ms on two threads of a busy 2-core machine, 1 ms on one)
        torch.set_num_threads(1)
        self.model = getattr(sb3, name).load(path, device="cpu")
        self.model.policy.set_training_mode(False)
        self.normalizer = normalizer
        space = env.unwrapped.action_space
        self.low, self.high = space.low, space.high

    def predict(self, observation, state=None, episode_start=None, deterministic=True):
        observation = np.asarray(observation, dtype=np.float32)
        shape = self.model.observation_space.shape
        if observation.shape != shape:
            raise ValueError(
                f"observation: the agent expects shape {shape} (one LegJump-v0 observation), "
                f"found {observation.shape}"
            )
        if self.normalizer is not None:
            observation = self.normalizer.normalize_obs(observation).astype(np.float32)
        import torch

        # the policy's forward pass without SB3 predict's per-call checks and conversions
        # (0.6 ms of a 1 ms decision); the observation's shape is checked above
        with torch.no_grad():
            x = torch.as_tensor(observation[None])
            a = self.model.policy._predict(x, deterministic=deterministic).numpy()[0]
        a = np.clip(a, -1.0, 1.0)  # the [-1, 1] box of the normalized env, as SB3 does
        return (self.low + (a + 1.0) * 0.5 * (self.high - self.low)).astype(np.float32), state


def make_policy(spec: str, env: gym.Env, **options: Any) -> PolicyPredictor:
    """Build the policy named by ``spec`` for ``env`` (see the module docstring)."""
    kind, _, arg = spec.partition(":")
    if Path(spec).is_dir() or (not arg and "/" in spec):
        from agents.agent_dir import VECNORMALIZE_FILE, load_obs_normalizer, read_agent_dir

        agent = read_agent_dir(spec)  # raises, naming the directory, if it is not one
        vn = agent.path / VECNORMALIZE_FILE
        normalizer = load_obs_normalizer(vn) if agent.normalize else None
        return SB3Policy(env, agent.algo, str(agent.model_path), normalizer)
    if kind == "random":
        return RandomPolicy(env, **options)
    if kind == "planner":
        from planners.policy import PlannerPolicy

        return PlannerPolicy(env, mode=arg or "replan", **options)
    if arg.endswith(".zip") or arg:
        return SB3Policy(env, kind, arg)
    raise ValueError(
        f"policy: unknown spec {spec!r}; use random, planner[:replan|:open_loop] or "
        f"ALGO:PATH.zip (e.g. ppo:models/ppo/model.zip) or an agent directory (models/ppo)"
    )
