"""An agent's output directory (docs/design.md "Agent directories"): writing ``config.yaml`` with
the run's provenance, and reading a directory back as a policy without running code from it.

``legjump train`` and ``legjump imitate`` both write ``model.zip`` (SB3), ``config.yaml`` and,
where observations are normalised, ``vecnormalize.npz``. ``config.yaml`` names the SB3
algorithm (``algo``), the policy network (``network``: SB3 policy name, ``policy_kwargs`` as
data, ``use_sde``) and whether the statistics apply (``normalize``); everything else in it is
the record of how the agent was made, beginning with ``env_id``, the env version it was trained
on (:data:`leg_env.ENV_ID` at the time). An agent of another version than this code's loads
with an :class:`EnvVersionWarning` naming both; a ``config.yaml`` without ``env_id`` predates
the field and counts as ``LegJump-v0``.

Loading is safe by default: the network is rebuilt from ``network`` and only the policy's
weights are read from ``model.zip`` (its ``.pth`` members, by SB3's ``load_from_zip_file``
without the ``data`` member, i.e. ``torch.load(weights_only=True)``); the statistics are plain
arrays (``numpy.load(allow_pickle=False)``). SB3's own ``load`` (which unpickles parts of
``data``) and an older ``vecnormalize.pkl`` can run any code the file holds, so they are used
only with ``trust_pickle=True`` (``--trust-pickle``), with a one-line warning.
"""

from __future__ import annotations

import pickle
import platform
import re
import subprocess
import sys
import warnings
import zipfile
from dataclasses import dataclass
from importlib import metadata
from pathlib import Path
from typing import Any

import numpy as np
import yaml

from agents.agent_config import (
    ALGOS,
    activation_name,
    algo_class,
    check_policy_kwargs,
    policy_kwargs_objects,
)
from leg_env import ENV_ID
from leg_env.config import ConfigError, bundled_dir

CONFIG_FILE = "config.yaml"
MODEL_FILE = "model.zip"
BEST_MODEL_FILE = "best_model.zip"
VECNORMALIZE_FILE = "vecnormalize.npz"
BEST_VECNORMALIZE_FILE = "best_vecnormalize.npz"
PICKLE_SUFFIX = ".pkl"
"""SB3's ``VecNormalize.save`` format, which older directories hold: read only when trusted."""
TRUST_PICKLE_HELP = (
    "also load pickle-based files (an SB3 zip from elsewhere through SB3's load, an old "
    "vecnormalize.pkl): unpickling can run any code the file holds, so only for files you trust"
)
PACKAGES = ("stable-baselines3", "torch", "gymnasium", "mujoco", "numpy", "legjump")
UNRECORDED_ENV_ID = "LegJump-v0"
"""The env of a ``config.yaml`` without ``env_id``: written before agent directories kept it."""


class EnvVersionWarning(UserWarning):
    """An agent trained on another version of the env than the one this code runs: its policy
    acts on dynamics or observations it did not learn."""


_VERSION_WARNED: set[str] = set()
"""The records (``config.yaml`` as data) warned of in this process: an agent is read several
times on its way to an evaluation (checked, test-loaded, shipped, a copy loaded), once is
enough; Python's own once-per-location registry forgets whenever a filter is added."""


def trained_env_id(cfg: dict[str, Any], where: str) -> str:
    """The env id an agent's ``config.yaml`` (read from ``where``) records, with an
    :class:`EnvVersionWarning` (once per record and process) when it is not
    :data:`leg_env.ENV_ID`.

    Raises:
        ConfigError: naming ``where`` and the value, if ``env_id`` is not a LegJump id.
    """
    env_id = cfg.get("env_id", UNRECORDED_ENV_ID)
    family = ENV_ID.rpartition("-v")[0]
    if not (isinstance(env_id, str) and re.fullmatch(rf"{family}-v\d+", env_id)):
        raise ConfigError(f"{where}: env_id: expected {family}-vN, found {env_id!r}")
    record = yaml.safe_dump(cfg)
    if env_id != ENV_ID and record not in _VERSION_WARNED:
        _VERSION_WARNED.add(record)
        why = "" if "env_id" in cfg else " (no env_id: written before it was recorded)"
        warnings.warn(
            f"{where}: the agent was trained on {env_id}{why}; this is {ENV_ID}, whose "
            f"dynamics or observations differ (leg_env.env.LegJumpEnv's Version History)",
            EnvVersionWarning,
            stacklevel=3,  # at the caller of read_agent_dir
        )
    return env_id


