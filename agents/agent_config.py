"""Hyperparameter files of the RL algorithms (``configs/agents/{ppo,sac,td3}.yaml``).

They have the shape of rl-baselines3-zoo's: one mapping under the env id with the algorithm's
constructor keyword arguments verbatim, plus ``n_timesteps``, ``n_envs``, ``normalize`` and
``policy_kwargs``. Unlike the zoo nothing is ``eval``-ed: ``policy_kwargs`` is data
(``activation_fn`` by name), and every key is checked against the constructor's signature and
the type of its default, so a typo or a bad value is an error naming the file and the key.
"""

from __future__ import annotations

import contextlib
import inspect
import itertools
import os
import pickle
import zipfile
from collections.abc import Iterator
from dataclasses import dataclass, field, replace
from pathlib import Path
from typing import Any

from leg_env import ENV_ID
from leg_env.config import ConfigError, as_number, config_dir, load_yaml

ALGOS = ("ppo", "sac", "td3")
OFF_POLICY = ("sac", "td3")

RUN_KEYS = ("n_timesteps", "n_envs", "normalize", "policy", "policy_kwargs")
"""Keys of a hyperparameter file that are not constructor arguments (the zoo's)."""
NOISE_KEYS = ("noise_type", "noise_std")
"""The zoo's action-noise keys of the off-policy algorithms (``noise_type: normal``)."""
SET_BY_TRAINING = ("env", "verbose", "tensorboard_log", "seed", "device", "_init_setup_model")
"""Constructor arguments that ``legjump train`` sets itself."""

ACTIVATIONS = {"relu": "ReLU", "tanh": "Tanh", "elu": "ELU", "leaky_relu": "LeakyReLU"}
"""``activation_fn`` names and their ``torch.nn`` classes."""
POLICY_KWARGS = ("net_arch", "activation_fn", "log_std_init", "ortho_init", "n_critics")
UNIT_INTERVAL = ("gamma", "gae_lambda", "tau")
"""Constructor arguments in (0, 1]."""
POSITIVE = (
    "learning_rate", "n_steps", "batch_size", "n_epochs", "buffer_size", "train_freq",
    "max_grad_norm", "clip_range", "target_kl", "clip_range_vf",
)  # fmt: skip
NUMBER_OR_NULL = ("target_kl", "clip_range_vf")
"""Constructor arguments whose default is None that a file may set to a number; every other
None default (a buffer class, its kwargs, the noise object) is code, not data: null only."""
FLOAT_BYTES = 4
"""float32: SB3's buffers and torch's parameters."""
PARAMETER_COPIES = 4
"""Each trained network parameter is held four times: the weight, its gradient and Adam's two
moment estimates."""


SB3_ERRORS = (
    AssertionError, TypeError, ValueError, KeyError, EOFError, pickle.UnpicklingError,
    zipfile.BadZipFile,
)  # fmt: skip
"""What Stable-Baselines3 raises on a value it refuses (its assertions, a type error) and on a
file that is not a model of the algorithm given (truncated, another algorithm's, no zip)."""


@contextlib.contextmanager
def sb3_refusal(what: str, *more: type[BaseException]) -> Iterator[None]:
    """SB3's refusal (:data:`SB3_ERRORS` and ``more``) inside the block as a one-line error
    ``what: ...``; a :class:`ConfigError` (the project's own, already one line) goes through.

    Raises:
        ConfigError: ``what``, the exception's type and its message on one line.
    """
    try:
        yield
    except ConfigError:
        raise
    except (*SB3_ERRORS, *more) as exc:
        msg = " ".join(str(exc).split())
        raise ConfigError(f"{what}: {type(exc).__name__}: {msg}") from exc


def algo_class(algo: str) -> type:
    """The SB3 class of ``algo`` (ppo, sac, td3)."""
    if algo not in ALGOS:
        raise ConfigError(f"algo: unknown algorithm {algo!r}; valid are {list(ALGOS)}")
    import stable_baselines3 as sb3

    return getattr(sb3, algo.upper())


def constructor_defaults(algo: str) -> dict[str, Any]:
    """The keyword arguments of the algorithm's constructor that a file may set, with defaults."""
    sig = inspect.signature(algo_class(algo).__init__)
    return {
        name: p.default
        for name, p in sig.parameters.items()
        if name not in ("self", "policy", "policy_kwargs", *SET_BY_TRAINING)
        and p.kind in (p.POSITIONAL_OR_KEYWORD, p.KEYWORD_ONLY)
    }


