"""Policies that ``legjump evaluate`` can run, all with SB3's ``predict`` convention.

``make_policy(spec, env)`` understands:

* ``random`` — uniform samples from the env's action box (seeded by the episode);
* ``planner`` / ``planner:replan`` / ``planner:open_loop`` — the MIQCP expert
  (:class:`planners.policy.PlannerPolicy`);
* ``nlp`` / ``nlp:zeros`` / ``nlp:heuristic`` / ``nlp:miqcp`` — the same policy replanning with
  the paper's NLP from that initial guess (default heuristic; :mod:`planners.nlp`);
* ``ppo:PATH.zip``, ``sac:PATH.zip``, ``td3:PATH.zip`` … — a Stable-Baselines3 checkpoint
  trained on :func:`leg_env.wrappers.normalize_action` actions, read by SB3's pickle-based
  ``load``: only with ``trust_pickle=True``;
* ``DIR`` — an output directory of ``legjump train`` or ``legjump imitate``
  (:mod:`agents.agent_dir`, loaded without unpickling): its ``config.yaml`` names the
  algorithm and the network, and its ``vecnormalize.npz`` normalises the observations as in
  training; ``DIR/best_model.zip`` or a checkpoint ``DIR/checkpoints/rl_model_N_steps.zip``
  loads that model instead, with the statistics saved beside it.
"""

from __future__ import annotations

from pathlib import Path
from typing import Any

import gymnasium as gym
import numpy as np

from agents.numpy_policy import matches_torch, numpy_actor
from leg_env.episode import PolicyPredictor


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
    """A Stable-Baselines3 policy trained in [-1, 1]; its actions are mapped to physical units.

    Args:
        env: the env it acts in (its action box gives the physical units).
        policy: the SB3 policy (a ``BasePolicy``, weights loaded).
        normalizer: the observation statistics (:class:`agents.agent_dir.ObsStats`) the policy
            was trained behind, or None.
    """

    def __init__(self, env: gym.Env, policy: Any, normalizer: Any = None) -> None:
        import torch

        # one observation at a time: torch's thread pool only adds overhead
        torch.set_num_threads(1)
        self.policy = policy
        self.policy.set_training_mode(False)
        self.normalizer = normalizer
        forward = numpy_actor(policy)
        ok = forward is not None and matches_torch(policy, forward, policy.observation_space)
        self._numpy = forward if ok else None
        """The deterministic action as a numpy forward pass (checked against torch), or None."""
        space = env.unwrapped.action_space
        self.low, self.high = space.low, space.high

    def predict(self, observation, state=None, episode_start=None, deterministic=True):
        observation = np.asarray(observation, dtype=np.float32)
        shape = self.policy.observation_space.shape
        if observation.shape != shape:
            raise ValueError(
                f"observation: the agent expects shape {shape} (one LegJump-v3 observation), "
                f"found {observation.shape}"
            )
        if self.normalizer is not None:
            observation = self.normalizer.normalize_obs(observation).astype(np.float32)
        if deterministic and self._numpy is not None:
            a = np.clip(self._numpy(observation), -1.0, 1.0)
            return (self.low + (a + 1.0) * 0.5 * (self.high - self.low)).astype(np.float32), state
        import torch

        # the policy's forward pass without SB3 predict's per-call checks and conversions (most
        # of a decision's time); the observation's shape is checked above
        with torch.no_grad():
            x = torch.as_tensor(observation[None])
            a = self.policy._predict(x, deterministic=deterministic).numpy()[0]
        a = np.clip(a, -1.0, 1.0)  # the [-1, 1] box of the normalized env, as SB3 does
        return (self.low + (a + 1.0) * 0.5 * (self.high - self.low)).astype(np.float32), state


SB3_ALGOS = ("a2c", "ddpg", "dqn", "ppo", "sac", "td3")
"""Stable-Baselines3 algorithms whose checkpoints ``ALGO:PATH.zip`` loads."""