def provenance(packages: tuple[str, ...] = PACKAGES) -> dict[str, Any]:
    """Versions of ``packages``, Python, and the git commit of the source tree (None outside
    git)."""
    versions = {}
    for name in packages:
        try:
            versions[name] = metadata.version(name)
        except metadata.PackageNotFoundError:
            versions[name] = None
    root = Path(__file__).resolve().parent.parent

    def git(*args: str) -> str:
        run = subprocess.run(["git", "-C", str(root), *args], capture_output=True, text=True)
        if run.returncode:
            raise subprocess.CalledProcessError(run.returncode, args)
        return run.stdout.strip()

    try:
        commit = git("rev-parse", "HEAD")
        dirty = bool(git("status", "--porcelain", "--untracked-files=no"))
    except (OSError, subprocess.CalledProcessError):
        commit, dirty = None, None
    return {
        "python": platform.python_version(),
        "versions": versions,
        "git_commit": commit,
        "git_dirty": dirty,
        "command": " ".join(sys.argv),
    }


def write_config(out: Path, config: dict[str, Any]) -> Path:
    """``out/config.yaml`` with ``config`` (plain data) and the run's provenance."""
    path = Path(out) / CONFIG_FILE
    path.write_text(yaml.safe_dump({**config, **provenance()}, sort_keys=False))
    return path


def warn_trust_pickle(path: Path) -> None:
    """The one line on stderr that says a pickle is being loaded, and what that means."""
    print(
        f"legjump: warning: --trust-pickle: unpickling {path}, which can run any code it holds",
        file=sys.stderr,
    )


def network_of(model) -> dict[str, Any]:
    """The ``network`` record of an SB3 model: what rebuilds its policy (as data)."""
    cls = type(model)
    names = [n for n, c in cls.policy_aliases.items() if c is model.policy_class]
    kwargs = {k: v for k, v in model.policy_kwargs.items() if k != "use_sde"}
    if "activation_fn" in kwargs:
        kwargs["activation_fn"] = activation_name(kwargs["activation_fn"])
    return {
        "policy": names[0] if names else model.policy_class.__name__,
        "policy_kwargs": check_policy_kwargs(kwargs, "network.policy_kwargs"),
        "use_sde": bool(model.use_sde),
    }


def _check_network(value: Any, where: str) -> dict[str, Any] | None:
    """``config.yaml``'s ``network`` record, checked (None where the directory has none)."""
    if value is None:
        return None
    if not isinstance(value, dict) or set(value) != {"policy", "policy_kwargs", "use_sde"}:
        raise ConfigError(
            f"{where}: expected a mapping of policy, policy_kwargs and use_sde, found {value!r}"
        )
    if value["policy"] != "MlpPolicy":
        raise ConfigError(f"{where}.policy: expected 'MlpPolicy', found {value['policy']!r}")
    if not isinstance(value["use_sde"], bool):
        raise ConfigError(f"{where}.use_sde: expected true or false, found {value['use_sde']!r}")
    check_policy_kwargs(value["policy_kwargs"], f"{where}.policy_kwargs")
    return value


@dataclass(frozen=True)
class AgentDir:
    """A readable agent directory: the model to load and how.

    Attributes:
        path: the directory.
        algo: SB3 algorithm of ``model.zip`` (ppo, sac, td3).
        normalize: whether the observation statistics are applied to observations.
        config: the whole ``config.yaml``.
        model_file: the model in the directory to load: ``model.zip`` (the final one),
            ``best_model.zip`` or a checkpoint, ``checkpoints/rl_model_N_steps.zip``.
        network: ``config.yaml``'s ``network`` record (None in a directory written before it
            was kept: then only SB3's pickle-based load reads the model).
    """

    path: Path
    algo: str
    normalize: bool
    config: dict[str, Any]
    model_file: str = MODEL_FILE
    network: dict[str, Any] | None = None

    @property
    def model_path(self) -> Path:
        return self.path / self.model_file

    @property
    def normalizer_path(self) -> Path:
        """The observation statistics saved with ``model_file`` (SB3's names for each)."""
        return self.path / normalizer_file(self.model_file)


