"""The terrain as the jump controller asks about it every tick: the ground's height under x,
the edges a flight must clear, the walls of steps, and how high the ground reaches near x.

Scalar and bisect-based (no numpy per call): the controller calls it at 1 kHz.
"""

from __future__ import annotations

import bisect
import math

import numpy as np

from leg_env.terrain import STEP_HEIGHT, Terrain

BIN_WIDTH = 0.02
"""m, width of the bins of :meth:`Ground.top_near`."""


class Ground:
    """Height queries on a terrain, with a table of the highest ground within ``reach`` (m) of
    each bin of x (the base's half-width plus the thigh: above it, neither the base nor the
    knee can touch the ground, so the per-tick check is one comparison)."""

    def __init__(self, terrain: Terrain, reach: float) -> None:
        self._x0 = [s.x0 for s in terrain.segments]
        self._seg = [(s.x0, s.x1, s.z0, s.slope) for s in terrain.segments]
        x_lo, x_hi = terrain.x_range
        lo = x_lo - reach - BIN_WIDTH
        n = int((x_hi + reach - lo) / BIN_WIDTH) + 2
        seg = np.array([(s.x0, s.x1, max(s.z0, s.z1)) for s in terrain.segments])
        i = np.arange(n)
        a, b = lo + i * BIN_WIDTH - reach, lo + (i + 1) * BIN_WIDTH + reach
        near = (seg[None, :, 1] >= a[:, None]) & (seg[None, :, 0] <= b[:, None])
        # a segment reaching into a bin's reach counts with its highest end
        self._top = np.where(near, seg[None, :, 2], -math.inf).max(axis=1).tolist()
        self._bins_x0 = lo

    def _segment(self, x: float) -> tuple[float, float, float, float] | None:
        """(x0, x1, z0, slope) of the segment under x, None over a gap or off the terrain."""
        i = bisect.bisect_right(self._x0, x) - 1
        if i < 0 or x > self._seg[i][1]:
            return None
        return self._seg[i]

    def height(self, x: float) -> float | None:
        """Ground height (m) under x, None over a gap or off the terrain."""
        seg = self._segment(x)
        return None if seg is None else seg[2] + seg[3] * (x - seg[0])

    def slope(self, x: float) -> float | None:
        """dz/dx of the ground under x, None over a gap or off the terrain."""
        seg = self._segment(x)
        return None if seg is None else seg[3]

    def top_near(self, x: float) -> float:
        """The highest ground (m) within the reach of x's bin; +inf off the table."""
        i = int((x - self._bins_x0) / BIN_WIDTH)
        return self._top[i] if 0 <= i < len(self._top) else math.inf

    def last_edge_above(self, x0: float, x1: float, z: float | None) -> float | None:
        """The last x in [x0, x1] the leg must fly clear of: where ground higher than ``z``
        ends, or, for the segment holding ``x1`` (a step up onto the landing), where it
        starts. None if there is no such ground (or ``z`` is None)."""
        if z is None:
            return None
        edge = None
        for sx0, sx1, sz0, slope in self._seg:
            if sx1 < x0 or sx0 > x1:
                continue
            if max(sz0, sz0 + slope * (sx1 - sx0)) > z + STEP_HEIGHT:
                x = sx0 if sx0 <= x1 <= sx1 else sx1
                edge = x if edge is None else max(edge, x)
        return edge

    def near_corner(self, x: float, within: float) -> bool:
        """Whether x (m) lies on a segment within ``within`` (m) of a corner where the ground
        turns down: the segment's end, where a gap, a step down or a steeper slope down
        begins, or its start, where it begins one (a convex corner)."""
        i = bisect.bisect_right(self._x0, x) - 1
        if i < 0 or x > self._seg[i][1]:
            return False
        return (self._seg[i][1] - x <= within and self._turns_down(i)) or (
            x - self._x0[i] <= within and i > 0 and self._turns_down(i - 1)
        )

    def _turns_down(self, i: int) -> bool:
        """Whether the ground turns down at the end of segment i (or the terrain ends)."""
        x0, x1, z0, slope = self._seg[i]
        if i + 1 == len(self._seg) or self._x0[i + 1] > x1:
            return True  # a gap or the terrain's end
        _, _, z_next, slope_next = self._seg[i + 1]
        return z_next < z0 + slope * (x1 - x0) or slope_next < slope

    def through_riser(self, x_prev: float, z_prev: float, x: float) -> bool:
        """Whether a point moving from (x_prev, z_prev) to x (m) enters the segment under x
        through its start, below its top: into the wall of a step up, not down onto it."""
        i = bisect.bisect_right(self._x0, x) - 1
        return i >= 0 and x_prev < self._x0[i] and z_prev < self._seg[i][2]
