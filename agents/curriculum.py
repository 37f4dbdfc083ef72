"""Terrain streams for training and a curriculum over the generator's ``difficulty``.

Evaluation suites draw terrain ``i`` from ``default_rng([suite.seed, i])`` (two words). The
streams here draw from ``default_rng([tag, seed, worker])`` (three words, the first a tag that
no suite uses as its seed), so a training, held-out or imitation terrain never repeats a suite's:
the streams are disjoint by construction, and ``tests/test_train.py`` checks it on the terrains.
"""

from __future__ import annotations

import json
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import gymnasium as gym
import numpy as np
from stable_baselines3.common.callbacks import BaseCallback

from leg_env.config import config_dir, from_dict, load_yaml
from leg_env.course_gen import COURSE_FEATURES, generate_course, load_course_spec
from leg_env.domain_randomization import DomainRandomization
from leg_env.robot import load_robot
from leg_env.terrain import DEFAULT_FEATURES, FEATURES, Terrain, generate_terrain

STREAMS = {"train": 16_001, "heldout": 16_002, "imitation": 16_003, "dagger": 16_004}
"""Entropy tag of each terrain stream (none is a suite seed: suites use 1001-1005)."""


def stream_rng(stream: str, seed: int, worker: int = 0, offset: int = 0) -> np.random.Generator:
    """The random source of ``worker``'s terrains in ``stream`` for run seed ``seed``;
    ``offset`` (a resumed run's start step) gives a fresh part of the stream."""
    if stream not in STREAMS:
        raise ValueError(f"stream: expected one of {sorted(STREAMS)}, found {stream!r}")
    return np.random.default_rng([STREAMS[stream], seed, worker, offset])


@dataclass(frozen=True)
class CourseMix:
    """Courses of the course generator (:func:`leg_env.course_gen.generate_course`, ranges in
    ``configs/generator/course.yaml``) among the training terrains: a ``share`` of them, each of
    a length drawn uniformly in ``length`` (m) from ``features``, at the curriculum's
    difficulty; the rest from the short generator."""

    share: float
    features: tuple[str, ...]
    length: tuple[float, float]

    def __post_init__(self) -> None:
        if not 0 <= self.share <= 1:
            raise ValueError(f"courses.share: expected a share in [0, 1], found {self.share}")
        unknown = sorted(set(self.features) - set(COURSE_FEATURES))
        if unknown or not self.features:
            raise ValueError(
                f"courses.features: unknown {unknown}; valid are {list(COURSE_FEATURES)}"
            )
        if not 0 < self.length[0] <= self.length[1]:
            raise ValueError(
                f"courses.length: expected [low, high] m with 0 < low <= high, found "
                f"{list(self.length)}"
            )


def draw_terrain(
    rng: np.random.Generator,
    difficulty: float,
    features: tuple[str, ...],
    courses: CourseMix | None = None,
) -> Terrain:
    """A training terrain from ``rng``: the short generator's of ``features``, or with
    ``courses`` a course for its share of the draws (without, the same draws as ever)."""
    if courses is not None and rng.random() < courses.share:
        length = float(rng.uniform(*courses.length))
        return generate_course(rng, length, difficulty, courses.features, load_course_spec())
    return generate_terrain(rng, difficulty, features)


def stream_terrains(
    stream: str,
    seed: int,
    n: int,
    difficulty: float,
    features: tuple[str, ...] = DEFAULT_FEATURES,
    courses: CourseMix | None = None,
) -> list[Terrain]:
    """The first ``n`` terrains of ``stream`` (one worker, :func:`draw_terrain`), named
    ``<stream>-<i>``."""
    rng = stream_rng(stream, seed)
    out = []
    for i in range(n):
        t = draw_terrain(rng, difficulty, features, courses)
        out.append(Terrain(f"{stream}-{i:03d}", t.segments, t.goal, t.start))
    return out


@dataclass(frozen=True)
class CurriculumConfig:
    """Difficulty schedule: ``start``, raised by ``step`` up to ``max`` whenever the success
    rate over the last ``window`` training episodes reaches ``threshold``."""

    start: float
    step: float
    max: float
    threshold: float
    window: int

    def __post_init__(self) -> None:
        if not 0 <= self.start <= self.max <= 1:
            raise ValueError(f"need 0 <= start <= max <= 1, found {self.start}, {self.max}")
        if self.step <= 0:
            raise ValueError(f"step must be > 0, found {self.step}")
        if not 0 < self.threshold <= 1:
            raise ValueError(f"threshold must be in (0, 1], found {self.threshold}")
        if self.window < 1:
            raise ValueError(f"window must be >= 1 episodes, found {self.window}")


@dataclass(frozen=True)
class EvalConfig:
    """Held-out evaluation during training: every ``freq`` jumps, ``episodes`` terrains of
    the held-out stream at ``difficulty`` (the same terrains every time)."""

    freq: int
    episodes: int
    difficulty: float

    def __post_init__(self) -> None:
        if self.freq < 1 or self.episodes < 1:
            raise ValueError(f"freq and episodes must be >= 1, found {self.freq}, {self.episodes}")
        if not 0 <= self.difficulty <= 1:
            raise ValueError(f"difficulty must be in [0, 1], found {self.difficulty}")


