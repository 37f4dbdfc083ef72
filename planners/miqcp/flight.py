"""Ballistic flight (the paper's (12)) with McCormick envelopes on a grid (Sec. II-C).

landing = take-off + v·T - [0, g/2·T²] has the bilinear v·T and the square T². The paper
relaxes v·T by McCormick envelopes on a (v × T) grid and T² by a piecewise-affine function,
which lets the optimizer land where no real flight lands; a second, fixed-T solve is then
needed and the relaxation's choice of route can be the wrong one.

Here T is restricted to a fine grid t_1 < … < t_K (``flight_time_step``) chosen by binaries
λ_k, Σλ_k = 1, and v is disaggregated over the grid, v = Σ v_k, λ_k·v_lo ≤ v_k ≤ λ_k·v_hi.
Then v·T = Σ t_k v_k and T² = Σ t_k² λ_k are linear and EXACT: on the cell {T = t_k} × [v_lo,
v_hi] the McCormick envelope of v·T collapses to t_k·v, and the disaggregation is the convex
hull of the union of the K cells (the tightest LP relaxation). The MILP optimum is the global
optimum over flight times on the grid; the continuous-T optimum differs by at most what a
``flight_time_step`` shift of T costs.
"""

from __future__ import annotations

import numpy as np

from planners.miqcp.config import PlannerConfig


def flight_grid(cfg: PlannerConfig) -> np.ndarray:
    """Flight times (s) the planner chooses from: ``flight_time`` range, ``flight_time_step``
    apart, both ends included."""
    lo, hi = cfg.flight_time
    k = max(round((hi - lo) / cfg.flight_time_step), 1)
    return np.linspace(lo, hi, k + 1)
