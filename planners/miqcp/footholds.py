"""Foothold choice Ξ (the paper's (13)–(14)) and the friction cone per segment slope ((15)).

Footholds lie on their segment, ``edge_margin`` away from its ends (the builder writes Ξ in
disaggregated form: one foothold copy per segment, scaled by its Ξ, the convex hull of the
union of the segments); the friction cone and the unilateral condition are imposed on the free
GRF coefficients, which by the convex-hull property of Bézier curves holds the whole GRF profile
inside the (convex) cone — exact, not only at samples. Big-M values are per row, from the force
box.
"""

from __future__ import annotations

import math

import numpy as np

from leg_env.terrain import Segment


def friction_rows(slope_rad: float, mu: float) -> np.ndarray:
    """Rows R with R·F <= 0 ⇔ F in the cone rotated to the slope (paper's (15))."""
    c, s = math.cos(slope_rad), math.sin(slope_rad)
    tangent, normal = np.array([c, s]), np.array([-s, c])
    return np.stack([tangent - mu * normal, -tangent - mu * normal, -normal])


def standable(segment: Segment, mu: float, weight: float) -> bool:
    """Whether the fixed first GRF coefficient (0, m·g) is inside the segment's cone."""
    return bool(np.all(friction_rows(segment.angle, mu) @ np.array([0.0, weight]) <= 1e-12))