@dataclass(frozen=True)
class AlgoConfig:
    """One algorithm's resolved hyperparameters.

    Attributes:
        algo: ppo, sac or td3.
        n_timesteps: training budget in jumps (env steps summed over workers).
        n_envs: worker envs (``auto`` in a file: the machine's cores).
        normalize: VecNormalize on observations (rewards are left as they are).
        policy: SB3 policy name (``MlpPolicy``).
        policy_kwargs: as data: ``net_arch``, ``activation_fn`` (a name), ...
        hyperparams: the other constructor keyword arguments, verbatim.
        noise_std: Gaussian action noise (off-policy algorithms), in [-1, 1] units; 0 for none.
        source: the file it came from (for messages).
    """

    algo: str
    n_timesteps: int
    n_envs: int
    normalize: bool
    policy: str = "MlpPolicy"
    policy_kwargs: dict[str, Any] = field(default_factory=dict)
    hyperparams: dict[str, Any] = field(default_factory=dict)
    noise_std: float = 0.0
    source: str = ""

    def to_zoo(self) -> dict[str, Any]:
        """The file's mapping again (what ``config.yaml`` records as resolved settings)."""
        out: dict[str, Any] = {
            "n_timesteps": self.n_timesteps,
            "n_envs": self.n_envs,
            "normalize": self.normalize,
            "policy": self.policy,
            **self.hyperparams,
            "policy_kwargs": dict(self.policy_kwargs),
        }
        if self.noise_std > 0:
            out.update(noise_type="normal", noise_std=self.noise_std)
        return out


def _check_type(key: str, value: Any, default: Any, where: str) -> Any:
    """``value`` coerced to the type of the constructor default ``default`` (a float finite;
    a None default: a number for :data:`NUMBER_OR_NULL`, else null)."""
    if default is None and value is not None:
        if key not in NUMBER_OR_NULL:
            raise ConfigError(
                f"{where}.{key}: expected null (a class or object, not data), found {value!r}"
            )
        value = as_number(value, f"{where}.{key}")
    if isinstance(default, bool):
        if not isinstance(value, bool):
            raise ConfigError(f"{where}.{key}: expected true or false, found {value!r}")
    elif isinstance(default, int):
        if isinstance(value, bool) or not isinstance(value, int):
            raise ConfigError(f"{where}.{key}: expected an integer, found {value!r}")
    elif isinstance(default, float):
        value = as_number(value, f"{where}.{key}")
    if key in POSITIVE and isinstance(value, (int, float)) and value <= 0:
        raise ConfigError(f"{where}.{key}: must be > 0, found {value!r}")
    if key in UNIT_INTERVAL and not 0 < value <= 1:
        raise ConfigError(f"{where}.{key}: must be in (0, 1], found {value!r}")
    return value


def check_policy_kwargs(value: Any, where: str) -> dict[str, Any]:
    """``policy_kwargs`` as data, checked (``where`` names it in errors)."""
    if not isinstance(value, dict):
        raise ConfigError(f"{where}: expected a mapping, found {value!r}")
    unknown = sorted(set(value) - set(POLICY_KWARGS))
    if unknown:
        raise ConfigError(
            f"{where}: unknown key(s) {unknown}; valid keys are {list(POLICY_KWARGS)}"
        )
    arch = value.get("net_arch", [64, 64])
    layers = arch.values() if isinstance(arch, dict) else [arch]
    for layer in layers:
        ok = isinstance(layer, list) and all(
            isinstance(n, int) and not isinstance(n, bool) and n > 0 for n in layer
        )
        if not ok:
            raise ConfigError(
                f"{where}.net_arch: expected a list of layer sizes > 0, found {arch!r}"
            )
    act = value.get("activation_fn", "tanh")
    if act not in ACTIVATIONS:
        raise ConfigError(
            f"{where}.activation_fn: expected one of {list(ACTIVATIONS)}, found {act!r}"
        )
    return dict(value)


