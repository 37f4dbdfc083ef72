"""Piecewise-affine terrain: segments, goal region, start, YAML I/O, queries and a generator.

The YAML format: docs/design.md "Terrain YAML". Segments are given in ascending x, never overlap;
between two segments either nothing (a gap: falling in is a failure) or, where the x-ends meet
at different heights, a vertical wall (a step).
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np
import yaml

from leg_env.config import ConfigError, as_number, bundled_names, load_yaml, resolve_config_file

MAX_SLOPE_DEG = 60.0
"""Steepest segment accepted (deg); the friction cone of μ = 0.8 holds no stance beyond ~39°."""
MAX_SEGMENTS = 64
"""Most segments a terrain may have: each is a foothold choice of every jump in the planner."""
MAX_ABS_X_M = 50.0
"""Largest |x| (m) of any segment end: the leg covers about 0.4 m a jump, and the env's
per-terrain tables grow with the x-range."""
MAX_ABS_Z_M = 10.0
"""Largest |z| (m) of any segment end."""
STEP_HEIGHT = 0.02
"""m: ground this much higher than a foothold or a landing is a step: an edge the foot and
the knee must keep clear of (the controller's swing, the planner's step margins)."""

_TERRAIN_KEYS = ("name", "segments", "goal", "start")


@dataclass(frozen=True)
class Segment:
    """A straight piece of ground from (x0, z0) to (x1, z1), m, with x0 < x1."""

    x0: float
    z0: float
    x1: float
    z1: float

    @property
    def slope(self) -> float:
        """dz/dx (the paper's a_ξ)."""
        return (self.z1 - self.z0) / (self.x1 - self.x0)

    @property
    def offset(self) -> float:
        """z at x = 0 of the segment's line (the paper's b_ξ)."""
        return self.z0 - self.slope * self.x0

    @property
    def angle(self) -> float:
        """Inclination θ_ter (rad), positive uphill in +x."""
        return math.atan2(self.z1 - self.z0, self.x1 - self.x0)

    def height_at(self, x: float) -> float:
        return self.z0 + self.slope * (x - self.x0)

    def contains(self, x: float, tol: float = 0.0) -> bool:
        return self.x0 - tol <= x <= self.x1 + tol

    def to_list(self) -> list[list[float]]:
        return [[self.x0, self.z0], [self.x1, self.z1]]


@dataclass(frozen=True)
class Terrain:
    """Ground, goal and start of one task.

    Attributes:
        name: label used in plots and results.
        segments: ground pieces in ascending x.
        goal: x-interval (m) of the goal region; it lies on one segment.
        start: foot x (m) at the start, robot at rest; it lies on a segment.
    """

    name: str
    segments: tuple[Segment, ...]
    goal: tuple[float, float]
    start: float

    def __post_init__(self) -> None:
        if not self.segments:
            raise ValueError("segments: at least one segment is needed")
        if len(self.segments) > MAX_SEGMENTS:
            raise ValueError(
                f"segments: {len(self.segments)} segments, more than the limit {MAX_SEGMENTS}"
            )
        for i, s in enumerate(self.segments):
            values = (s.x0, s.z0, s.x1, s.z1)
            if not all(math.isfinite(v) for v in values):
                raise ValueError(f"segments[{i}]: non-finite number in {s.to_list()}")
            if max(abs(s.x0), abs(s.x1)) > MAX_ABS_X_M or max(abs(s.z0), abs(s.z1)) > MAX_ABS_Z_M:
                raise ValueError(
                    f"segments[{i}]: {s.to_list()} reaches beyond the limits |x| <= "
                    f"{MAX_ABS_X_M} m, |z| <= {MAX_ABS_Z_M} m"
                )
            if not s.x0 < s.x1:
                raise ValueError(f"segments[{i}]: x not ascending, x0={s.x0} >= x1={s.x1}")
            if abs(math.degrees(s.angle)) > MAX_SLOPE_DEG:
                raise ValueError(
                    f"segments[{i}]: slope {math.degrees(s.angle):.1f} deg beyond "
                    f"±{MAX_SLOPE_DEG} deg"
                )
        for i, (a, b) in enumerate(zip(self.segments, self.segments[1:])):
            if b.x0 < a.x1:
                raise ValueError(
                    f"segments[{i + 1}]: overlaps segments[{i}] (starts at x={b.x0} before "
                    f"x={a.x1})"
                )
        # a straight ground given in pieces is one segment: its joins are no edges or steps
        object.__setattr__(self, "segments", tuple(_merge_collinear(self.segments)))
        lo, hi = self.goal
        if not (math.isfinite(lo) and math.isfinite(hi) and lo < hi):
            raise ValueError(f"goal: expected [lo, hi] with lo < hi, found [{lo}, {hi}]")
        seg = self.segment_at(lo)
        if seg is None or not self.segments[seg].contains(hi):
            raise ValueError(f"goal: [{lo}, {hi}] does not lie on one segment")
        if not math.isfinite(self.start) or self.segment_at(self.start) is None:
            raise ValueError(f"start: x={self.start} is not on a segment")

    # -- queries ----------------------------------------------------------------------------

    def segment_at(self, x: float) -> int | None:
        """Index of the segment under ``x``, or None over a gap or off the ends.

        Where two segments touch (a step), the point belongs to the one starting there.
        """
        for i in range(len(self.segments) - 1, -1, -1):
            if self.segments[i].contains(x):
                return i
        return None

    def height_at(self, x: float) -> float | None:
        """Ground height (m) under ``x``, or None over a gap or off the ends."""
        i = self.segment_at(x)
        return None if i is None else self.segments[i].height_at(x)

    def slope_angle(self, index: int) -> float:
        """Inclination (rad) of segment ``index``."""
        return self.segments[index].angle

    @property
    def goal_segment(self) -> int:
        """Index of the segment holding the goal region."""
        return self.segment_at(self.goal[0])  # type: ignore[return-value]

    @property
    def start_height(self) -> float:
        return self.height_at(self.start)  # type: ignore[return-value]

    @property
    def x_range(self) -> tuple[float, float]:
        return self.segments[0].x0, self.segments[-1].x1

    @property
    def z_range(self) -> tuple[float, float]:
        zs = [z for s in self.segments for z in (s.z0, s.z1)]
        return min(zs), max(zs)

    def in_goal(self, x: float) -> bool:
        return self.goal[0] <= x <= self.goal[1]

    # -- file edges -------------------------------------------------------------------------

    def to_dict(self) -> dict[str, Any]:
        return {
            "name": self.name,
            "segments": [s.to_list() for s in self.segments],
            "goal": list(self.goal),
            "start": self.start,
        }

    @classmethod
    def from_dict(cls, data: Any, source: str = "terrain") -> Terrain:
        """Build from the YAML mapping, with errors naming ``source`` and the field."""
        if not isinstance(data, dict):
            raise ConfigError(f"{source}: expected a mapping, found {data!r}")
        unknown = sorted(set(data) - set(_TERRAIN_KEYS))
        if unknown:
            raise ConfigError(
                f"{source}: unknown key(s) {unknown}; valid keys are {sorted(_TERRAIN_KEYS)}"
            )
        for key in ("segments", "goal", "start"):
            if key not in data:
                raise ConfigError(f"{source}: missing key {key!r}")
        segments = []
        raw = data["segments"]
        if not isinstance(raw, list):
            raise ConfigError(f"{source}.segments: expected a list, found {raw!r}")
        for i, seg in enumerate(raw):
            try:
                (x0, z0), (x1, z1) = seg
            except (TypeError, ValueError) as exc:
                raise ConfigError(
                    f"{source}.segments[{i}]: expected [[x0, z0], [x1, z1]], found {seg!r}"
                ) from exc
            where = f"{source}.segments[{i}]"
            segments.append(Segment(*(as_number(v, where) for v in (x0, z0, x1, z1))))
        goal = data["goal"]
        if not isinstance(goal, (list, tuple)) or len(goal) != 2:
            raise ConfigError(f"{source}.goal: expected [lo, hi], found {goal!r}")
        lo, hi = (as_number(v, f"{source}.goal") for v in goal)
        start = as_number(data["start"], f"{source}.start")
        if not isinstance(data.get("name", ""), str):
            raise ConfigError(f"{source}.name: expected a string, found {data['name']!r}")
        try:
            return cls(str(data.get("name", Path(source).stem)), tuple(segments), (lo, hi), start)
        except ValueError as exc:
            raise ConfigError(f"{source}: {exc}") from exc

    def save(self, path: str | Path) -> None:
        Path(path).write_text(yaml.safe_dump(self.to_dict(), sort_keys=False))


def bundled_terrains() -> list[str]:
    """Names of the terrains in ``configs/terrains``."""
    return bundled_names("terrains")


def load_terrain(name_or_path: str | Path) -> Terrain:
    """Load a terrain by file path or by bundled name (``paper-2``).

    Raises:
        ConfigError: if the file is malformed, or the name is neither a file nor bundled.
    """
    path = resolve_config_file(name_or_path, "terrains")
    return Terrain.from_dict(load_yaml(path), str(path))


# --- generator -----------------------------------------------------------------------------

DEFAULT_FEATURES = ("flat", "step_up", "step_down", "gap", "slope_up", "slope_down")
"""The kinds :func:`generate_terrain` draws from unless told: the env's random terrains."""
FEATURES = (*DEFAULT_FEATURES, "stones")
"""Every kind: ``stones`` is a run of narrow platforms between gaps (the paper's stepping stone)."""
STONE_WIDTH = (0.12, 0.3)
"""m, range of a stone's length along x."""
STONE_SLOPED = 0.3
"""Share of stones that are sloped."""
FEATURES_END = 0.8
"""m: generated features end before this x (plus one gap), so the goal stays within three jumps."""


def generate_terrain(
    rng: np.random.Generator,
    difficulty: float = 0.5,
    features: tuple[str, ...] = DEFAULT_FEATURES,
) -> Terrain:
    """A random terrain from ``rng``: a start platform, 0–3 features, a goal platform.

    Sizes grow with ``difficulty`` in [0, 1]: step heights up to 0.05 + 0.20·d m, gap widths up
    to 0.05 + 0.15·d m, slopes up to 10 + 20·d deg, and the goal 0.25–1.2 m ahead, so a goal
    needs one to three jumps; ``stones``: two or three platforms of :data:`STONE_WIDTH`, each
    after a gap, up or down by up to 0.02 + 0.08·d m, some sloped (up to 5 + 15·d deg), and a
    gap after the last. The same generator state gives the same terrain, and a kind not asked
    for draws nothing from ``rng``.

    Args:
        rng: the source of randomness (``np.random.default_rng(seed)``).
        difficulty: 0 (mostly flat, near goal) to 1 (large features, far goal).
        features: the feature kinds to draw from (a subset of :data:`FEATURES`).
    """
    if not 0.0 <= difficulty <= 1.0:
        raise ValueError(f"difficulty must be in [0, 1], found {difficulty}")
    unknown = sorted(set(features) - set(FEATURES))
    if unknown or not features:
        raise ValueError(f"features: unknown {unknown}; valid are {list(FEATURES)}")
    d = difficulty
    segments: list[Segment] = []
    x = float(rng.uniform(0.1, 0.25))
    z = 0.0
    segments.append(Segment(-0.5, 0.0, x, 0.0))
    # at least one feature unless plain ground is among the kinds asked for
    n_features = int(rng.integers(0 if "flat" in features else 1, 2 + round(2 * d)))
    for _ in range(n_features):
        kind = features[int(rng.integers(len(features)))]
        length = float(rng.uniform(0.12, 0.3))
        if x + length > FEATURES_END:
            break
        if kind == "stones":
            x, z = _stones(rng, segments, x, z, length, d)
            continue
        if kind == "gap":
            x += float(rng.uniform(0.04, 0.05 + 0.15 * d))
            segments.append(Segment(x, z, x + length, z))
        elif kind in ("step_up", "step_down"):
            dz = float(rng.uniform(0.03, 0.05 + 0.2 * d))
            z += dz if kind == "step_up" else -dz
            segments.append(Segment(x, z, x + length, z))
        elif kind in ("slope_up", "slope_down"):
            angle = math.radians(float(rng.uniform(5.0, 10.0 + 20.0 * d)))
            dz = length * math.tan(angle) * (1 if kind == "slope_up" else -1)
            segments.append(Segment(x, z, x + length, z + dz))
            z += dz
        else:
            segments.append(Segment(x, z, x + length, z))
        x += length
    # goal platform, possibly after a last step or gap (of the kinds asked for)
    last = [k for k in ("gap", "step_up", "step_down") if k in features]
    if last and rng.random() < 0.5 * d + 0.2:
        kind = last[int(rng.integers(len(last)))]
        if kind == "gap":
            x += float(rng.uniform(0.04, 0.05 + 0.1 * d))
        else:
            dz = float(rng.uniform(0.03, 0.05 + 0.15 * d))
            z += dz if kind == "step_up" else -dz
    goal_lo = max(x + 0.05, float(rng.uniform(0.25, 0.4 + 0.8 * d)))
    goal_hi = goal_lo + float(rng.uniform(0.15, 0.3))
    segments.append(Segment(x, z, goal_hi + 0.3, z))
    return Terrain(f"generated-d{d:.2f}", tuple(segments), (goal_lo, goal_hi), 0.0)


def _stones(
    rng: np.random.Generator, segments: list[Segment], x: float, z: float, width: float, d: float
) -> tuple[float, float]:
    """Append two or three stones from ``x`` (m) at height ``z`` (m), the first ``width`` (m)
    long, each after a gap and the last followed by one; returns where the ground goes on."""
    for i in range(int(rng.integers(2, 4))):
        gap = float(rng.uniform(0.04, 0.05 + 0.15 * d))
        if i > 0:
            width = float(rng.uniform(*STONE_WIDTH))
        if x + gap + width > FEATURES_END:
            if i == 0:
                return x, z  # no room for a stone: no gap either
            break
        x += gap
        z += float(rng.uniform(-1.0, 1.0)) * (0.02 + 0.08 * d)
        dz = 0.0
        if rng.random() < STONE_SLOPED:
            angle = math.radians(float(rng.uniform(5.0, 5.0 + 15.0 * d)))
            dz = width * math.tan(angle) * float(rng.choice((-1.0, 1.0)))
        segments.append(Segment(x, z, x + width, z + dz))
        x += width
        z += dz
    return x + float(rng.uniform(0.04, 0.05 + 0.15 * d)), z


def _merge_collinear(segments: tuple[Segment, ...]) -> list[Segment]:
    """Join touching collinear segments (a flat feature after flat ground, or a straight
    ground written in pieces)."""
    out = [segments[0]]
    for s in segments[1:]:
        last = out[-1]
        if (
            math.isclose(last.x1, s.x0)
            and math.isclose(last.z1, s.z0)
            and math.isclose(last.slope, s.slope, abs_tol=1e-12)
        ):
            out[-1] = Segment(last.x0, last.z0, s.x1, s.z1)
        else:
            out.append(s)
    return out
