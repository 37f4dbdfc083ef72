"""Matplotlib drawings of terrains and rollouts (PNG, headless)."""

from __future__ import annotations

from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt
import numpy as np

from leg_env.control import Phase, Trajectory
from leg_env.terrain import Terrain

GROUND_DEPTH = 0.15
"""m of ground drawn below the lowest segment point."""


def draw_terrain(ax: plt.Axes, terrain: Terrain) -> None:
    """Segments as filled blocks, gaps as dark pits, the goal region and the start."""
    z_lo = terrain.z_range[0] - GROUND_DEPTH
    x_lo, x_hi = terrain.x_range
    ax.fill_between([x_lo, x_hi], z_lo - 0.05, z_lo, color="0.15", lw=0, label="pit")
    for s in terrain.segments:
        ax.fill([s.x0, s.x1, s.x1, s.x0], [s.z0, s.z1, z_lo, z_lo], color="#b9a88f", lw=0)
        ax.plot([s.x0, s.x1], [s.z0, s.z1], color="#5a4a32", lw=2)
    lo, hi = terrain.goal
    z_goal = terrain.height_at(lo)
    ax.fill_between([lo, hi], z_goal, z_goal + 0.03, color="tab:green", alpha=0.6, label="goal")
    ax.plot([terrain.start], [terrain.start_height], "v", color="tab:blue", ms=9, label="start")
    ax.set_xlabel("x (m)")
    ax.set_ylabel("z (m)")
    ax.set_aspect("equal")
    ax.set_title(terrain.name)


def save_terrain_png(terrain: Terrain, path: str | Path) -> Path:
    """Draw ``terrain`` alone to a PNG."""
    width = terrain.x_range[1] - terrain.x_range[0]
    fig, ax = plt.subplots(figsize=(max(6.0, 4.0 * width), 3.5))
    draw_terrain(ax, terrain)
    ax.legend(loc="upper left", fontsize=8)
    fig.tight_layout()
    fig.savefig(path, dpi=120)
    plt.close(fig)
    return Path(path)


def save_rollout_png(
    terrain: Terrain,
    trajectory: Trajectory,
    footholds: list[tuple[float, float]],
    path: str | Path,
    tau_max: np.ndarray,
    title: str = "",
) -> Path:
    """CoM path and footholds over the terrain, with GRF and torque ratio against time."""
    fig, axes = plt.subplots(3, 1, figsize=(9, 9), gridspec_kw={"height_ratios": [2, 1, 1]})
    ax = axes[0]
    draw_terrain(ax, terrain)
    ax.plot(trajectory.base[:, 0], trajectory.base[:, 1], color="tab:red", lw=1.5, label="CoM")
    if footholds:
        f = np.array(footholds)
        ax.plot(f[:, 0], f[:, 1], "o", color="k", ms=5, label="footholds")
    ax.legend(loc="upper left", fontsize=8)
    if title:
        ax.set_title(title)
    t = trajectory.t
    stance = trajectory.phase == Phase.STANCE
    for a in axes[1:]:
        a.fill_between(
            t,
            0,
            1,
            where=stance,
            transform=a.get_xaxis_transform(),
            color="0.9",
            lw=0,
            label="stance",
        )
    axes[1].plot(t, trajectory.grf[:, 0], color="tab:blue", lw=1, label="F_x measured")
    axes[1].plot(t, trajectory.grf[:, 1], color="tab:orange", lw=1, label="F_z measured")
    for a, (axis, colour) in enumerate((("x", "tab:blue"), ("z", "tab:orange"))):
        axes[1].plot(
            t,
            np.where(stance, trajectory.grf_cmd[:, a], np.nan),
            "--",
            color=colour,
            lw=1,
            label=f"F_{axis} commanded",
        )
    axes[1].set_ylabel("GRF (N)")
    axes[1].legend(fontsize=7, ncol=3)
    ratio = np.max(np.abs(trajectory.tau) / tau_max, axis=1)
    axes[2].plot(t, ratio, color="tab:purple", lw=1)
    axes[2].axhline(1.0, color="k", ls=":", lw=1)
    axes[2].set_ylabel("max |τ|/τ_max")
    axes[2].set_xlabel("t (s)")
    fig.tight_layout()
    fig.savefig(path, dpi=110)
    plt.close(fig)
    return Path(path)
