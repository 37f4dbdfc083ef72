"""Learning-curve PNGs of an agent's ``progress.csv`` (training) or DAgger rounds."""

from __future__ import annotations

import csv
from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt
import numpy as np

STEPS = "time/total_timesteps"
WALL = "time/time_elapsed"
CURVES = (
    ("rollout/success_rate", "training episodes (rolling 100)", "tab:blue"),
    ("eval/success_rate", "held-out split", "tab:green"),
)


def read_progress(path: str | Path) -> list[dict[str, str]]:
    """The rows of an SB3 ``progress.csv`` (empty cells where a key was not logged)."""
    with open(path, newline="") as f:
        return list(csv.DictReader(f))


def write_progress(path: str | Path, rows: list[dict[str, str]]) -> None:
    """Rows (possibly with different keys) as one CSV with the union of the columns."""
    keys = list(dict.fromkeys(k for r in rows for k in r))
    with open(path, "w", newline="") as f:
        w = csv.DictWriter(f, keys, restval="")
        w.writeheader()
        w.writerows(rows)


def _series(rows: list[dict[str, str]], x: str, y: str) -> tuple[list[float], list[float]]:
    """(x, y) of the rows that logged ``y``. Rows without wall time (the evaluation callback's)
    get it interpolated from their step count."""
    if x == WALL:
        known = [(float(r[STEPS]), float(r[WALL])) for r in rows if r.get(STEPS) and r.get(WALL)]
        if not known:
            return [], []
        steps, walls = zip(*sorted(known))
        pts = [
            (float(np.interp(float(r[STEPS]), steps, walls)), float(r[y]))
            for r in rows
            if r.get(STEPS) and r.get(y)
        ]
    else:
        pts = [(float(r[x]), float(r[y])) for r in rows if r.get(x) and r.get(y)]
    return [p[0] for p in pts], [p[1] for p in pts]


def plot_learning_curve(progress_csv: str | Path, png: str | Path, title: str = "") -> Path:
    """Success rate and mean return against jumps and against wall time, and the curriculum's
    difficulty against jumps, from SB3's ``progress.csv``."""
    rows = read_progress(progress_csv)
    fig, axes = plt.subplots(2, 2, figsize=(11, 7))
    for col, (x, xlabel) in enumerate(((STEPS, "jumps"), (WALL, "wall time (s)"))):
        ax = axes[0, col]
        for key, label, colour in CURVES:
            xs, ys = _series(rows, x, key)
            ax.plot(xs, ys, label=label, color=colour, marker="." if "eval" in key else "")
        ax.set_ylim(-0.02, 1.02)
        ax.set_xlabel(xlabel)
        ax.set_ylabel("success rate")
        ax.legend(loc="upper left", fontsize=8)
        ax.grid(alpha=0.3)
    ax = axes[1, 0]
    for key, label, colour in (
        ("rollout/ep_rew_mean", "training", "tab:blue"),
        ("eval/mean_reward", "held-out", "tab:green"),
    ):
        ax.plot(*_series(rows, STEPS, key), label=label, color=colour)
    ax.set_xlabel("jumps")
    ax.set_ylabel("mean episode return")
    ax.legend(fontsize=8)
    ax.grid(alpha=0.3)
    ax = axes[1, 1]
    ax.step(*_series(rows, STEPS, "curriculum/difficulty"), where="post", color="tab:red")
    ax.set_ylim(-0.02, 1.02)
    ax.set_xlabel("jumps")
    ax.set_ylabel("curriculum difficulty")
    ax.grid(alpha=0.3)
    fig.suptitle(title)
    fig.tight_layout()
    fig.savefig(png, dpi=90)
    plt.close(fig)
    return Path(png)


def plot_rounds(rounds: list[dict], png: str | Path, title: str = "") -> Path:
    """DAgger: held-out success rate and data-set size per round (round 0 is plain BC)."""
    fig, (a1, a2) = plt.subplots(1, 2, figsize=(10, 4))
    r = [x["round"] for x in rounds]
    a1.plot(r, [x["heldout_success_rate"] for x in rounds], marker="o", color="tab:green")
    if rounds and rounds[0].get("expert_success_rate") is not None:
        a1.axhline(rounds[0]["expert_success_rate"], ls="--", color="k", label="expert")
        a1.legend()
    a1.set_ylim(-0.02, 1.02)
    a1.set_xlabel("DAgger round")
    a1.set_ylabel("held-out success rate")
    a1.grid(alpha=0.3)
    a2.bar(r, [x["samples"] for x in rounds], color="tab:blue")
    a2.set_xlabel("DAgger round")
    a2.set_ylabel("labelled states in the data set")
    fig.suptitle(title)
    fig.tight_layout()
    fig.savefig(png, dpi=90)
    plt.close(fig)
    return Path(png)