def normalizer_file(model_file: str) -> str:
    """The observation statistics saved beside ``model_file``: ``vecnormalize.npz`` for
    ``model.zip``, ``best_vecnormalize.npz`` for ``best_model.zip``, and SB3's
    ``CheckpointCallback`` name, ``PREFIX_vecnormalize_N_steps.npz``, for a checkpoint (each
    ``.pkl`` in a directory written before the statistics were plain arrays)."""
    stem = Path(model_file).stem
    if stem == "model":
        return VECNORMALIZE_FILE
    if stem == "best_model":
        return BEST_VECNORMALIZE_FILE
    checkpoint = re.fullmatch(r"(.+)_(\d+)_steps", stem)
    if checkpoint:
        prefix, steps = checkpoint.groups()
        return str(Path(model_file).with_name(f"{prefix}_vecnormalize_{steps}_steps.npz"))
    raise ConfigError(
        f"policy model {model_file!r}: expected model.zip, best_model.zip or a checkpoint "
        f"PREFIX_N_steps.zip"
    )


def bundled_model(path: Path) -> Path:
    """``path``, or where it names a committed model (``models/ppo``) that is not there (an
    installed wheel run from another directory), that model in the package data."""
    parts = path.parts
    if path.is_dir() or path.is_absolute() or len(parts) < 2 or parts[0] != "models":
        return path
    bundled = bundled_dir("models").joinpath(*parts[1:])
    return bundled if bundled.is_dir() else path


def read_agent_dir(path: str | Path, trust_pickle: bool = False) -> AgentDir:
    """Check that ``path`` is an output directory of ``legjump train`` or ``legjump imitate``,
    or a model file in one (``DIR/best_model.zip``, ``DIR/checkpoints/rl_model_N_steps.zip``),
    which is then the model to load, with its own observation statistics; and that it loads
    without unpickling, unless ``trust_pickle``.

    Raises:
        ConfigError: naming the directory and what is missing or wrong.
    """
    path = Path(path)
    model_file = MODEL_FILE
    if path.suffix == ".zip":
        parts = path.parent.parts
        root = path.parent.parent if parts and parts[-1] == "checkpoints" else path.parent
        model_file = str(path.relative_to(root))
        normalizer_file(model_file)  # raises on a name that is none of the three
        path = root
    path = bundled_model(path)
    if not path.is_dir():
        raise ConfigError(f"policy directory {str(path)!r}: not a directory")
    cfg_path = path / CONFIG_FILE
    if not cfg_path.is_file():
        raise ConfigError(
            f"policy directory {str(path)!r}: no {CONFIG_FILE}; expected the output directory "
            f"of `legjump train` or `legjump imitate` (or give ALGO:PATH.zip)"
        )
    try:
        cfg = yaml.safe_load(cfg_path.read_text())
    except yaml.YAMLError as exc:
        raise ConfigError(f"{cfg_path}: not valid YAML: {exc}") from exc
    if not isinstance(cfg, dict):
        raise ConfigError(f"{cfg_path}: expected a mapping, found {type(cfg).__name__}")
    algo = cfg.get("algo")
    if algo not in ALGOS:
        raise ConfigError(f"{cfg_path}: algo: expected one of {list(ALGOS)}, found {algo!r}")
    normalize = cfg.get("normalize")
    if not isinstance(normalize, bool):
        raise ConfigError(f"{cfg_path}: normalize: expected true or false, found {normalize!r}")
    network = _check_network(cfg.get("network"), f"{cfg_path}: network")
    trained_env_id(cfg, str(cfg_path))
    if not (path / model_file).is_file():
        raise ConfigError(f"policy directory {str(path)!r}: {model_file} is missing")
    if network is None and not trust_pickle:
        raise ConfigError(
            f"{cfg_path}: no network record, so {model_file} loads only through SB3's "
            f"pickle-based load; pass --trust-pickle if you trust the directory"
        )
    if normalize:
        stats = normalizer_file(model_file)
        pickled = Path(stats).with_suffix(PICKLE_SUFFIX)
        if not (path / stats).is_file():
            if not (path / pickled).is_file():
                raise ConfigError(f"policy directory {str(path)!r}: {stats} is missing")
            if not trust_pickle:
                raise ConfigError(
                    f"policy directory {str(path)!r}: {stats} is missing and {pickled} is a "
                    f"pickle; pass --trust-pickle if you trust the directory"
                )
    return AgentDir(path, algo, normalize, cfg, model_file, network)


