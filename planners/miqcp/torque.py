"""Torque bounding matrices X_d (the paper's (7)–(11)) and their inscribed polygons.

With joint limits τ_max,i the torque constraint ‖diag(1/τ_max) Jᵀ(p) F‖_∞ ≤ 1 is bounded by the
2-norm, so per cell d the matrix X_d ⪰ G_n G_nᵀ (G_n = J(p_n) diag(1/τ_max)) at the cell's sample
points gives FᵀX_dF ≤ 1 ⇒ |τ_i| ≤ τ_max,i at those points. Equal limits reduce this to the
paper's F X F ≤ τ_max² scaled by τ_max². X_d minimises tr X_d (W = I) in one stacked SDP for all
cells (one cvxpy compile; faster than one SDP per cell, see ``benchmarks/ellipsoid_samples.py``).
Between sample points the bound is not guaranteed — the planner re-checks true torques densely.

Results are cached on disk under ``$LEGJUMP_CACHE`` (default ``~/.cache/legjump``), keyed by the
robot parameters, resolution, sample count and slope.
"""

from __future__ import annotations

import hashlib
import json
import math
import os
from pathlib import Path

import cvxpy as cp
import numpy as np

from leg_env.config import to_dict
from leg_env.robot import RobotParams, com_jacobian
from planners.miqcp.workspace import Workspace, sample_cell

CACHE_VERSION = 2  # 2: contact-point Jacobian of the rolling foot
"""Bumped whenever the cell or SDP construction changes, so old cache files are not reused."""


def cache_dir() -> Path:
    """``$LEGJUMP_CACHE`` or ``~/.cache/legjump``."""
    return Path(os.environ.get("LEGJUMP_CACHE", Path.home() / ".cache" / "legjump"))


def normalized_jacobians(robot: RobotParams, points: np.ndarray, slope_rad: float) -> np.ndarray:
    """G = J(p) diag(1/τ_max) at ``points`` (m), shape (n, 2, 2): τ_i/τ_max,i = (Gᵀ F)_i,
    with J of the round foot's contact point on that slope (:func:`com_jacobian`)."""
    return com_jacobian(robot, points, slope_rad) / robot.tau_max[None, None, :]


def solve_bounding_matrices(
    robot: RobotParams, workspace: Workspace, sdp_points: int = 0
) -> np.ndarray:
    """Minimum-trace X_d ⪰ G_n G_nᵀ for every cell, from one stacked SDP; shape (N_d, 2, 2)."""
    xs = [cp.Variable((2, 2), PSD=True) for _ in workspace.cells]
    cons = []
    for x, cell in zip(xs, workspace.cells):
        for g in normalized_jacobians(robot, sample_cell(cell, sdp_points), workspace.slope_rad):
            cons.append(x >> g @ g.T)
    prob = cp.Problem(cp.Minimize(sum(cp.trace(x) for x in xs)), cons)
    prob.solve(solver=cp.CLARABEL)
    if prob.status != cp.OPTIMAL:
        raise RuntimeError(f"torque SDP: solver status {prob.status}")
    out = np.array([x.value for x in xs])
    out = 0.5 * (out + np.transpose(out, (0, 2, 1)))
    # the interior-point solution meets the LMIs to ~1e-8; lift it so they hold exactly
    for d, cell in enumerate(workspace.cells):
        gs = normalized_jacobians(robot, sample_cell(cell, sdp_points), workspace.slope_rad)
        worst = max(float(np.linalg.eigvalsh(g @ g.T - out[d]).max()) for g in gs)
        if worst > 0:
            out[d] += (worst + 1e-12) * np.eye(2)
    return out


def _key(robot: RobotParams, slope_rad: float, n_r: int, n_theta: int, sdp_points: int) -> str:
    data = json.dumps(
        {
            "v": CACHE_VERSION,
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
    """X_d for ``workspace``, read from the disk cache or computed and stored there."""
    path = cache_dir() / f"torque-{_key(robot, workspace.slope_rad, n_r, n_theta, sdp_points)}.npy"
    if path.is_file():
        x = np.load(path)
        if x.shape == (len(workspace.cells), 2, 2):
            return x
    x = solve_bounding_matrices(robot, workspace, sdp_points)
    path.parent.mkdir(parents=True, exist_ok=True)
    tmp = path.with_suffix(f".{os.getpid()}.tmp.npy")
    np.save(tmp, x)
    tmp.replace(path)
    return x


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
