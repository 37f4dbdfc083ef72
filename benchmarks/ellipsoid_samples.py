"""Torque bounding ellipses X_d: area against sample points per cell (the paper's Fig. 4), and
how conservative the vertex-only bound is.

For each cell of Ω (flat ground, default N_r × N_θ) the minimum-trace X_d ⪰ G Gᵀ is solved with
N_n sample points (the vertices, then interior points of :func:`sample_cell`); the area of
{F : FᵀX_dF ≤ 1} is reported relative to the vertex-only one (a smaller area = a tighter bound,
more points = safer between the points). Conservativeness: for the vertex-only X_d, the largest
TRUE torque ratio max_i |τ_i|/τ_max,i over random points inside each cell and forces F on the
ellipse boundary FᵀX_dF = 1 (> 1 means the bound is not safe everywhere in the cell, which is
why the planner re-checks true torques densely), and the median and least of that ratio: the
share of the leg's true torque capacity that the bound lets a GRF use (the ellipse bounds the
2-norm of the torques over the cell's vertices, the limit is per joint; the least share is why
the planner's refinement uses true-torque rows between the paper's samples). Prints a markdown
table and writes ``benchmarks/results/ellipsoid_samples.json`` and ``ellipsoid_samples.png``.

    python benchmarks/ellipsoid_samples.py
"""

from __future__ import annotations

import sys
import time
from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt
import numpy as np

from agents.cli import run_script
from agents.markdown import pipe_table
from agents.stamp import write_result
from leg_env.robot import load_robot
from planners import load_planner_config
from planners.miqcp.torque import (
    ellipse_area,
    normalized_jacobians,
    solve_bounding_matrices,
)
from planners.miqcp.workspace import build_workspace

OUT = Path(__file__).parent / "results" / "ellipsoid_samples.json"
SAMPLES = [0, 6, 8, 10, 12, 16, 20, 28]
"""0 = the cell's vertices (4 or 5)."""


def inside_points(cell, n: int, rng) -> np.ndarray:
    lo, hi = cell.vertices.min(axis=0), cell.vertices.max(axis=0)
    pts = rng.uniform(lo, hi, (n * 4, 2))
    return pts[cell.contains(pts)][:n]


def main() -> None:
    robot = load_robot()
    cfg = load_planner_config()
    ws = build_workspace(robot, 0.0, cfg.n_r, cfg.n_theta)
    areas = {}
    times = {}
    for n in SAMPLES:
        t0 = time.perf_counter()
        xs = solve_bounding_matrices(robot, ws, n)
        times[n] = time.perf_counter() - t0
        areas[n] = [ellipse_area(x) for x in xs]
    rel = {n: (np.array(areas[n]) / np.array(areas[0])).tolist() for n in SAMPLES}
    # conservativeness of the vertex-only bound
    rng = np.random.default_rng(0)
    x0 = solve_bounding_matrices(robot, ws, 0)
    ang = np.linspace(0, 2 * np.pi, 181)[:-1]
    u = np.stack([np.cos(ang), np.sin(ang)], axis=1)
    worst, median, least = [], [], []
    for x, cell in zip(x0, ws.cells):
        forces = np.linalg.solve(np.linalg.cholesky(x).T, u.T).T  # FᵀXF = 1
        g = normalized_jacobians(robot, inside_points(cell, 400, rng), ws.slope_rad)  # (n, 2, 2)
        tau = np.einsum("nij,fi->nfj", g, forces)  # normalised torques
        ratio = np.abs(tau).max(axis=2)  # true torque ratio per (point, force)
        worst.append(float(ratio.max()))
        median.append(float(np.median(ratio)))
        least.append(float(ratio.min()))
    result = {
        "samples": SAMPLES,
        "relative_area": rel,
        "sdp_s": times,
        "worst_inside_ratio": worst,
        "median_inside_ratio": median,
        "least_inside_ratio": least,
    }
    result["table"] = table(result)
    print(result["table"])
    fig, (a1, a2) = plt.subplots(1, 2, figsize=(10, 4))
    xs_n = [4.5 if n == 0 else n for n in SAMPLES]
    a1.plot(xs_n, [np.mean(rel[n]) for n in SAMPLES], "o-", label="mean over cells")
    a1.fill_between(xs_n, [min(rel[n]) for n in SAMPLES], [max(rel[n]) for n in SAMPLES],
                    alpha=0.3, label="min–max")  # fmt: skip
    a1.set_xlabel("sample points per cell N_n (first: the vertices)")
    a1.set_ylabel("ellipse area / vertex-only area")
    a1.set_title("bounding ellipse area (paper Fig. 4)")
    a1.legend()
    a2.bar(range(len(worst)), worst, label="worst")
    a2.bar(range(len(least)), least, label="least")
    a2.axhline(1.0, color="k", lw=0.8)
    a2.set_xlabel("cell d")
    a2.set_ylabel("true |τ|/τ_max inside the cell")
    a2.legend()
    a2.set_title("vertex-only X_d: F on FᵀX_dF = 1")
    fig.tight_layout()
    OUT.parent.mkdir(parents=True, exist_ok=True)
    fig.savefig(OUT.with_suffix(".png"), dpi=90)
    write_result(OUT, result)
    print(f"wrote {OUT} and {OUT.with_suffix('.png')}")


def table(result: dict) -> str:
    """The headline tables (markdown): the ellipse areas per sample count, and the true torque
    ratio inside each cell under the vertex-only bound."""
    areas = [
        [
            "vertices" if n == 0 else str(n),
            f"{np.mean(r):.4f}",
            f"{np.min(r):.4f}",
            f"{np.max(r):.4f}",
            f"{t:.3f}",
        ]
        for n, r, t in zip(
            result["samples"],
            result["relative_area"].values(),
            result["sdp_s"].values(),
            strict=True,
        )
    ]
    worst, median, least = (result[f"{k}_inside_ratio"] for k in ("worst", "median", "least"))
    inside = [
        [str(d), f"{w:.3f}", f"{m:.3f}", f"{lo:.3f}"]
        for d, (w, m, lo) in enumerate(zip(worst, median, least, strict=True))
    ]
    return "\n\n".join(
        [
            pipe_table(
                ["N_n", "mean area / vertex-only", "min", "max", "SDP s (all cells)"], areas
            ),
            pipe_table(
                [
                    "cell",
                    "true torque ratio inside, F on the X_d boundary: worst",
                    "median",
                    "least",
                ],
                inside,
            ),
            f"worst over all cells: {max(worst):.3f} (1 = the bound is exact at the worst point); "
            f"least: {min(least):.3f} (the share of the true capacity the bound allows there)",
        ]
    )


if __name__ == "__main__":
    sys.exit(run_script("ellipsoid_samples.py", main))
