"""Torque bounding matrices X_d (the paper's (7)–(11)) and their inscribed polygons.

With joint limits τ_max,i the torque constraint ‖diag(1/τ_max) Jᵀ(p) F‖_∞ ≤ 1 is bounded by the
2-norm, so per cell d the matrix X_d ⪰ G_n G_nᵀ (G_n = J(p_n) diag(1/τ_max)) at the cell's sample
points gives FᵀX_dF ≤ 1 ⇒ |τ_i| ≤ τ_max,i at those points. Equal limits reduce this to the
paper's F X F ≤ τ_max² scaled by τ_max². X_d minimises tr X_d (W = I) in one stacked SDP for all
cells (one cvxpy compile; faster than one SDP per cell, see ``benchmarks/ellipsoid_samples.py``).
Between sample points the bound is not guaranteed — the planner re-checks true torques densely.

Results are cached on disk by :mod:`planners.miqcp.sdp_cache`, keyed by the robot parameters,
resolution, sample count and slope.
"""

from __future__ import annotations

import hashlib
import json
import math

import cvxpy as cp
import numpy as np

from leg_env.config import to_dict
from leg_env.robot import RobotParams, com_jacobian
from planners.miqcp.sdp_cache import FORMAT_VERSION, cached_matrices
from planners.miqcp.workspace import Workspace, sample_cell


def normalized_jacobians(robot: RobotParams, points: np.ndarray, slope_rad: float) -> np.ndarray:
    """G = J(p) diag(1/τ_max) at ``points`` (m), shape (n, 2, 2): τ_i/τ_max,i = (Gᵀ F)_i,
    with J of the round foot's contact point on that slope (:func:`com_jacobian`)."""
    return com_jacobian(robot, points, slope_rad) / robot.tau_max[None, None, :]


def solve_bounding_matrices(
    robot: RobotParams, workspace: Workspace, sdp_points: int = 0
) -> np.ndarray:
    """Minimum-trace X_d ⪰ G_n G_nᵀ for every cell, from one stacked SDP; shape (N_d, 2, 2)."""
    xs = [cp.Variable((2, 2), PSD=True) for _ in workspace.cells]
    grams = sample_grams(robot, workspace, sdp_points)
    cons = [x >> gg for x, cell_grams in zip(xs, grams) for gg in cell_grams]
    prob = cp.Problem(cp.Minimize(sum(cp.trace(x) for x in xs)), cons)
    prob.solve(solver=cp.CLARABEL)
    if prob.status != cp.OPTIMAL:
        raise RuntimeError(f"torque SDP: solver status {prob.status}")
    out = np.array([x.value for x in xs])
    out = 0.5 * (out + np.transpose(out, (0, 2, 1)))
    # the interior-point solution meets the LMIs to ~1e-8; lift it so they hold exactly
    for d, cell_grams in enumerate(grams):
        worst = float(np.linalg.eigvalsh(cell_grams - out[d]).max())
        if worst > 0:
            out[d] += (worst + 1e-12) * np.eye(2)
    return out


def sample_grams(robot: RobotParams, workspace: Workspace, sdp_points: int) -> list[np.ndarray]:
    """Per cell, G Gᵀ at its SDP sample points, shape (n, 2, 2): X_d must dominate each."""
    out = []
    for cell in workspace.cells:
        g = normalized_jacobians(robot, sample_cell(cell, sdp_points), workspace.slope_rad)
        out.append(g @ np.transpose(g, (0, 2, 1)))
    return out


def _key(robot: RobotParams, slope_rad: float, n_r: int, n_theta: int, sdp_points: int) -> str:
    data = json.dumps(
        {
            "v": FORMAT_VERSION,
            "robot": to_dict(robot),
            "slope": round(slope_rad, 12),
            "n_r": n_r,
            "n_theta": n_theta,
            "sdp_points": sdp_points,
        },
        sort_keys=True,
    )
    return hashlib.sha256(data.encode()).hexdigest()[:20]


def bounding_matrices(
    robot: RobotParams, workspace: Workspace, n_r: int, n_theta: int, sdp_points: int = 0
) -> np.ndarray:
    """X_d for ``workspace``, read from the checked disk cache or computed and stored there."""
    return cached_matrices(
        _key(robot, workspace.slope_rad, n_r, n_theta, sdp_points),
        (len(workspace.cells), 2, 2),
        sample_grams(robot, workspace, sdp_points),
        lambda: solve_bounding_matrices(robot, workspace, sdp_points),
    )


def polygon_rows(x: np.ndarray, sides: int) -> tuple[np.ndarray, float]:
    """Rows ``C F <= c`` of the regular n-gon inscribed in the ellipse FᵀXF ≤ 1.

    With X = L Lᵀ, u = Lᵀ F maps the ellipse to the unit disc; the inscribed n-gon's facets are
    ``n_i·u <= cos(π/n)``, so ``C = N Lᵀ`` and every F of the polygon has FᵀXF ≤ 1.
    """
    lower = np.linalg.cholesky(x)
    ang = 2 * math.pi * np.arange(sides) / sides
    normals = np.stack([np.cos(ang), np.sin(ang)], axis=1)
    return normals @ lower.T, math.cos(math.pi / sides)


def ellipse_area(x: np.ndarray) -> float:
    """Area of {F : FᵀXF ≤ 1} (N²)."""
    return math.pi / math.sqrt(float(np.linalg.det(x)))
