"""Evaluation suites: named, seeded lists of generated terrains (``configs/suites/*.yaml``).

Terrain ``i`` of a suite is ``generate_terrain(np.random.default_rng([seed, i]), difficulty,
features)``, so it depends only on the suite file and ``i`` — the same in every process and
every run, and independent of how many terrains are evaluated.
"""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path

import numpy as np

from leg_env.config import bundled_names, from_dict, load_yaml, resolve_config_file
from leg_env.terrain import FEATURES, Terrain, generate_terrain


@dataclass(frozen=True)
class Suite:
    """A named, seeded terrain list.

    Attributes:
        name: suite name (results are labelled with it).
        seed: base seed; terrain i uses ``default_rng([seed, i])``.
        n_terrains: number of terrains.
        difficulty: generator difficulty in [0, 1].
        features: feature kinds the generator draws from.
    """

    name: str
    seed: int
    n_terrains: int
    difficulty: float
    features: tuple[str, ...]

    def __post_init__(self) -> None:
        if self.n_terrains < 1:
            raise ValueError(f"n_terrains must be >= 1, found {self.n_terrains}")
        if not 0 <= self.difficulty <= 1:
            raise ValueError(f"difficulty must be in [0, 1], found {self.difficulty}")
        unknown = sorted(set(self.features) - set(FEATURES))
        if unknown or not self.features:
            raise ValueError(f"features: unknown {unknown}; valid are {list(FEATURES)}")

    def terrain(self, index: int) -> Terrain:
        """Terrain ``index`` (0-based) of the suite."""
        if not 0 <= index < self.n_terrains:
            raise IndexError(f"suite {self.name!r} has {self.n_terrains} terrains, asked {index}")
        rng = np.random.default_rng([self.seed, index])
        t = generate_terrain(rng, self.difficulty, self.features)
        return Terrain(f"{self.name}-{index:03d}", t.segments, t.goal, t.start)

    def terrains(self, n: int | None = None) -> list[Terrain]:
        return [self.terrain(i) for i in range(self.n_terrains if n is None else n)]


def bundled_suites() -> list[str]:
    return bundled_names("suites")


def load_suite(name_or_path: str | Path) -> Suite:
    """A suite by bundled name (``mixed``) or YAML path."""
    path = resolve_config_file(name_or_path, "suites")
    return from_dict(Suite, load_yaml(path), str(path))
