"""Evaluation suites (``configs/suites/*.yaml``): named lists of terrains, either drawn by the
generator from a seed or listed as terrain files.

A generated suite's terrain ``i`` is ``generate_terrain(np.random.default_rng([seed, i]),
difficulty, features)``, so it depends only on the suite file and ``i`` — the same in every
process and every run, and independent of how many terrains are evaluated. A file suite
(``terrain_files``) lists bundled terrain names or YAML paths (the gallery); its terrain ``i``
is the ``i``-th file. A course suite (``length``) draws from the course generator
(:func:`leg_env.course_gen.generate_course`, ranges in ``configs/generator/course.yaml``): draw
``j`` takes its length from ``default_rng([seed, j])``, then the course; the draws that
:mod:`agents.suite_check` found infeasible when the suite was built are ``dropped`` (with why),
and terrain ``i`` is the ``i``-th draw kept.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from leg_env.config import bundled_names, from_dict, load_yaml, resolve_config_file
from leg_env.course_gen import COURSE_FEATURES, generate_course, load_course_spec
from leg_env.terrain import FEATURES, Terrain, generate_terrain, load_terrain

_GENERATED = ("seed", "n_terrains", "difficulty", "features")


@dataclass(frozen=True)
class Suite:
    """A named terrain list: generated from a seed, or listed as terrain files.

    Attributes:
        name: suite name (results are labelled with it).
        seed: base seed; terrain i uses ``default_rng([seed, i])`` (generated suites).
        n_terrains: number of terrains (a file suite: the number of files, set from them).
        difficulty: generator difficulty in [0, 1] (generated suites).
        features: feature kinds the generator draws from (generated suites).
        terrain_files: bundled terrain names or YAML paths, in order (a file suite; then the
            four generator keys are absent).
        max_jumps: the env's jump budget per episode on this suite; None: the env's own
            (from the course's length: ``min_jumps``, ``jumps_per_metre``).
        length: m, the range of course lengths (a course suite: the course generator's
            features; None: the short generator's).
        dropped: draw index → why it has no plan (a course suite's draws left out, written by
            :mod:`agents.suite_check`).
    """

    name: str
    seed: int | None = None
    n_terrains: int | None = None
    difficulty: float | None = None
    features: tuple[str, ...] | None = None
    terrain_files: tuple[str, ...] = ()
    max_jumps: int | None = None
    length: tuple[float, float] | None = None
    dropped: dict[str, str] = field(default_factory=dict)

    def __post_init__(self) -> None:
        given = [k for k in _GENERATED if getattr(self, k) is not None]
        if self.terrain_files:
            if given:
                raise ValueError(
                    f"terrain_files: a file suite has no generator keys, found {given}"
                )
            object.__setattr__(self, "n_terrains", len(self.terrain_files))
        elif len(given) != len(_GENERATED):
            missing = [k for k in _GENERATED if k not in given]
            raise ValueError(f"{missing[0]}: missing (a generated suite needs {list(_GENERATED)})")
        else:
            if self.n_terrains < 1:  # type: ignore[operator]
                raise ValueError(f"n_terrains must be >= 1, found {self.n_terrains}")
            if not 0 <= self.difficulty <= 1:  # type: ignore[operator]
                raise ValueError(f"difficulty must be in [0, 1], found {self.difficulty}")
            kinds = FEATURES if self.length is None else COURSE_FEATURES
            unknown = sorted(set(self.features) - set(kinds))  # type: ignore[arg-type]
            if unknown or not self.features:
                raise ValueError(f"features: unknown {unknown}; valid are {list(kinds)}")
        if self.length is not None and not 0 < self.length[0] <= self.length[1]:
            raise ValueError(f"length: expected [lo, hi] m with 0 < lo <= hi, found {self.length}")
        bad = [k for k in self.dropped if not k.isdigit()]
        if bad:
            raise ValueError(f"dropped: keys are draw indices, found {bad}")
        if self.max_jumps is not None and self.max_jumps < 1:
            raise ValueError(f"max_jumps must be >= 1 or null, found {self.max_jumps}")

    def terrain(self, index: int) -> Terrain:
        """Terrain ``index`` (0-based) of the suite."""
        if not 0 <= index < self.n_terrains:  # type: ignore[operator]
            raise IndexError(f"suite {self.name!r} has {self.n_terrains} terrains, asked {index}")
        if self.terrain_files:
            return load_terrain(self.terrain_files[index])
        if self.length is None:
            rng = np.random.default_rng([self.seed, index])
            t = generate_terrain(rng, self.difficulty, self.features)  # type: ignore[arg-type]
        else:
            t = self.draw(self.kept()[index])
        return Terrain(f"{self.name}-{index:03d}", t.segments, t.goal, t.start)

    def draw(self, j: int) -> Terrain:
        """Draw ``j`` of a course suite, dropped or not."""
        rng = np.random.default_rng([self.seed, j])
        length = float(rng.uniform(*self.length))  # type: ignore[misc]
        features = self.features  # type: ignore[assignment]
        return generate_course(rng, length, self.difficulty, features, load_course_spec())  # type: ignore[arg-type]

    def kept(self) -> list[int]:
        """The draw indices of a course suite's terrains, in order (the dropped left out)."""
        out, j = [], 0
        while len(out) < self.n_terrains:  # type: ignore[operator]
            if str(j) not in self.dropped:
                out.append(j)
            j += 1
        return out

    def terrains(self, n: int | None = None) -> list[Terrain]:
        return [self.terrain(i) for i in range(self.n_terrains if n is None else n)]  # type: ignore[arg-type]


def bundled_suites() -> list[str]:
    return bundled_names("suites")


def load_suite(name_or_path: str | Path) -> Suite:
    """A suite by bundled name (``mixed``) or YAML path."""
    path = resolve_config_file(name_or_path, "suites")
    return from_dict(Suite, load_yaml(path), str(path))
