"""Settings of planner distillation (``configs/agents/imitation.yaml``): the expert data set,
the held-out split, the supervised fit and DAgger's rounds and β schedule."""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path
from typing import Literal

from leg_env.config import ConfigError, config_dir, from_dict, load_yaml
from leg_env.terrain import FEATURES

METHODS = ("bc", "dagger")
"""``legjump imitate --method`` values."""


@dataclass(frozen=True)
class HeldoutConfig:
    """Held-out terrains (the held-out stream) on which each round's learner is scored."""

    episodes: int
    difficulty: float

    def __post_init__(self) -> None:
        if self.episodes < 1:
            raise ValueError(f"episodes must be >= 1, found {self.episodes}")
        if not 0 <= self.difficulty <= 1:
            raise ValueError(f"difficulty must be in [0, 1], found {self.difficulty}")


@dataclass(frozen=True)
class BCConfig:
    """Supervised fit: ``epochs`` passes of Adam at ``learning_rate`` in batches of
    ``batch_size``; the weights of the epoch with the least validation error are kept."""

    epochs: int
    batch_size: int
    learning_rate: float
    validation_fraction: float
    log_std_init: float

    def __post_init__(self) -> None:
        if self.epochs < 1 or self.batch_size < 1:
            raise ValueError(
                f"epochs and batch_size must be >= 1, found {self.epochs}, {self.batch_size}"
            )
        if self.learning_rate <= 0:
            raise ValueError(f"learning_rate must be > 0, found {self.learning_rate}")
        if not 0 < self.validation_fraction < 1:
            raise ValueError(
                f"validation_fraction must be in (0, 1), found {self.validation_fraction}"
            )


@dataclass(frozen=True)
class DaggerConfig:
    """``rounds`` of ``episodes_per_round`` learner-visited episodes; the expert acts with
    probability β = ``beta0``·``beta_decay``^(round − 1)."""

    rounds: int
    episodes_per_round: int
    beta0: float
    beta_decay: float

    def __post_init__(self) -> None:
        if self.rounds < 1 or self.episodes_per_round < 1:
            raise ValueError(
                f"rounds and episodes_per_round must be >= 1, found {self.rounds}, "
                f"{self.episodes_per_round}"
            )
        if not 0 <= self.beta0 <= 1 or not 0 <= self.beta_decay <= 1:
            raise ValueError(
                f"beta0 and beta_decay must be in [0, 1], found {self.beta0}, {self.beta_decay}"
            )

    def beta(self, round_: int) -> float:
        return self.beta0 * self.beta_decay ** (round_ - 1)


@dataclass(frozen=True)
class ImitationConfig:
    """``configs/agents/imitation.yaml``."""

    features: tuple[str, ...]
    difficulty: tuple[float, float]
    episodes: int
    expert_mode: Literal["replan", "open_loop"]
    heldout: HeldoutConfig
    bc: BCConfig
    dagger: DaggerConfig

    def __post_init__(self) -> None:
        unknown = sorted(set(self.features) - set(FEATURES))
        if unknown or not self.features:
            raise ValueError(f"features: unknown {unknown}; valid are {list(FEATURES)}")
        lo, hi = self.difficulty
        if not 0 <= lo <= hi <= 1:
            raise ValueError(f"difficulty: expected [lo, hi] within [0, 1], found {[lo, hi]}")
        if self.episodes < 1:
            raise ValueError(f"episodes must be >= 1, found {self.episodes}")


def load_imitation_config(path: str | Path | None = None) -> ImitationConfig:
    path = Path(path) if path is not None else config_dir() / "agents" / "imitation.yaml"
    return from_dict(ImitationConfig, load_yaml(path), str(path))


@dataclass(frozen=True)
class ImitateSettings:
    """What ``legjump imitate`` was asked for (None: the config's value)."""

    method: str
    out: Path
    episodes: int | None = None
    rounds: int | None = None
    jobs: int = 1
    seed: int = 0
    config: Path | None = None
    progress: bool = True
    ray: str | None = None
    """None: ``jobs`` local processes; else the Ray of :class:`agents.parallel.Backend`."""

    def __post_init__(self) -> None:
        if self.method not in METHODS:
            raise ConfigError(f"--method: expected one of {list(METHODS)}, found {self.method!r}")
        for name in ("episodes", "rounds"):
            v = getattr(self, name)
            if v is not None and v < 1:
                raise ConfigError(f"--{name}: expected >= 1, found {v}")
        if self.jobs < 1:
            raise ConfigError(f"--jobs: expected >= 1 processes, found {self.jobs}")
        if self.rounds is not None and self.method != "dagger":
            raise ConfigError("--rounds applies to --method dagger only")
