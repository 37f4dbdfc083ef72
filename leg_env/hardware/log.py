"""Per-tick logs of hardware episodes: one ``.npz`` per episode, one array per column.

``numpy.load(path)`` gives the columns of :data:`COLUMNS` (one entry per control tick) and
``meta`` (a JSON string: terrain, robot name, rig flags, how the episode ended).
``pandas.DataFrame({c: z[c] for c in COLUMNS})`` makes a table of it. :func:`plot_log` draws
joints, desired against applied torques, the base path over the terrain, and the link's drops
and latency (``legjump log FILE --png out.png``).
"""

from __future__ import annotations

import json
import math
from pathlib import Path
from typing import Any

import numpy as np

COLUMNS = (
    "t",  # s since reset (the reading's rig time minus the reset's)
    "wall",  # s since reset, the controller's monotonic clock
    "seq",  # the reading's sequence number
    "q_hip",  # rad
    "q_knee",  # rad
    "dq_hip",  # rad/s
    "dq_knee",  # rad/s
    "boom_yaw",  # rad (m for a planar rig: base x)
    "boom_pitch",  # rad (m for a planar rig: base z)
    "boom_roll",  # rad, the roll mount's hinge (0 on a rigid mount)
    "x",  # m, base, planar (boom_to_planar)
    "z",  # m
    "vx",  # m/s
    "vz",  # m/s
    "contact",  # 0/1
    "faults",  # fault bits of the reading
    "rig_mode",  # the rig's mode in the reading (0 off, 1 damping, 2 torque)
    "tau_meas_hip",  # N m measured by the rig
    "tau_meas_knee",  # N m
    "tau_des_hip",  # N m the controller asked for (NaN: no request this tick)
    "tau_des_knee",  # N m
    "tau_app_hip",  # N m RigIO sent after its safety rules
    "tau_app_knee",  # N m
    "mode",  # the mode RigIO sent (0 off, 1 damping, 2 torque; -1 none)
    "clamped",  # 0/1: a torque was clamped
    "latency_ms",  # rig clock, reading sent → its command arrived (NaN: unknown)
    "lost",  # cumulative rig packets that never arrived (sequence gaps)
    "rejected",  # cumulative datagrams dropped by a protocol rule
)


class TickLog:
    """Rows of :data:`COLUMNS`, kept in lists and saved once per episode."""

    def __init__(self, meta: dict[str, Any]) -> None:
        self.meta = dict(meta)
        self.rows: list[tuple[float, ...]] = []

    def add(self, row: tuple[float, ...]) -> None:
        self.rows.append(row)

    def save(self, path: str | Path) -> Path:
        path = Path(path)
        path.parent.mkdir(parents=True, exist_ok=True)
        a = np.array(self.rows, dtype=float).reshape(-1, len(COLUMNS))
        cols = {c: a[:, i] for i, c in enumerate(COLUMNS)}
        np.savez_compressed(path, meta=np.array(json.dumps(self.meta)), **cols)
        return path


def load_log(path: str | Path) -> tuple[dict[str, np.ndarray], dict[str, Any]]:
    """The columns and the meta of a log file."""
    path = Path(path)
    if not path.is_file():
        raise FileNotFoundError(f"{path}: no such log file")
    with np.load(path, allow_pickle=False) as z:
        missing = [c for c in COLUMNS if c not in z.files]
        if missing or "meta" not in z.files:
            raise ValueError(f"{path}: not a legjump hardware log (missing {missing or ['meta']})")
        cols = {c: z[c] for c in COLUMNS}
        meta = json.loads(str(z["meta"]))
    return cols, meta


