"""The deterministic action of a Stable-Baselines3 MLP policy as a numpy forward pass.

One decision per jump is a single observation through a small MLP; torch's per-call overhead
(tensors, autograd guards, module dispatch) is most of its cost, and numpy's matrix products
on the copied weights are the same maths. :func:`numpy_actor` reads the layers of the policy
kinds legjump trains (PPO/A2C ``ActorCriticPolicy`` with a Gaussian head, SAC's and TD3's
actors) and returns None for anything else, which then keeps torch. The caller checks the
result against torch once (:func:`matches_torch`) before using it.
"""

from __future__ import annotations

from collections.abc import Callable

import numpy as np

Layers = list[Callable[[np.ndarray], np.ndarray]]


def _activation(module) -> Callable[[np.ndarray], np.ndarray] | None:
    name = type(module).__name__
    return {
        "Tanh": np.tanh,
        "ReLU": lambda x: np.maximum(x, 0.0),
        "ELU": lambda x: np.where(x > 0, x, np.expm1(np.minimum(x, 0.0))),
        "Identity": lambda x: x,
    }.get(name)


def _layers(modules) -> Layers | None:
    """numpy functions of a sequence of Linear and activation modules, or None."""
    out: Layers = []
    for module in modules:
        if type(module).__name__ == "Linear":
            w = module.weight.detach().cpu().numpy().astype(np.float64).T
            b = module.bias.detach().cpu().numpy().astype(np.float64)
            out.append(lambda x, w=w, b=b: x @ w + b)
        elif (fn := _activation(module)) is not None:
            out.append(fn)
        else:
            return None
    return out


def numpy_actor(policy) -> Callable[[np.ndarray], np.ndarray] | None:
    """observation (flat, float) → deterministic action in the policy's [-1, 1] box, or None
    where the policy is not one of the MLP kinds read here."""
    kind = type(policy).__name__
    if (
        kind == "ActorCriticPolicy"
        and type(policy.action_dist).__name__ == "DiagGaussianDistribution"
    ):
        if (
            policy.squash_output
            or type(policy.pi_features_extractor).__name__ != "FlattenExtractor"
        ):
            return None
        layers = _layers([*policy.mlp_extractor.policy_net, policy.action_net])
    elif kind == "SACPolicy":
        actor = policy.actor
        if actor.use_sde:
            return None
        layers = _layers([*actor.latent_pi, actor.mu])
        if layers is not None:
            layers.append(np.tanh)
    elif kind == "TD3Policy":
        layers = _layers(list(policy.actor.mu))
    else:
        return None
    if layers is None:
        return None

    def forward(observation: np.ndarray) -> np.ndarray:
        x = np.asarray(observation, dtype=np.float64).ravel()
        for layer in layers:
            x = layer(x)
        return x

    return forward


def matches_torch(policy, forward, observation_space, seed: int = 0, tol: float = 1e-5) -> bool:
    """Whether ``forward`` gives the policy's own deterministic actions (within ``tol``) on
    observations drawn around the space's finite part."""
    import torch

    rng = np.random.default_rng(seed)
    low = np.nan_to_num(observation_space.low, neginf=-3.0, posinf=3.0).clip(-3, 3)
    high = np.nan_to_num(observation_space.high, neginf=-3.0, posinf=3.0).clip(-3, 3)
    obs = rng.uniform(low, high, size=(8, *observation_space.shape)).astype(np.float32)
    with torch.no_grad():
        ref = policy._predict(torch.as_tensor(obs), deterministic=True).numpy()
    ours = np.array([forward(o) for o in obs])
    return bool(np.allclose(ours, ref, atol=tol, rtol=0.0))
