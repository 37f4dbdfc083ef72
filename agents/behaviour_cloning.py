"""Behaviour cloning: regress an SB3 PPO policy's mean action onto the expert's labels.

The learner is the network of an SB3 PPO ``MlpPolicy`` (``configs/agents/ppo.yaml``'s
``policy_kwargs``); the fit minimises the mean squared error in [-1, 1] action units behind
observation statistics of a ``VecNormalize`` (saved as plain arrays), so the result is an
ordinary agent directory: ``evaluate --policy DIR`` runs it, and ``train --init DIR``
fine-tunes it with PPO.
"""

from __future__ import annotations

from pathlib import Path
from typing import Any

import numpy as np

from agents.agent_config import load_algo_config, model_kwargs
from agents.agent_dir import (
    MODEL_FILE,
    VECNORMALIZE_FILE,
    network_of,
    save_obs_normalizer,
    write_config,
)
from agents.expert_data import LabelledData
from agents.imitation_config import BCConfig
from agents.threads import torch_threads
from leg_env import ENV_ID
from leg_env.env import LegJumpEnv


def _dummy_venv():
    from stable_baselines3.common.vec_env import DummyVecEnv

    from leg_env.wrappers import normalize_action

    return DummyVecEnv([lambda: normalize_action(LegJumpEnv())])


def new_learner(seed: int, log_std_init: float):
    """An untrained PPO model with ``configs/agents/ppo.yaml``'s network (on CPU)."""
    from stable_baselines3 import PPO

    ppo = load_algo_config("ppo")
    kwargs = model_kwargs(ppo, 10)
    kwargs["policy_kwargs"]["log_std_init"] = log_std_init
    return PPO(ppo.policy, _dummy_venv(), seed=seed, device="cpu", verbose=0, **kwargs)


def observation_normalizer(obs: np.ndarray):
    """A frozen ``VecNormalize`` holding the mean and variance of ``obs`` (what the learner's
    input is scaled by, in training and whenever the agent is loaded)."""
    from stable_baselines3.common.vec_env import VecNormalize

    vn = VecNormalize(_dummy_venv(), training=False, norm_obs=True, norm_reward=False)
    vn.obs_rms.mean = obs.mean(axis=0).astype(np.float64)
    vn.obs_rms.var = obs.var(axis=0).astype(np.float64)
    vn.obs_rms.count = float(len(obs))
    return vn


def mean_action(model, x):
    """The policy's deterministic action (its Gaussian's mean, before SB3's clip) for
    normalised observations ``x`` (a torch tensor)."""
    return model.policy.get_distribution(x).distribution.mean


def validation_split(data: LabelledData, fraction: float, seed: int) -> tuple[np.ndarray, ...]:
    """Row masks (train, validation) of the labelled rows, split by whole episodes."""
    rng = np.random.default_rng(seed)
    episodes = np.unique(data.episode)
    n_val = max(1, round(fraction * len(episodes)))
    val_eps = rng.permutation(episodes)[:n_val]
    val = np.isin(data.episode, val_eps) & data.has_plan
    return data.has_plan & ~val, val


def fit_bc(data: LabelledData, config: BCConfig, seed: int) -> tuple[Any, Any, dict[str, float]]:
    """Behaviour cloning of the labelled rows of ``data``.

    Returns:
        (the SB3 model, its observation normaliser, losses): ``untrained_val_mse`` (the fresh
        network's validation error), ``val_mse`` and ``train_mse`` of the kept weights, and
        ``best_epoch``; errors are mean squared in [-1, 1] action units.
    """
    train_rows, val_rows = validation_split(data, config.validation_fraction, seed)
    if not train_rows.any() or not val_rows.any():
        raise ValueError(
            f"the data set has {int(data.has_plan.sum())} labelled states in "
            f"{len(data.success)} episodes: too few to fit and validate (use more --episodes)"
        )
    with torch_threads():
        return _fit(data, config, seed, train_rows, val_rows)


def _fit(data: LabelledData, config: BCConfig, seed: int, train_rows, val_rows):
    import torch

    normalizer = observation_normalizer(data.obs[train_rows])
    x = torch.as_tensor(normalizer.normalize_obs(data.obs).astype(np.float32))
    y = torch.as_tensor(data.actions)
    xt, yt, xv, yv = x[train_rows], y[train_rows], x[val_rows], y[val_rows]
    model = new_learner(seed, config.log_std_init)
    policy = model.policy
    torch.manual_seed(seed)
    opt = torch.optim.Adam(policy.parameters(), lr=config.learning_rate)
    gen = torch.Generator().manual_seed(seed)

    def val_mse() -> float:
        with torch.no_grad():
            return float(torch.mean((mean_action(model, xv) - yv) ** 2))

    untrained = val_mse()
    best = (untrained, 0, {k: v.clone() for k, v in policy.state_dict().items()})
    for epoch in range(1, config.epochs + 1):
        order = torch.randperm(len(xt), generator=gen)
        for start in range(0, len(xt), config.batch_size):
            idx = order[start : start + config.batch_size]
            loss = torch.mean((mean_action(model, xt[idx]) - yt[idx]) ** 2)
            opt.zero_grad()
            loss.backward()
            opt.step()
        v = val_mse()
        if v < best[0]:
            best = (v, epoch, {k: t.clone() for k, t in policy.state_dict().items()})
    policy.load_state_dict(best[2])
    with torch.no_grad():
        train_mse = float(torch.mean((mean_action(model, xt) - yt) ** 2))
    losses = {
        "untrained_val_mse": untrained,
        "val_mse": best[0],
        "train_mse": train_mse,
        "best_epoch": best[1],
    }
    return model, normalizer, losses


def save_learner(out: Path, model, normalizer, config: dict[str, Any]) -> Path:
    """An agent directory: ``model.zip``, ``vecnormalize.npz``, ``config.yaml`` (with the env
    version it learned on and the ``network`` record that rebuilds the policy)."""
    out.mkdir(parents=True, exist_ok=True)
    model.save(out / MODEL_FILE)
    save_obs_normalizer(normalizer, out / VECNORMALIZE_FILE)
    head = {"algo": "ppo", "env_id": ENV_ID, "normalize": True, "network": network_of(model)}
    write_config(out, {**head, **config})
    return out
