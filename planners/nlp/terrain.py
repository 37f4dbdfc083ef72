"""The terrain as one smooth height function, and the edge penalty that replaces the foothold
choice (the paper's NLP of Sec. IV-C, Fig. 9(b)).

Smoothing. Each segment i gets a window W_i(x) that is 1 on the segment farther than ε from
its ends and falls to 0 at ε beyond them, by the quintic smoothstep S(τ) = τ³(10 − 15τ + 6τ²)
(τ clamped to [0, 1]; S, S' and S'' are continuous, so the height is C²). The height is

    h(x) = Σ_i W_i(x) · z_i(x) + (1 − Σ_i W_i(x)) · z_floor,

z_i the line of segment i (extended by ε past its ends) and z_floor ``gap_depth`` below the
lowest segment. At a step the two windows add up to 1 (S(τ) + S(1 − τ) = 1), so the height
blends one line into the other over 2ε; over a gap wider than 2ε it goes down to z_floor.
Farther than ε = ``terrain_smoothing`` from every segment end, h is the terrain exactly.

Edge penalty. E(x) = 1 − Σ_i S((x − x0_i)/δ)·S((x1_i − x)/δ), δ = ``edge_width``: 0 on a
segment farther than δ from its ends, 1 at an end and over every gap. The cost adds
``edge_weight`` · E at each landing foothold.
"""

from __future__ import annotations

import casadi as ca
import numpy as np

from leg_env.terrain import Terrain
from planners.nlp.config import NlpConfig


def smoothstep(tau):
    """The quintic smoothstep of ``tau`` clamped to [0, 1] (CasADi or numpy values)."""
    t = ca.fmin(ca.fmax(tau, 0.0), 1.0)
    return t**3 * (10.0 - 15.0 * t + 6.0 * t**2)


class SmoothTerrain:
    """The smooth height (m), its slope dh/dx and the edge penalty of one terrain.

    :meth:`height` and :meth:`edge_penalty` build expressions of their argument;
    :meth:`evaluate` gives all three at one x (a CasADi expression or a number), :meth:`at`
    at an array of x (m) as numpy arrays.
    """

    def __init__(self, terrain: Terrain, config: NlpConfig) -> None:
        self.terrain = terrain
        self.eps = config.terrain_smoothing
        self.delta = config.edge_width
        self.floor = terrain.z_range[0] - config.gap_depth
        x = ca.SX.sym("x")
        h = self.height(x)
        self._eval = ca.Function(
            "smooth_terrain", [x], [h, ca.jacobian(h, x), self.edge_penalty(x)]
        )

    def height(self, x):
        """h(x) (m), continuous and C² in x (m)."""
        eps, total, weights = self.eps, 0.0, 0.0
        for s in self.terrain.segments:
            w = smoothstep((x - s.x0 + eps) / (2 * eps)) * smoothstep((s.x1 + eps - x) / (2 * eps))
            total += w * (s.z0 + s.slope * (x - s.x0))
            weights += w
        return total + (1.0 - weights) * self.floor

    def evaluate(self, x):
        """(h, dh/dx, E) at one x: a CasADi expression (a foothold variable) or a number."""
        return self._eval(x)

    def edge_penalty(self, x):
        """E(x) in [0, 1]: 1 at segment ends and over gaps, 0 farther than δ inside."""
        inside = 0.0
        for s in self.terrain.segments:
            inside += smoothstep((x - s.x0) / self.delta) * smoothstep((s.x1 - x) / self.delta)
        return 1.0 - inside

    def at(self, x) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """(h, dh/dx, E) at the points ``x`` (m), as arrays of x's shape."""
        xs = np.atleast_1d(np.asarray(x, dtype=float))
        out = [np.empty_like(xs) for _ in range(3)]
        for k, xk in enumerate(xs.ravel()):
            for o, v in zip(out, self._eval(xk), strict=True):
                o.flat[k] = float(v)
        shape = np.shape(x)
        return tuple(o.reshape(shape) for o in out)  # type: ignore[return-value]