def algo_config_from_dict(algo: str, data: Any, source: str) -> AlgoConfig:
    """Validate a zoo-shaped mapping (``{ENV_ID: {...}}``) for ``algo``."""
    defaults = constructor_defaults(algo)
    if not isinstance(data, dict) or set(data) != {ENV_ID}:
        found = sorted(data) if isinstance(data, dict) else data
        raise ConfigError(f"{source}: expected one top-level key {ENV_ID!r}, found {found!r}")
    body = data[ENV_ID]
    where = f"{source}: {ENV_ID}"
    if not isinstance(body, dict):
        raise ConfigError(f"{where}: expected a mapping, found {body!r}")
    valid = set(RUN_KEYS) | set(defaults) | (set(NOISE_KEYS) if algo in OFF_POLICY else set())
    unknown = sorted(set(body) - valid)
    if unknown:
        raise ConfigError(f"{where}: unknown key(s) {unknown}; valid keys are {sorted(valid)}")
    if body.get("n_envs") == "auto":
        body = {**body, "n_envs": os.cpu_count() or 1}
    for key in ("n_timesteps", "n_envs"):
        if key not in body:
            raise ConfigError(f"{where}: missing key {key!r}")
        v = body[key]
        if isinstance(v, float) and v.is_integer():
            v = int(v)
        if isinstance(v, bool) or not isinstance(v, int) or v < 1:
            raise ConfigError(f"{where}.{key}: expected an integer >= 1, found {body[key]!r}")
    normalize = body.get("normalize", False)
    if not isinstance(normalize, bool):
        raise ConfigError(f"{where}.normalize: expected true or false, found {normalize!r}")
    policy = body.get("policy", "MlpPolicy")
    if policy != "MlpPolicy":
        raise ConfigError(
            f"{where}.policy: expected 'MlpPolicy' (vector observations), found {policy!r}"
        )
    hyper = {k: _check_type(k, v, defaults[k], where) for k, v in body.items() if k in defaults}
    noise_std = 0.0
    if algo in OFF_POLICY and ("noise_type" in body or "noise_std" in body):
        if body.get("noise_type") != "normal":
            raise ConfigError(
                f"{where}.noise_type: expected 'normal', found {body.get('noise_type')!r}"
            )
        noise_std = body.get("noise_std")
        if isinstance(noise_std, bool) or not isinstance(noise_std, (int, float)) or noise_std <= 0:
            raise ConfigError(f"{where}.noise_std: expected a number > 0, found {noise_std!r}")
    return AlgoConfig(
        algo=algo,
        n_timesteps=int(body["n_timesteps"]),
        n_envs=int(body["n_envs"]),
        normalize=normalize,
        policy=policy,
        policy_kwargs=check_policy_kwargs(body.get("policy_kwargs", {}), f"{where}.policy_kwargs"),
        hyperparams=hyper,
        noise_std=float(noise_std),
        source=source,
    )


def load_algo_config(algo: str, path: str | os.PathLike | None = None) -> AlgoConfig:
    """``configs/agents/<algo>.yaml`` (or ``path``), validated."""
    algo_class(algo)
    path = Path(path) if path is not None else config_dir() / "agents" / f"{algo}.yaml"
    return algo_config_from_dict(algo, load_yaml(path), str(path))


def timestep_unit(config: AlgoConfig) -> int:
    """The jumps that SB3 collects between two checks of the budget: PPO's rollout,
    ``n_steps`` × ``n_envs``; for SAC and TD3 a step of every env, ``train_freq`` times."""
    h = constructor_defaults(config.algo) | config.hyperparams
    if config.algo == "ppo":
        return h["n_steps"] * config.n_envs
    return h["train_freq"] * config.n_envs  # an integer: the file's is checked as one