def _is_agent_dir(spec: str) -> bool:
    """A directory, or a path without ``ALGO:`` (an agent directory or a model file in one)."""
    return Path(spec).is_dir() or (":" not in spec and "/" in spec)


def check_policy_spec(spec: str, trust_pickle: bool = False) -> None:
    """Check ``spec`` without building anything (see the module docstring).

    Raises:
        ValueError: naming the spec and what is wrong: an unknown kind or planner mode, a
            suffix on ``random``, an unknown algorithm, a checkpoint that is not a file or is
            not trusted (``trust_pickle``), or a directory that is not an agent's output or
            holds pickles only.
    """
    from planners.policy import MODES

    if _is_agent_dir(spec):
        from agents.agent_dir import read_agent_dir

        read_agent_dir(spec, trust_pickle)  # raises, naming the directory, if it is not one
        return
    kind, sep, arg = spec.partition(":")
    if kind == "random":
        if sep:
            raise ValueError(f"policy {spec!r}: random takes no argument")
        return
    if kind == "planner":
        if sep and arg not in MODES:
            raise ValueError(f"policy {spec!r}: unknown planner mode {arg!r}; use {list(MODES)}")
        return
    if kind == "nlp":
        from planners.nlp.initial import INITS

        if sep and arg not in INITS:
            raise ValueError(f"policy {spec!r}: unknown NLP init {arg!r}; use {list(INITS)}")
        return
    if not sep or not arg:
        raise ValueError(
            f"policy: unknown spec {spec!r}; use random, planner[:replan|:open_loop], "
            f"nlp[:zeros|:heuristic|:miqcp], "
            f"ALGO:PATH.zip (with --trust-pickle) or an agent directory (models/ppo)"
        )
    if kind.lower() not in SB3_ALGOS:
        raise ValueError(f"policy {spec!r}: unknown SB3 algorithm {kind!r}; use {list(SB3_ALGOS)}")
    if not (Path(arg).is_file() or Path(f"{arg}.zip").is_file()):  # SB3 adds a missing .zip
        raise ValueError(f"policy {spec!r}: no checkpoint file {arg!r}")
    if not trust_pickle:
        raise ValueError(
            f"policy {spec!r}: SB3's load unpickles the checkpoint, which can run code; pass "
            f"--trust-pickle if you trust it, or give its agent directory"
        )


def make_policy(
    spec: str, env: gym.Env, trust_pickle: bool = False, **options: Any
) -> PolicyPredictor:
    """Build the policy named by ``spec`` for ``env`` (see the module docstring); pickle-based
    files load only with ``trust_pickle``."""
    check_policy_spec(spec, trust_pickle)
    kind, _, arg = spec.partition(":")
    if _is_agent_dir(spec):
        from agents.agent_dir import (
            build_policy,
            load_network,
            load_obs_normalizer,
            read_agent_dir,
            set_weights,
        )

        agent = read_agent_dir(spec, trust_pickle)
        normalizer = load_obs_normalizer(agent, trust_pickle) if agent.normalize else None
        network, weights = load_network(agent, trust_pickle)
        unit = gym.spaces.Box(-1.0, 1.0, env.action_space.shape, np.float32)  # normalize_action's
        policy = build_policy(agent.algo, network, env.observation_space, unit)
        set_weights(policy, weights, agent.model_path)
        return SB3Policy(env, policy, normalizer)
    if kind == "random":
        return RandomPolicy(env, **options)
    if kind == "planner":
        from planners.policy import PlannerPolicy

        return PlannerPolicy(env, mode=arg or "replan", **options)
    if kind == "nlp":
        from planners.policy import PlannerPolicy

        return PlannerPolicy(env, planner="nlp", nlp_init=arg or "heuristic", **options)
    from agents.agent_dir import load_pickled_model

    return SB3Policy(env, load_pickled_model(kind.lower(), arg, trust_pickle).policy)
