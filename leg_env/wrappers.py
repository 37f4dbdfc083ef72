"""Wrappers that adapt ``LegJump-v3`` for learning agents."""

from __future__ import annotations

import gymnasium as gym
import numpy as np


def normalize_action(env: gym.Env) -> gym.Env:
    """Expose the physical action box as float32 ``[-1, 1]`` (what SB3 expects), mapped
    affinely onto the env's bounds by Gymnasium's ``RescaleAction``."""
    return gym.wrappers.RescaleAction(
        env,
        np.full(env.action_space.shape, -1.0, np.float32),
        np.full(env.action_space.shape, 1.0, np.float32),
    )