def rounded_budget(config: AlgoConfig) -> AlgoConfig:
    """``config`` with ``n_timesteps`` rounded up to a whole :func:`timestep_unit` (what SB3
    trains anyway)."""
    unit = timestep_unit(config)
    return replace(config, n_timesteps=-(-config.n_timesteps // unit) * unit)


def _mlp_parameters(sizes: list[int]) -> int:
    """Weights and biases of a fully connected network with these layer sizes."""
    return sum((a + 1) * b for a, b in itertools.pairwise(sizes))


def memory_bytes(config: AlgoConfig, obs_dim: int, act_dim: int) -> dict[str, int]:
    """A lower bound on what SB3 allocates for ``config``, in bytes: its buffer (PPO's rollout
    buffer, ``n_steps`` × ``n_envs`` jumps of observation, action and six scalars; the replay
    buffer of SAC and TD3, ``buffer_size`` jumps of two observations, action and three
    scalars) and its trained networks (actor and critics, without target copies)."""
    arch = config.policy_kwargs.get("net_arch", [64, 64])
    pi = arch.get("pi", []) if isinstance(arch, dict) else arch
    qf = (arch.get("vf" if config.algo == "ppo" else "qf", []) if isinstance(arch, dict)
          else arch)  # fmt: skip
    h = constructor_defaults(config.algo) | config.hyperparams
    if config.algo == "ppo":
        rows, width = h["n_steps"] * config.n_envs, obs_dim + act_dim + 6
        nets = _mlp_parameters([obs_dim, *pi, act_dim]) + _mlp_parameters([obs_dim, *qf, 1])
    else:
        obs = 1 if h["optimize_memory_usage"] else 2
        rows, width = h["buffer_size"], obs * obs_dim + act_dim + 3
        critics = config.policy_kwargs.get("n_critics", 2)
        heads = 2 if config.algo == "sac" else 1  # SAC: mean and log std
        nets = _mlp_parameters([obs_dim, *pi, heads * act_dim])
        nets += critics * _mlp_parameters([obs_dim + act_dim, *qf, 1])
    return {"buffer": rows * width * FLOAT_BYTES, "networks": nets * PARAMETER_COPIES * FLOAT_BYTES}


def machine_memory() -> int:
    """This machine's physical memory, in bytes."""
    return os.sysconf("SC_PAGE_SIZE") * os.sysconf("SC_PHYS_PAGES")


def check_memory(config: AlgoConfig, obs_dim: int, act_dim: int, limit: int | None = None):
    """Refuse ``config`` before anything is allocated when :func:`memory_bytes` exceeds
    ``limit`` bytes (default: the machine's memory, where the allocation would fail or the
    system kill the run).

    Raises:
        ConfigError: naming the file, the keys that size the memory and the amounts.
    """
    limit = machine_memory() if limit is None else limit
    need = memory_bytes(config, obs_dim, act_dim)
    if sum(need.values()) <= limit:
        return
    size = ("n_steps", "n_envs") if config.algo == "ppo" else ("buffer_size",)
    given = {k: config.hyperparams.get(k, getattr(config, k, None)) for k in size}
    raise ConfigError(
        f"{config.source}: {ENV_ID}: needs at least {_gib(sum(need.values()))} (buffer "
        f"{_gib(need['buffer'])} from {given}, networks {_gib(need['networks'])} from "
        f"policy_kwargs.net_arch {config.policy_kwargs.get('net_arch', [64, 64])}), more than "
        f"{_gib(limit)} of memory"
    )


def _gib(n: int) -> str:
    return f"{n / 2**30:.3g} GiB"


def model_kwargs(config: AlgoConfig, n_actions: int) -> dict[str, Any]:
    """Constructor keyword arguments for SB3: the hyperparameters, ``policy_kwargs`` with the
    activation as a torch class, and the action noise object."""
    import numpy as np
    from stable_baselines3.common.noise import NormalActionNoise

    pk = policy_kwargs_objects(config.policy_kwargs)
    kwargs = {**config.hyperparams, "policy_kwargs": pk}
    if config.noise_std > 0:
        kwargs["action_noise"] = NormalActionNoise(
            np.zeros(n_actions), np.full(n_actions, config.noise_std)
        )
    return kwargs


def policy_kwargs_objects(policy_kwargs: dict[str, Any]) -> dict[str, Any]:
    """``policy_kwargs`` as SB3 takes them: ``activation_fn`` as its ``torch.nn`` class."""
    import torch

    pk = dict(policy_kwargs)
    if "activation_fn" in pk:
        pk["activation_fn"] = getattr(torch.nn, ACTIVATIONS[pk["activation_fn"]])
    return pk


def activation_name(cls: type) -> str:
    """The ``activation_fn`` name of a ``torch.nn`` activation class."""
    names = [name for name, torch_name in ACTIVATIONS.items() if torch_name == cls.__name__]
    if not names:
        raise ConfigError(f"activation_fn: {cls.__name__} is none of {list(ACTIVATIONS)}")
    return names[0]