@dataclass(frozen=True)
class TrainingConfig:
    """``configs/agents/training.yaml``: what ``legjump train`` does around the algorithm."""

    features: tuple[str, ...]
    terrain_repeats: int
    curriculum: CurriculumConfig
    eval: EvalConfig
    checkpoint_freq: int
    critic_warmup: int = 0
    courses: CourseMix | None = None
    """Courses among the training and held-out terrains; None: the short generator only."""
    domain_randomization: DomainRandomization | None = None
    """The training envs' per-episode robot and sensing errors (the held-out evaluation stays
    nominal); None: none."""

    def __post_init__(self) -> None:
        if self.domain_randomization is not None:  # the training envs simulate the default robot
            self.domain_randomization.check_robot(load_robot())
        if self.terrain_repeats < 1:
            raise ValueError(f"terrain_repeats must be >= 1, found {self.terrain_repeats}")
        unknown = sorted(set(self.features) - set(FEATURES))
        if unknown or not self.features:
            raise ValueError(f"features: unknown {unknown}; valid are {list(FEATURES)}")
        if self.checkpoint_freq < 1:
            raise ValueError(f"checkpoint_freq must be >= 1 jumps, found {self.checkpoint_freq}")
        if self.critic_warmup < 0:
            raise ValueError(f"critic_warmup must be >= 0 jumps, found {self.critic_warmup}")


def load_training_config(path: str | Path | None = None) -> TrainingConfig:
    path = Path(path) if path is not None else config_dir() / "agents" / "training.yaml"
    return from_dict(TrainingConfig, load_yaml(path), str(path))


class GeneratedTerrains(gym.Wrapper):
    """Resets on terrains drawn from ``rng`` (:func:`draw_terrain`) at the current difficulty
    (settable from the vectorised env with ``env_method("set_difficulty", d)``), each for
    ``repeats`` episodes in a row: a new terrain costs a MuJoCo model compile, several times a
    one-jump episode."""

    def __init__(
        self,
        env: gym.Env,
        rng: np.random.Generator,
        difficulty: float,
        features: tuple[str, ...],
        repeats: int = 1,
        courses: CourseMix | None = None,
    ) -> None:
        super().__init__(env)
        self.rng = rng
        self.difficulty = float(difficulty)
        self.features = tuple(features)
        self.repeats = repeats
        self.courses = courses
        self._terrain: Terrain | None = None
        self._uses = 0

    def set_difficulty(self, difficulty: float) -> None:
        self.difficulty = float(difficulty)
        self._terrain = None

    def reset(self, *, seed: int | None = None, options: dict[str, Any] | None = None):
        if self._terrain is None or self._uses >= self.repeats:
            self._terrain = draw_terrain(self.rng, self.difficulty, self.features, self.courses)
            self._uses = 0
        self._uses += 1
        return self.env.reset(seed=seed, options={**(options or {}), "terrain": self._terrain})


class FixedTerrains(gym.Wrapper):
    """Resets cycle through ``terrains``; ``restart()`` goes back to the first, so that every
    evaluation sees the same terrains in the same order."""

    def __init__(self, env: gym.Env, terrains: list[Terrain]) -> None:
        super().__init__(env)
        self.terrains = list(terrains)
        self.index = 0

    def restart(self) -> None:
        self.index = 0

    def reset(self, *, seed: int | None = None, options: dict[str, Any] | None = None):
        terrain = self.terrains[self.index % len(self.terrains)]
        self.index += 1
        return self.env.reset(seed=seed, options={**(options or {}), "terrain": terrain})


class CurriculumCallback(BaseCallback):
    """Raises the training terrains' difficulty as the rolling success rate passes the
    threshold; logs ``curriculum/difficulty`` and writes its state to ``state_path`` (read back
    by ``--resume``)."""

    def __init__(self, config: CurriculumConfig, difficulty: float, state_path: Path) -> None:
        super().__init__()
        self.config = config
        self.difficulty = float(difficulty)
        self.state_path = Path(state_path)
        self.outcomes: list[bool] = []

    @staticmethod
    def read_state(path: Path, default: float) -> float:
        """The difficulty a run had reached (``default`` if it never wrote its state)."""
        if not Path(path).is_file():
            return default
        return float(json.loads(Path(path).read_text())["difficulty"])

    def _write_state(self) -> None:
        state = {"difficulty": self.difficulty, "timesteps": int(self.num_timesteps)}
        self.state_path.write_text(json.dumps(state))

    def _on_training_start(self) -> None:
        self.training_env.env_method("set_difficulty", self.difficulty)
        self._write_state()

    def _on_step(self) -> bool:
        for done, info in zip(self.locals["dones"], self.locals["infos"]):
            if done:
                self.outcomes.append(bool(info.get("is_success", False)))
        c = self.config
        recent = self.outcomes[-c.window :]
        rate = float(np.mean(recent)) if len(recent) == c.window else 0.0
        if rate >= c.threshold and self.difficulty < c.max:
            self.difficulty = min(c.max, round(self.difficulty + c.step, 6))
            self.outcomes.clear()
            self.training_env.env_method("set_difficulty", self.difficulty)
            self._write_state()
            if self.verbose:
                print(f"curriculum: difficulty {self.difficulty:.2f} at {self.num_timesteps}")
        self.logger.record("curriculum/difficulty", self.difficulty)
        return True
