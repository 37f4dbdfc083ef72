"""Policies that ``legjump evaluate`` can run, all with SB3's ``predict`` convention.

``make_policy(spec, env)`` understands:

* ``random`` — uniform samples from the env's action box (seeded by the episode);
* ``planner`` / ``planner:replan`` / ``planner:open_loop`` — the MIQCP expert
  (:class:`planners.policy.PlannerPolicy`);
* ``ppo:PATH.zip``, ``sac:PATH.zip``, ``td3:PATH.zip`` … — a Stable-Baselines3 checkpoint
  trained on :func:`leg_env.wrappers.normalize_action` actions.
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
    """A Stable-Baselines3 model trained in [-1, 1]; its actions are mapped to physical units."""

    def __init__(self, env: gym.Env, algo: str, path: str) -> None:
        import stable_baselines3 as sb3

        self.model = getattr(sb3, algo.upper()).load(path, device="cpu")
        space = env.unwrapped.action_space
        self.low, self.high = space.low, space.high

    def predict(self, observation, state=None, episode_start=None, deterministic=True):
        a, state = self.model.predict(observation, state, episode_start, deterministic)
        a = np.clip(a, -1.0, 1.0)  # the [-1, 1] box of the normalized env, as SB3 does
        return (self.low + (a + 1.0) * 0.5 * (self.high - self.low)).astype(np.float32), state


SB3_ALGOS = ("a2c", "ddpg", "dqn", "ppo", "sac", "td3")
"""Stable-Baselines3 algorithms whose checkpoints ``ALGO:PATH.zip`` loads."""


def check_policy_spec(spec: str) -> None:
    """Check ``spec`` without building anything (see the module docstring).

    Raises:
        ValueError: naming the spec and what is wrong: an unknown kind or planner mode, a
            suffix on ``random``, an unknown algorithm, or a checkpoint that is not a file.
    """
    from planners.policy import MODES

    kind, sep, arg = spec.partition(":")
    if kind == "random":
        if sep:
            raise ValueError(f"policy {spec!r}: random takes no argument")
        return
    if kind == "planner":
        if sep and arg not in MODES:
            raise ValueError(f"policy {spec!r}: unknown planner mode {arg!r}; use {list(MODES)}")
        return
    if not sep or not arg:
        raise ValueError(
            f"policy: unknown spec {spec!r}; use random, planner[:replan|:open_loop] or "
            f"ALGO:PATH.zip (e.g. ppo:models/ppo.zip)"
        )
    if kind.lower() not in SB3_ALGOS:
        raise ValueError(f"policy {spec!r}: unknown SB3 algorithm {kind!r}; use {list(SB3_ALGOS)}")
    if not (Path(arg).is_file() or Path(f"{arg}.zip").is_file()):  # SB3 adds a missing .zip
        raise ValueError(f"policy {spec!r}: no checkpoint file {arg!r}")


def make_policy(spec: str, env: gym.Env, **options: Any) -> PolicyPredictor:
    """Build the policy named by ``spec`` for ``env`` (see the module docstring)."""
    check_policy_spec(spec)
    kind, _, arg = spec.partition(":")
    if kind == "random":
        return RandomPolicy(env, **options)
    if kind == "planner":
        from planners.policy import PlannerPolicy

        return PlannerPolicy(env, mode=arg or "replan", **options)
    return SB3Policy(env, kind, arg)
