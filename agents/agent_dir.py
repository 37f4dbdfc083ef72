"""An agent's output directory (DESIGN.md "Agents' outputs"): writing ``config.yaml`` with
the run's provenance, and reading a directory back as a policy.

``legjump train`` and ``legjump imitate`` both write ``model.zip`` (SB3), ``config.yaml`` and,
where observations are normalised, ``vecnormalize.pkl``. ``config.yaml`` names the SB3
algorithm whose ``load`` reads ``model.zip`` (``algo``) and whether ``vecnormalize.pkl``
applies (``normalize``); everything else in it is the record of how the agent was made.
"""

from __future__ import annotations

import pickle
import platform
import re
import subprocess
import sys
from dataclasses import dataclass
from importlib import metadata
from pathlib import Path
from typing import Any

import yaml

from agents.agent_config import ALGOS
from leg_env.config import ConfigError

CONFIG_FILE = "config.yaml"
MODEL_FILE = "model.zip"
BEST_MODEL_FILE = "best_model.zip"
VECNORMALIZE_FILE = "vecnormalize.pkl"
BEST_VECNORMALIZE_FILE = "best_vecnormalize.pkl"
PACKAGES = ("stable-baselines3", "torch", "gymnasium", "mujoco", "numpy", "legjump")


def provenance() -> dict[str, Any]:
    """Package versions, Python, and the git commit of the source tree (None outside git)."""
    versions = {}
    for name in PACKAGES:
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


@dataclass(frozen=True)
class AgentDir:
    """A readable agent directory: the model to load and how.

    Attributes:
        path: the directory.
        algo: SB3 algorithm of ``model.zip`` (ppo, sac, td3).
        normalize: whether ``vecnormalize.pkl`` is applied to observations.
        config: the whole ``config.yaml``.
        model_file: the model in the directory to load: ``model.zip`` (the final one),
            ``best_model.zip`` or a checkpoint, ``checkpoints/rl_model_N_steps.zip``.
    """

    path: Path
    algo: str
    normalize: bool
    config: dict[str, Any]
    model_file: str = MODEL_FILE

    @property
    def model_path(self) -> Path:
        return self.path / self.model_file

    @property
    def normalizer_path(self) -> Path:
        """The observation statistics saved with ``model_file`` (SB3's names for each)."""
        return self.path / normalizer_file(self.model_file)


def normalizer_file(model_file: str) -> str:
    """The ``VecNormalize`` file saved beside ``model_file``: ``vecnormalize.pkl`` for
    ``model.zip``, ``best_vecnormalize.pkl`` for ``best_model.zip``, and SB3's
    ``CheckpointCallback`` name, ``PREFIX_vecnormalize_N_steps.pkl``, for a checkpoint."""
    stem = Path(model_file).stem
    if stem == "model":
        return VECNORMALIZE_FILE
    if stem == "best_model":
        return BEST_VECNORMALIZE_FILE
    checkpoint = re.fullmatch(r"(.+)_(\d+)_steps", stem)
    if checkpoint:
        prefix, steps = checkpoint.groups()
        return str(Path(model_file).with_name(f"{prefix}_vecnormalize_{steps}_steps.pkl"))
    raise ConfigError(
        f"policy model {model_file!r}: expected model.zip, best_model.zip or a checkpoint "
        f"PREFIX_N_steps.zip"
    )


def read_agent_dir(path: str | Path) -> AgentDir:
    """Check that ``path`` is an output directory of ``legjump train`` or ``legjump imitate``,
    or a model file in one (``DIR/best_model.zip``, ``DIR/checkpoints/rl_model_N_steps.zip``),
    which is then the model to load, with its own observation statistics.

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
    for name in (model_file, *([normalizer_file(model_file)] if normalize else [])):
        if not (path / name).is_file():
            raise ConfigError(f"policy directory {str(path)!r}: {name} is missing")
    return AgentDir(path, algo, normalize, cfg, model_file)


def load_obs_normalizer(path: str | Path):
    """The saved ``VecNormalize`` (without its env: only ``normalize_obs`` is used), frozen."""
    with open(path, "rb") as f:
        vn = pickle.load(f)
    vn.training = False
    return vn
