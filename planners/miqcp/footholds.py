"""Foothold choice Ξ (the paper's (13)–(14)) and the friction cone per segment slope ((15)).

Footholds lie on their segment, ``edge_margin`` away from its ends; the friction cone and the
unilateral condition are imposed on the free GRF coefficients, which by the convex-hull property
of Bézier curves holds the whole GRF profile inside the (convex) cone — exact, not only at
samples. Big-M values are per row, from the terrain's extent and the force box.
"""

from __future__ import annotations

import math

import cvxpy as cp
import numpy as np

from leg_env.terrain import Segment, Terrain


def friction_rows(slope_rad: float, mu: float) -> np.ndarray:
    """Rows R with R·F <= 0 ⇔ F in the cone rotated to the slope (paper's (15))."""
    c, s = math.cos(slope_rad), math.sin(slope_rad)
    tangent, normal = np.array([c, s]), np.array([-s, c])
    return np.stack([tangent - mu * normal, -tangent - mu * normal, -normal])


def standable(segment: Segment, mu: float, weight: float) -> bool:
    """Whether the fixed first GRF coefficient (0, m·g) is inside the segment's cone."""
    return bool(np.all(friction_rows(segment.angle, mu) @ np.array([0.0, weight]) <= 1e-12))


def foothold_rows(
    foot: cp.Variable, xi: cp.Expression, segments: list[Segment], margin: float, terrain: Terrain
) -> list[cp.Constraint]:
    """Ξ_ξ ⇒ foot on segment ξ, with per-row big-M from the terrain's bounding box."""
    x_lo, x_hi = terrain.x_range
    z_lo, z_hi = terrain.z_range
    rows = [cp.sum(xi) == 1]
    for k, seg in enumerate(segments):
        lo, hi = seg.x0 + margin, seg.x1 - margin
        m_lo, m_hi = lo - x_lo, x_hi - hi
        corners = [z - seg.slope * x - seg.offset for x in (x_lo, x_hi) for z in (z_lo, z_hi)]
        m_up, m_dn = max(max(corners), 0.0), max(-min(corners), 0.0)
        off = 1 - xi[k]
        line = foot[1] - seg.slope * foot[0] - seg.offset
        rows += [
            foot[0] >= lo - m_lo * off,
            foot[0] <= hi + m_hi * off,
            line <= m_up * off,
            line >= -m_dn * off,
        ]
    return rows
