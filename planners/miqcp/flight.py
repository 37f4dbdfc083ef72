"""Ballistic flight (the paper's (12)) with McCormick envelopes on a grid (Sec. II-C).

landing = take-off + v·T - [0, g/2·T²] has the bilinear v·T and the square T². The search
model relaxes v·T by the convex hull of McCormick envelopes over an (n_T × n_v) grid of
(T, v) cells — one binary per cell, variables disaggregated per cell — and replaces T² by the
piecewise-affine secant on the same T intervals (error at most ΔT²/4 per interval, exact at the
breakpoints). The McCormick error of a cell is at most ΔT·Δv/4. The polish model fixes T (a
Parameter), which makes the flight exact and linear.
"""

from __future__ import annotations

import cvxpy as cp
import numpy as np


def mccormick_bounds(v: np.ndarray, t: np.ndarray, v_lo, v_hi, t_lo, t_hi):
    """Lower and upper McCormick envelopes of v·t on the box [v_lo, v_hi] × [t_lo, t_hi]."""
    lower = np.maximum(t_lo * v + v_lo * t - t_lo * v_lo, t_hi * v + v_hi * t - t_hi * v_hi)
    upper = np.minimum(t_hi * v + v_lo * t - t_hi * v_lo, t_lo * v + v_hi * t - t_lo * v_hi)
    return lower, upper


def secant_square(t: np.ndarray, breaks: np.ndarray) -> np.ndarray:
    """Piecewise-affine secant of t² with the given breakpoints (what the model uses)."""
    i = np.clip(np.searchsorted(breaks, t, side="right") - 1, 0, len(breaks) - 2)
    a, b = breaks[i], breaks[i + 1]
    return (a + b) * t - a * b


def grid_product(v: cp.Expression, t: cp.Expression, v_breaks, t_breaks, name: str):
    """w ≈ v·t on a grid: returns (w, T-interval indicators λ (n_T,), T per interval, rows).

    One binary per grid cell (i, j); disaggregated copies of v, t and w per cell bounded by the
    cell and tied by its McCormick envelope — the convex hull of the union of the envelopes.
    """
    nt, nv = len(t_breaks) - 1, len(v_breaks) - 1
    y = cp.Variable((nt, nv), boolean=True, name=f"{name}_cell")
    tc = cp.Variable((nt, nv), name=f"{name}_t")
    vc = cp.Variable((nt, nv), name=f"{name}_v")
    wc = cp.Variable((nt, nv), name=f"{name}_w")
    tl = np.repeat(t_breaks[:-1, None], nv, axis=1)
    th = np.repeat(t_breaks[1:, None], nv, axis=1)
    vl = np.repeat(v_breaks[None, :-1], nt, axis=0)
    vh = np.repeat(v_breaks[None, 1:], nt, axis=0)
    rows = [
        cp.sum(y) == 1,
        cp.sum(tc) == t,
        cp.sum(vc) == v,
        cp.multiply(tl, y) <= tc,
        tc <= cp.multiply(th, y),
        cp.multiply(vl, y) <= vc,
        vc <= cp.multiply(vh, y),
        wc >= cp.multiply(tl, vc) + cp.multiply(vl, tc) - cp.multiply(tl * vl, y),
        wc >= cp.multiply(th, vc) + cp.multiply(vh, tc) - cp.multiply(th * vh, y),
        wc <= cp.multiply(th, vc) + cp.multiply(vl, tc) - cp.multiply(th * vl, y),
        wc <= cp.multiply(tl, vc) + cp.multiply(vh, tc) - cp.multiply(tl * vh, y),
    ]
    return cp.sum(wc), cp.sum(y, axis=1), cp.sum(tc, axis=1), rows


def flight_search(v_to, t, cfg_v, t_breaks, name: str):
    """McCormick landing displacement terms: (w_x, w_z, s ≈ T²) and rows for one jump."""
    (vx_b, vz_b) = cfg_v
    wx, lam_x, t_x, rows_x = grid_product(v_to[0], t, vx_b, t_breaks, f"{name}_x")
    wz, lam_z, _, rows_z = grid_product(v_to[1], t, vz_b, t_breaks, f"{name}_z")
    a, b = t_breaks[:-1], t_breaks[1:]
    square = cp.sum(cp.multiply(a + b, t_x)) - cp.sum(cp.multiply(a * b, lam_x))
    return wx, wz, square, [*rows_x, *rows_z, lam_x == lam_z]
