"""The course generator: courses of a given length built from the features the short generator
(:func:`leg_env.terrain.generate_terrain`) never draws: steep slopes, sloped stones, narrow
stairs, high ledges, drops, and gaps between platforms at different heights.

Each feature's parameter ranges are in ``configs/generator/course.yaml`` (:class:`CourseSpec`),
each range ``[easiest, hardest]``; at difficulty ``d`` a value is drawn between the easiest and
``easiest + d · (hardest − easiest)``. A course is a start platform, then features, each
followed by a platform, until the course is ``length`` m long, then the goal platform. The
same generator state gives the same course.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, fields
from pathlib import Path

import numpy as np

from leg_env.config import config_dir, from_dict, load_yaml
from leg_env.terrain import MAX_SLOPE_DEG, Segment, Terrain

COURSE_FEATURES = ("gap", "steep_slope", "sloped_stone", "narrow_stairs", "ledge", "drop")
"""The kinds :func:`generate_course` draws from."""
START_BACK = 0.2
"""m: the start lies this far before the end of the start platform (and the goal this far
before the end of the goal platform)."""


def _check_range(name: str, r: tuple[float, float], positive: bool = True) -> None:
    if not all(math.isfinite(v) for v in r) or (positive and min(r) <= 0):
        raise ValueError(f"{name}: expected [easiest, hardest] > 0, found {list(r)}")


@dataclass(frozen=True)
class GapSpec:
    """A gap of ``width`` m, then a platform ``rise`` m up or down (down for a share
    ``down_share`` of gaps)."""

    width: tuple[float, float]
    rise: tuple[float, float]
    down_share: float

    def __post_init__(self) -> None:
        _check_range("gap.width", self.width)
        _check_range("gap.rise", self.rise, positive=False)
        if not 0 <= self.down_share <= 1:
            raise ValueError(f"gap.down_share: expected a share in [0, 1], found {self.down_share}")


@dataclass(frozen=True)
class SlopeSpec:
    """A ramp of ``angle_deg`` up or down, ``length`` m along x."""

    angle_deg: tuple[float, float]
    length: tuple[float, float]

    def __post_init__(self) -> None:
        _check_range("steep_slope.angle_deg", self.angle_deg)
        _check_range("steep_slope.length", self.length)
        if max(self.angle_deg) > MAX_SLOPE_DEG:
            raise ValueError(
                f"steep_slope.angle_deg: {list(self.angle_deg)} beyond the terrain's "
                f"{MAX_SLOPE_DEG} deg"
            )


@dataclass(frozen=True)
class StoneSpec:
    """A ``gap``, a stone ``width`` m long tilted ``angle_deg`` up or down and ``rise`` m up or
    down, then a gap."""

    width: tuple[float, float]
    angle_deg: tuple[float, float]
    gap: tuple[float, float]
    rise: tuple[float, float]

    def __post_init__(self) -> None:
        _check_range("sloped_stone.width", self.width)
        _check_range("sloped_stone.angle_deg", self.angle_deg)
        _check_range("sloped_stone.gap", self.gap)
        _check_range("sloped_stone.rise", self.rise, positive=False)
        if max(self.angle_deg) > MAX_SLOPE_DEG:
            raise ValueError(f"sloped_stone.angle_deg: {list(self.angle_deg)} beyond the limit")


@dataclass(frozen=True)
class StairsSpec:
    """``steps`` steps up or down, each ``tread`` m long and ``rise`` m high."""

    steps: tuple[int, int]
    tread: tuple[float, float]
    rise: tuple[float, float]

    def __post_init__(self) -> None:
        if min(self.steps) < 1:
            raise ValueError(f"narrow_stairs.steps: expected >= 1, found {list(self.steps)}")
        _check_range("narrow_stairs.tread", self.tread)
        _check_range("narrow_stairs.rise", self.rise)


@dataclass(frozen=True)
class WallSpec:
    """A wall ``height`` m straight up (a ledge) or down (a drop)."""

    height: tuple[float, float]


@dataclass(frozen=True)
class CourseSpec:
    """The ranges of :func:`generate_course` (``configs/generator/course.yaml``), m and deg."""

    start_platform: tuple[float, float]
    platform: tuple[float, float]
    goal_platform: tuple[float, float]
    goal_width: tuple[float, float]
    gap: GapSpec
    steep_slope: SlopeSpec
    sloped_stone: StoneSpec
    narrow_stairs: StairsSpec
    ledge: WallSpec
    drop: WallSpec

    def __post_init__(self) -> None:
        for f in fields(self)[:4]:
            _check_range(f.name, getattr(self, f.name))
        _check_range("ledge.height", self.ledge.height)
        _check_range("drop.height", self.drop.height)
        if min(self.goal_platform) < max(self.goal_width) + START_BACK:
            raise ValueError(
                f"goal_platform: {list(self.goal_platform)} m leaves no room for goal_width "
                f"{list(self.goal_width)} m and {START_BACK} m after it"
            )
        if min(self.start_platform) <= START_BACK:
            raise ValueError(f"start_platform: {list(self.start_platform)} m, need > {START_BACK}")


def load_course_spec(path: str | Path | None = None) -> CourseSpec:
    """``configs/generator/course.yaml`` or ``path``; a bad field is a one-line ConfigError."""
    path = Path(path) if path is not None else config_dir() / "generator" / "course.yaml"
    return from_dict(CourseSpec, load_yaml(path), str(path))


class _Draw:
    """Draws of one course: a range ``[easiest, hardest]`` at difficulty ``d``."""

    def __init__(self, rng: np.random.Generator, d: float) -> None:
        self.rng, self.d = rng, d

    def __call__(self, r: tuple[float, float]) -> float:
        easy, hard = r
        return easy + self.d * (hard - easy) * float(self.rng.random())

    def integer(self, r: tuple[int, int]) -> int:
        easy, hard = r
        return int(self.rng.integers(easy, round(easy + self.d * (hard - easy)) + 1))

    def sign(self) -> float:
        return float(self.rng.choice((-1.0, 1.0)))


def generate_course(
    rng: np.random.Generator,
    length: float,
    difficulty: float = 1.0,
    features: tuple[str, ...] = COURSE_FEATURES,
    spec: CourseSpec | None = None,
) -> Terrain:
    """A course from ``rng`` whose goal lies about ``length`` m (x) past its start.

    Args:
        rng: the source of randomness (``np.random.default_rng(seed)``).
        length: m from the start to the goal platform's start (features stop there).
        difficulty: 0 (the easiest end of every range) to 1 (the whole range).
        features: the kinds to draw from (a subset of :data:`COURSE_FEATURES`).
        spec: the ranges; default ``configs/generator/course.yaml``.
    """
    if not 0.0 <= difficulty <= 1.0:
        raise ValueError(f"difficulty must be in [0, 1], found {difficulty}")
    if not length > 0:
        raise ValueError(f"length must be > 0 m, found {length}")
    unknown = sorted(set(features) - set(COURSE_FEATURES))
    if unknown or not features:
        raise ValueError(f"features: unknown {unknown}; valid are {list(COURSE_FEATURES)}")
    spec = spec or load_course_spec()
    draw = _Draw(rng, difficulty)
    x0 = -draw(spec.start_platform) + START_BACK
    segments = [Segment(x0, 0.0, START_BACK, 0.0)]
    x, z = START_BACK, 0.0
    while x < length:
        kind = features[int(rng.integers(len(features)))]
        x, z = _FEATURES[kind](draw, spec, segments, x, z)
        p = draw(spec.platform)
        segments.append(Segment(x, z, x + p, z))
        x += p
    # the goal platform: the last platform, longer
    end = x + draw(spec.goal_platform)
    last = segments[-1]
    segments[-1] = Segment(last.x0, last.z0, end, last.z1)
    goal_hi = end - START_BACK
    goal = (goal_hi - draw(spec.goal_width), goal_hi)
    return Terrain(f"course-{length:.1f}m-d{difficulty:.2f}", tuple(segments), goal, 0.0)


def _gap(draw: _Draw, spec: CourseSpec, segs: list[Segment], x: float, z: float):
    x += draw(spec.gap.width)
    down = draw.rng.random() < spec.gap.down_share
    z += draw(spec.gap.rise) * (-1.0 if down else 1.0)
    return x, z


def _slope(draw: _Draw, spec: CourseSpec, segs: list[Segment], x: float, z: float):
    length = draw(spec.steep_slope.length)
    dz = length * math.tan(math.radians(draw(spec.steep_slope.angle_deg))) * draw.sign()
    segs.append(Segment(x, z, x + length, z + dz))
    return x + length, z + dz


def _stone(draw: _Draw, spec: CourseSpec, segs: list[Segment], x: float, z: float):
    s = spec.sloped_stone
    x += draw(s.gap)
    z += draw(s.rise) * draw.sign()
    width = draw(s.width)
    dz = width * math.tan(math.radians(draw(s.angle_deg))) * draw.sign()
    segs.append(Segment(x, z, x + width, z + dz))
    return x + width + draw(s.gap), z + dz


def _stairs(draw: _Draw, spec: CourseSpec, segs: list[Segment], x: float, z: float):
    s = spec.narrow_stairs
    up = draw.sign()
    for _ in range(draw.integer(s.steps)):
        z += up * draw(s.rise)
        tread = draw(s.tread)
        segs.append(Segment(x, z, x + tread, z))
        x += tread
    return x, z


def _ledge(draw: _Draw, spec: CourseSpec, segs: list[Segment], x: float, z: float):
    return x, z + draw(spec.ledge.height)


def _drop(draw: _Draw, spec: CourseSpec, segs: list[Segment], x: float, z: float):
    return x, z - draw(spec.drop.height)


_FEATURES = {
    "gap": _gap,
    "steep_slope": _slope,
    "sloped_stone": _stone,
    "narrow_stairs": _stairs,
    "ledge": _ledge,
    "drop": _drop,
}


__all__ = ["COURSE_FEATURES", "CourseSpec", "generate_course", "load_course_spec"]