@dataclass(frozen=True)
class ObsStats:
    """Observation statistics of SB3's ``VecNormalize``, as plain arrays: an observation is
    scaled to ``clip((obs - mean) / sqrt(var + epsilon), ±clip_obs)``, float32.

    Attributes:
        mean: per-component running mean, float64 (observation units).
        var: per-component running variance, float64.
        count: how many observations the statistics are over.
        clip_obs: bound of a scaled observation (in standard deviations).
        epsilon: added to the variance against a division by zero.
    """

    mean: np.ndarray
    var: np.ndarray
    count: float
    clip_obs: float
    epsilon: float

    @classmethod
    def of(cls, vn) -> ObsStats:
        """The statistics of a ``VecNormalize``."""
        rms = vn.obs_rms
        return cls(rms.mean.copy(), rms.var.copy(), float(rms.count), vn.clip_obs, vn.epsilon)

    def normalize_obs(self, obs: np.ndarray) -> np.ndarray:
        """``obs`` scaled as ``VecNormalize.normalize_obs`` does (the same float64 arithmetic,
        then float32)."""
        scaled = (obs - self.mean) / np.sqrt(self.var + self.epsilon)
        return np.clip(scaled, -self.clip_obs, self.clip_obs).astype(np.float32)

    def wrap(self, venv, training: bool):
        """A ``VecNormalize`` of ``venv`` (observations only) starting from these statistics;
        ``training`` keeps updating them."""
        from stable_baselines3.common.vec_env import VecNormalize

        vn = VecNormalize(
            venv,
            training=training,
            norm_obs=True,
            norm_reward=False,
            clip_obs=self.clip_obs,
            epsilon=self.epsilon,
        )
        vn.obs_rms.mean, vn.obs_rms.var = self.mean.copy(), self.var.copy()
        vn.obs_rms.count = self.count
        return vn

    def save(self, path: str | Path) -> None:
        """``path`` (``.npz``): the arrays and scalars, no pickled objects."""
        with open(path, "wb") as f:
            np.savez(
                f,
                mean=self.mean,
                var=self.var,
                count=self.count,
                clip_obs=self.clip_obs,
                epsilon=self.epsilon,
            )

    @classmethod
    def load(cls, path: str | Path) -> ObsStats:
        """The statistics in ``path`` (``numpy.load(allow_pickle=False)``).

        Raises:
            ConfigError: naming the file, if it is unreadable or its arrays do not fit.
        """
        try:
            with np.load(path, allow_pickle=False) as f:
                stats = cls(
                    np.asarray(f["mean"], np.float64),
                    np.asarray(f["var"], np.float64),
                    float(f["count"]),
                    float(f["clip_obs"]),
                    float(f["epsilon"]),
                )
        except (OSError, ValueError, KeyError, EOFError, zipfile.BadZipFile) as exc:
            raise ConfigError(f"{path}: not observation statistics ({exc})") from exc
        if stats.mean.ndim != 1 or stats.mean.shape != stats.var.shape:
            raise ConfigError(
                f"{path}: mean {stats.mean.shape} and var {stats.var.shape}: expected two "
                f"vectors of one length"
            )
        return stats


