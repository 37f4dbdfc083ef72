"""An episode of the planner policy (:func:`leg_env.episode.run_episode`) against its plans.

:func:`summary_lines` tabulates, per jump, where the plan expected the landing and where the
simulation put it; :func:`plot_rollout` overlays planned and simulated CoM, footholds, GRF and
torque ratio (like the paper's Figs. 7–8, simulation for experiment).
"""

from __future__ import annotations

from collections.abc import Sequence
from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt
import numpy as np

from leg_env.control import Phase, Trajectory
from leg_env.episode import Episode
from leg_env.plot import draw_terrain
from leg_env.robot import (
    RobotParams,
    com_offset,
    stance_torque_ratio,
)
from leg_env.terrain import Terrain
from planners.plan import PlanJump, flight_arc, stance_profile

FLIGHT_DT = 0.005
"""s between drawn points of a planned flight arc."""


def summary_lines(r: Episode) -> list[str]:
    """A readable per-jump table and the outcome."""
    lines = [
        f"terrain {r.terrain.name}: goal x in [{r.terrain.goal[0]:.2f}, {r.terrain.goal[1]:.2f}]",
        "jump  segment  foothold (m)      planned (m)       error (cm)  solve (s)  torque ratio",
    ]
    for j in r.jumps:
        planned = (
            "-"
            if j.planned_foothold is None
            else (f"({j.planned_foothold[0]:.3f}, {j.planned_foothold[1]:.3f})")
        )
        err = "-" if j.landing_error_m is None else f"{100 * j.landing_error_m:.1f}"
        lines.append(
            f"{j.index:>4}  {j.segment!s:>7}  ({j.foothold[0]:.3f}, {j.foothold[1]:.3f})  "
            f"{planned:>16}  {err:>10}  {j.decision_time_s:9.3f}  {j.max_torque_ratio:12.2f}"
            + (f"  failure: {j.failure}" if j.failure else "")
        )
    outcome = "SUCCESS" if r.success else f"no success ({r.failure})"
    lines.append(f"outcome: {outcome} after {len(r.jumps)} jump(s)")
    return lines


def _stance_starts(trajectory: Trajectory) -> np.ndarray:
    stance = trajectory.phase == Phase.STANCE
    begin = stance & ~np.concatenate([[False], stance[:-1]])
    return trajectory.t[begin]


def _planned_jump_samples(robot: RobotParams, terrain: Terrain, jump: PlanJump, dt: float):
    """Planned CoM, GRF and torque ratio of one jump at ``dt`` steps from its touchdown."""
    times = np.arange(0.0, jump.stance_time + 1e-12, dt)
    p, _, f = stance_profile(robot, jump, times)
    rel = p - np.asarray(jump.foothold)
    ratio = stance_torque_ratio(robot, rel, f, terrain.slope_angle(jump.segment))
    arc = flight_arc(jump, np.arange(FLIGHT_DT, jump.flight_time + 1e-12, FLIGHT_DT))
    return times, p, f, ratio, arc


def plot_rollout(
    r: Episode, robot: RobotParams, path: str | Path, executed: Sequence[PlanJump] = ()
) -> Path:
    """Planned vs simulated CoM and footholds over the terrain, GRF and torque ratio over time.

    ``executed``: the planned jump behind each action of the episode, in order
    (:attr:`planners.policy.PlannerPolicy.executed`); without them only the simulation and the
    planned footholds are drawn."""
    fig, axes = plt.subplots(3, 1, figsize=(10, 10), gridspec_kw={"height_ratios": [2, 1, 1]})
    ax = axes[0]
    draw_terrain(ax, r.terrain)
    tr = r.trajectory
    if tr is not None:
        com = tr.base + com_offset(robot, tr.q)
        ax.plot(com[:, 0], com[:, 1], color="tab:red", lw=1.8, label="CoM, simulation")
        starts = _stance_starts(tr)
    else:
        starts = np.array([])
    sim_feet = np.array([r.start_foothold] + [j.foothold for j in r.jumps])
    ax.plot(
        sim_feet[:, 0],
        sim_feet[:, 1],
        "o",
        color="tab:red",
        ms=6,
        mfc="none",
        label="footholds, simulation",
    )
    for i, jump in enumerate(executed):
        times, p, f, ratio, arc = _planned_jump_samples(robot, r.terrain, jump, 0.002)
        first = i == 0
        ax.plot(
            p[:, 0],
            p[:, 1],
            color="tab:blue",
            lw=2.5,
            alpha=0.7,
            label="CoM, plan (stance)" if first else None,
        )
        ax.plot(
            arc[:, 0],
            arc[:, 1],
            "--",
            color="tab:blue",
            lw=1.5,
            label="CoM, plan (flight)" if first else None,
        )
        ax.plot(
            *jump.foothold,
            "x",
            color="tab:blue",
            ms=8,
            mew=2,
            label="footholds, plan" if first else None,
        )
        if i < len(starts):
            t0 = starts[i]
            for a, (axis, colour) in enumerate((("x", "tab:blue"), ("z", "tab:orange"))):
                axes[1].plot(
                    t0 + times,
                    f[:, a],
                    "--",
                    color=colour,
                    lw=1.5,
                    label=f"F_{axis} plan" if first else None,
                )
            axes[2].plot(
                t0 + times,
                ratio,
                "--",
                color="tab:purple",
                lw=1.5,
                label="plan" if first else None,
            )
    planned = [j.planned_foothold for j in r.jumps if j.planned_foothold is not None]
    if planned:
        pf = np.array(planned)
        ax.plot(pf[:, 0], pf[:, 1], "x", color="tab:blue", ms=8, mew=2)
    ax.legend(loc="upper left", fontsize=7, ncol=2)
    outcome = "success" if r.success else f"no success ({r.failure})"
    errs = r.landing_errors
    err = f", landing error median {100 * np.median(errs):.1f} cm" if errs else ""
    ax.set_title(f"{r.terrain.name}: {outcome}, {len(r.jumps)} jump(s){err}")
    if tr is not None:
        stance = tr.phase != Phase.FLIGHT
        for a in axes[1:]:
            a.fill_between(
                tr.t, 0, 1, where=stance, transform=a.get_xaxis_transform(), color="0.92", lw=0
            )
        axes[1].plot(tr.t, tr.grf[:, 0], color="tab:blue", lw=1, label="F_x simulation")
        axes[1].plot(tr.t, tr.grf[:, 1], color="tab:orange", lw=1, label="F_z simulation")
        axes[2].plot(
            tr.t,
            np.max(np.abs(tr.tau) / robot.tau_max, axis=1),
            color="tab:purple",
            lw=1,
            label="simulation (applied)",
        )
    axes[1].set_ylabel("GRF (N)")
    axes[1].legend(fontsize=7, ncol=2)
    axes[2].axhline(1.0, color="k", ls=":", lw=1)
    axes[2].set_ylabel("max |τ|/τ_max")
    axes[2].set_xlabel("t (s); stance and settle shaded")
    axes[2].legend(fontsize=7)
    fig.tight_layout()
    fig.savefig(path, dpi=110)
    plt.close(fig)
    return Path(path)
