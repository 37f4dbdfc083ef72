"""``plot_plan``: terrain, CoM path, footholds, stance/flight, GRF and torque ratio (paper's
Figs. 7–8) in one PNG."""

from __future__ import annotations

from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt
import numpy as np

from leg_env.robot import RobotParams
from leg_env.terrain import Terrain
from planners.plan import Plan, flight_arc, stance_profile
from planners.plan_check import check_plan

FLIGHT_POINTS = 60
"""Instants drawn per flight arc."""


def plot_plan(plan: Plan, robot: RobotParams, terrain: Terrain, path: str | Path) -> Path:
    """Write a PNG of ``plan`` to ``path`` and return the path."""
    fig, (ax_path, ax_f, ax_t) = plt.subplots(
        3, 1, figsize=(8, 9), gridspec_kw={"height_ratios": [2, 1, 1]}
    )
    for s in terrain.segments:
        ax_path.fill_between(
            [s.x0, s.x1], [s.z0, s.z1], min(terrain.z_range) - 0.1, color="0.8", lw=0
        )
        ax_path.plot([s.x0, s.x1], [s.z0, s.z1], "k-", lw=1.5)
    goal_z = terrain.height_at(terrain.goal[0])
    ax_path.plot(terrain.goal, [goal_z, goal_z], "g-", lw=5, alpha=0.5, label="goal")
    check = check_plan(plan, robot, terrain) if plan.feasible else None
    t0 = 0.0
    for i, j in enumerate(plan.jumps):
        times = np.linspace(0, j.stance_time, 101)
        p, _, f = stance_profile(robot, j, times)
        ax_path.plot(p[:, 0], p[:, 1], "r-", lw=2, label="stance" if i == 0 else None)
        ax_path.plot(*j.foothold, "ko", ms=6)
        arc = flight_arc(j, np.linspace(0, j.flight_time, FLIGHT_POINTS))
        ax_path.plot(arc[:, 0], arc[:, 1], "b--", lw=1.5, label="flight" if i == 0 else None)
        ax_f.plot(t0 + times, f[:, 0], "C0-", label="F_x" if i == 0 else None)
        ax_f.plot(t0 + times, f[:, 1], "C1-", label="F_z" if i == 0 else None)
        if check is not None:
            tt, rr = check.torque_ratio[i]
            ax_t.plot(t0 + tt, rr, "C3-")
        ax_f.axvspan(t0, t0 + j.stance_time, color="0.9")
        ax_t.axvspan(t0, t0 + j.stance_time, color="0.9")
        t0 += j.stance_time + j.flight_time
    if plan.final is not None:
        ax_path.plot(*plan.final["foothold"], "ks", ms=7, label="final foothold")
    ax_path.set_aspect("equal")
    ax_path.set_xlabel("x (m)")
    ax_path.set_ylabel("z (m)")
    title = f"{terrain.name}: {plan.status}, {len(plan.jumps)} jump(s), {plan.solver}"
    if check is not None:
        title += f", worst torque ratio {check.worst_torque_ratio:.2f}"
    ax_path.set_title(title)
    ax_path.legend(loc="upper left", fontsize=8)
    ax_f.set_ylabel("GRF (N)")
    ax_f.legend(fontsize=8)
    ax_t.axhline(1.0, color="k", ls=":")
    ax_t.set_ylabel("max |τ|/τ_max")
    ax_t.set_xlabel("time (s), stances shaded")
    fig.tight_layout()
    path = Path(path)
    fig.savefig(path, dpi=110)
    plt.close(fig)
    return path