def save_obs_normalizer(vn, path: str | Path) -> None:
    """Write a ``VecNormalize``'s statistics to ``path`` (``.npz``; see :class:`ObsStats`)."""
    ObsStats.of(vn).save(path)


def load_obs_normalizer(agent: AgentDir, trust_pickle: bool = False) -> ObsStats:
    """The observation statistics of ``agent``'s model: its ``.npz``, or (``trust_pickle``,
    a directory of the older layout) the pickled ``VecNormalize`` beside it."""
    path = agent.normalizer_path
    if path.is_file():
        return ObsStats.load(path)
    pickled = path.with_suffix(PICKLE_SUFFIX)
    if not trust_pickle:
        raise ConfigError(f"{pickled}: a pickle; pass --trust-pickle if you trust it")
    warn_trust_pickle(pickled)
    try:
        with open(pickled, "rb") as f:
            return ObsStats.of(pickle.load(f))
    except (pickle.UnpicklingError, EOFError, AttributeError) as exc:
        raise ConfigError(f"{pickled}: not a saved VecNormalize ({exc})") from exc


def load_network(agent: AgentDir, trust_pickle: bool = False) -> tuple[dict[str, Any], dict]:
    """``agent``'s (``network`` record, policy ``state_dict``): the record from ``config.yaml``
    and the weights from the model's ``policy.pth`` alone (``torch.load(weights_only=True)``);
    for a directory without the record, SB3's pickle-based ``load`` (``trust_pickle``)."""
    if agent.network is not None:
        return agent.network, policy_weights(agent.model_path)
    model = load_pickled_model(agent.algo, agent.model_path, trust_pickle)
    return network_of(model), model.policy.state_dict()


def set_weights(policy, weights: dict, source: str | Path) -> None:
    """Load ``weights`` (a ``state_dict`` read from ``source``) into ``policy``.

    Raises:
        ConfigError: naming ``source``, when the weights do not fit the policy's network (a
            ``network`` record that does not match its model file).
    """
    try:
        policy.load_state_dict(weights)
    except RuntimeError as exc:
        first = str(exc).strip().splitlines()[0]
        raise ConfigError(
            f"{source}: its weights do not fit the network of its config.yaml ({first})"
        ) from exc


def policy_weights(path: str | Path) -> dict:
    """The policy's ``state_dict`` in an SB3 zip, read without its pickled ``data``.

    Raises:
        ConfigError: naming the file, if it is not an SB3 zip with a policy.
    """
    from stable_baselines3.common.save_util import load_from_zip_file

    try:
        _, params, _ = load_from_zip_file(path, load_data=False, device="cpu")
    except (ValueError, OSError, RuntimeError) as exc:
        raise ConfigError(f"{path}: not an SB3 model ({exc})") from exc
    if "policy" not in params:
        raise ConfigError(f"{path}: not an SB3 model (no policy.pth)")
    return params["policy"]


def load_pickled_model(algo: str, path: str | Path, trust_pickle: bool, **load_kwargs: Any):
    """SB3's ``ALGO.load(path, **load_kwargs)`` (on CPU; ``algo`` any SB3 algorithm), which
    unpickles parts of the file: only when ``trust_pickle``, with the warning."""
    if not trust_pickle:
        raise ConfigError(
            f"{path}: SB3's load unpickles it, which can run code; pass --trust-pickle if you "
            f"trust the file"
        )
    import stable_baselines3 as sb3

    warn_trust_pickle(Path(path))
    return getattr(sb3, algo.upper()).load(path, device="cpu", **load_kwargs)


def build_policy(algo: str, network: dict[str, Any], observation_space, action_space):
    """An SB3 policy of ``network`` for the spaces, as ``algo``'s model builds it (its
    ``_setup_model``), in evaluation mode; its weights are loaded next."""
    kwargs = policy_kwargs_objects(network["policy_kwargs"])
    if network["use_sde"]:
        kwargs["use_sde"] = True
    policy_class = algo_class(algo).policy_aliases[network["policy"]]
    policy = policy_class(observation_space, action_space, lambda _: 0.0, **kwargs)
    policy.set_training_mode(False)
    return policy
