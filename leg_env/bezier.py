"""Bézier curves in the Bernstein basis, and their exact integration (the paper's (1)–(2)).

A Bézier curve of order M on ``[0, T]`` is ``f(t) = Σ_i a_i · b_{i,M}(t/T)``. Its integral from 0
is a Bézier curve of order ``M + 1`` whose coefficients are ``c_0 = x0`` and
``c_{j+1} = c_j + T/(M+1) · a_j``. The env and the planner both integrate GRF → velocity →
position with these functions, so they agree to rounding error.
"""

from __future__ import annotations

import math

import numpy as np

GRF_ORDER = 5
"""Order M of the GRF Bézier curves (the paper's M = 5: 6 coefficients per axis)."""


def bernstein(order: int, s: np.ndarray) -> np.ndarray:
    """Bernstein basis of ``order`` at phases ``s`` in [0, 1]; shape ``s.shape + (order + 1,)``."""
    s = np.asarray(s, dtype=float)[..., None]
    i = np.arange(order + 1)
    binom = np.array([math.comb(order, k) for k in i], dtype=float)
    return binom * s**i * (1.0 - s) ** (order - i)


def evaluate(coeffs: np.ndarray, t: np.ndarray, duration: float) -> np.ndarray:
    """Value of the curve with ``coeffs[..., M + 1]`` at times ``t`` (s) on ``[0, duration]``."""
    coeffs = np.asarray(coeffs, dtype=float)
    basis = bernstein(coeffs.shape[-1] - 1, np.asarray(t, dtype=float) / duration)
    return basis @ coeffs if coeffs.ndim == 1 else np.einsum("...k,...k->...", basis, coeffs)


def integration_matrix(order: int, duration: float) -> tuple[np.ndarray, np.ndarray]:
    """Linear map of integration: ``c = A @ a + e * x0``.

    Args:
        order: M, the order of the integrand.
        duration: T (s).

    Returns:
        ``A`` of shape (M + 2, M + 1) and ``e`` of shape (M + 2,) so that ``c`` holds the
        order-(M + 1) coefficients of ``x0 + ∫_0^t f``.
    """
    h = duration / (order + 1)
    a = np.tril(np.full((order + 2, order + 1), h), k=-1)
    e = np.ones(order + 2)
    return a, e


def phi_matrix(order: int, duration: float) -> np.ndarray:
    """The paper's Φ of (2): ``(M+1)/T · Φ · c = [a; x0]`` for the integral coefficients ``c``."""
    n = order + 2
    phi = np.zeros((n, n))
    for i in range(n - 1):
        phi[i, i] = -1.0
        phi[i, i + 1] = 1.0
    phi[n - 1, 0] = duration / (order + 1)
    return phi


def integrate(coeffs: np.ndarray, duration: float, initial: np.ndarray | float) -> np.ndarray:
    """Coefficients of ``initial + ∫_0^t f`` (order + 1) for ``coeffs`` along the last axis."""
    coeffs = np.asarray(coeffs, dtype=float)
    h = duration / coeffs.shape[-1]
    initial = np.asarray(initial, dtype=float)[..., None]
    return np.concatenate([initial, initial + h * np.cumsum(coeffs, axis=-1)], axis=-1)


def com_curves(
    grf: np.ndarray, mass: float, com: np.ndarray, vel: np.ndarray, duration: float, gravity: float
) -> tuple[np.ndarray, np.ndarray]:
    """Bézier coefficients of the point mass's position (2, M + 3) and velocity (2, M + 2)
    over a stance of ``duration`` (s) under the GRF ``grf`` (2, M + 1) (N, world x and z)
    from ``com`` (m) and ``vel`` (m/s): the paper's (1)–(2), as the planner integrates it."""
    acc = np.asarray(grf, dtype=float) / mass
    acc[1] -= gravity
    v = integrate(acc, duration, np.asarray(vel, dtype=float))
    return integrate(v, duration, np.asarray(com, dtype=float)), v