def plot_log(path: str | Path, png: str | Path) -> Path:
    """A 5-panel figure of a log: joints, torques (desired, applied, measured), base path over
    the terrain, link losses and rejections, latency."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    from leg_env.config import from_dict
    from leg_env.robot import RobotParams, foot_state_scalar, load_robot
    from leg_env.terrain import Terrain

    c, meta = load_log(path)
    t = c["t"]
    fig, axes = plt.subplots(5, 1, figsize=(10, 15), constrained_layout=True)
    ax = axes[0]
    ax.plot(t, np.degrees(c["q_hip"]), label="hip")
    ax.plot(t, np.degrees(c["q_knee"]), label="knee")
    _shade_contact(ax, t, c["contact"])
    ax.set_ylabel("joint angle (deg)")
    ax.legend(loc="upper right")
    ax.set_title(
        f"{Path(path).name}: {meta.get('terrain', {}).get('name', '?')}, {meta.get('outcome', '')}"
    )
    ax = axes[1]
    for j, color in (("hip", "C0"), ("knee", "C1")):
        ax.plot(t, c[f"tau_des_{j}"], color=color, lw=2.5, alpha=0.35, label=f"{j} desired")
        ax.plot(t, c[f"tau_app_{j}"], color=color, lw=1.0, label=f"{j} applied")
        ax.plot(t, c[f"tau_meas_{j}"], color=color, lw=0.5, ls=":", label=f"{j} measured")
    lim = meta.get("torque_limit")
    if lim:
        for v in (-lim, lim):
            ax.axhline(v, color="k", lw=0.5, ls="--")
    off = (c["mode"] >= 0) & (c["mode"] < 2)  # -1: no request (the reset's reading)
    if off.any():
        ax.fill_between(
            t,
            0,
            1,
            where=off,
            transform=ax.get_xaxis_transform(),
            color="r",
            alpha=0.12,
            label="damping/off sent",
        )
    ax.set_ylabel("torque (N m)")
    ax.legend(loc="upper right", ncol=4, fontsize=7)
    ax = axes[2]
    terrain = Terrain.from_dict(meta["terrain"]) if "terrain" in meta else None
    if terrain is not None:
        for s in terrain.segments:
            ax.fill_between([s.x0, s.x1], [s.z0, s.z1], terrain.z_range[0] - 0.2, color="0.75")
            ax.plot([s.x0, s.x1], [s.z0, s.z1], color="0.3")
        lo, hi = terrain.goal
        ax.axvspan(lo, hi, color="g", alpha=0.1, label="goal")
    robot = (
        from_dict(RobotParams, meta["robot_params"], f"{path} meta")
        if meta.get("robot_params")
        else load_robot()
    )
    foot = np.array(
        [
            foot_state_scalar(robot.links.thigh, robot.links.shank, a, b)[:2]
            for a, b in zip(c["q_hip"], c["q_knee"])
        ]
    ).reshape(-1, 2)
    ax.plot(c["x"], c["z"], label="base")
    if len(foot):
        ax.plot(c["x"] + foot[:, 0], c["z"] + foot[:, 1], lw=0.7, color="0.4", label="foot")
    ax.set_aspect("equal")
    ax.set_xlabel("x along the arc (m)")
    ax.set_ylabel("z (m)")
    ax.legend(loc="upper left")
    ax = axes[3]
    ax.plot(t, c["lost"], label="lost (sequence gaps)")
    ax.plot(t, c["rejected"], label="rejected (protocol rules)")
    ax.set_ylabel("packets (cumulative)")
    top = max(float(np.nanmax(c["lost"], initial=0)), float(np.nanmax(c["rejected"], initial=0)))
    ax.set_ylim(0, max(1.0, 1.1 * top))
    ax.legend(loc="upper left")
    ax = axes[4]
    lat = c["latency_ms"]
    ax.plot(t, lat, lw=0.6, label="reading → command at the rig")
    finite = lat[np.isfinite(lat)]
    if len(finite):
        med, p99 = np.median(finite), np.percentile(finite, 99)
        ax.axhline(med, color="k", lw=0.6, ls="--", label=f"median {med:.3f} ms")
        ax.axhline(p99, color="r", lw=0.6, ls="--", label=f"p99 {p99:.3f} ms")
    ax.set_ylabel("latency (ms)")
    ax.set_xlabel("t (s)")
    ax.legend(loc="upper right")
    png = Path(png)
    png.parent.mkdir(parents=True, exist_ok=True)
    fig.savefig(png, dpi=90)
    plt.close(fig)
    return png


def _shade_contact(ax, t: np.ndarray, contact: np.ndarray) -> None:
    if len(t) and np.any(contact > 0):
        ax.fill_between(
            t,
            0,
            1,
            where=contact > 0,
            transform=ax.get_xaxis_transform(),
            color="0.5",
            alpha=0.15,
            label="contact",
        )


def percentile_ms(values: list[float], q: float) -> float:
    """The q-th percentile of ``values`` (s) in ms, NaN if there are none."""
    if not values:
        return math.nan
    return float(np.percentile(np.asarray(values), q) * 1e3)
