"""Plots of evaluation results."""

from __future__ import annotations

from pathlib import Path
from typing import Any

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt
import numpy as np


def plot_results(summary: dict[str, Any], path: str | Path) -> Path:
    """Success rate with its 95 % CI, jumps, landing error, torque ratio, clamping, decision
    time and failure reasons of one evaluation."""
    eps = summary["per_episode"]
    fig, axes = plt.subplots(2, 4, figsize=(15, 6.5))
    ax = axes[0, 0]
    rates = [summary["success_rate"], summary["success_rate_feasible"] or 0.0]
    cis = [summary["success_ci95"], summary["success_ci95_feasible"]]
    err = np.array([[r - lo, hi - r] for r, (lo, hi) in zip(rates, cis)]).T
    ax.bar(["all", "feasible"], rates, yerr=err, capsize=6, color=["tab:blue", "tab:green"])
    ax.set_ylim(0, 1.05)
    ax.set_title("success rate (95 % CI)")
    panels = [
        (axes[0, 1], [e["jumps"] for e in eps if e["success"]], "jumps used (successes)"),
        (axes[0, 2], [x for e in eps for x in e["landing_errors"]], "landing error (m)"),
        (
            axes[0, 3],
            [e["max_torque_ratio"] for e in eps if not e["no_plan"]],
            "worst torque ratio",
        ),
        (
            axes[1, 0],
            [e["clamped_fraction"] for e in eps if not e["no_plan"]],
            "clamped-torque fraction",
        ),
        (
            axes[1, 1],
            [t for e in eps if not e["no_plan"] for t in e["decision_times_s"]],
            "decision time per jump (s)",
        ),
    ]
    for a, values, title in panels:
        if values:
            a.hist(values, bins=20, color="tab:gray")
        else:
            a.text(0.5, 0.5, "no data", ha="center", va="center", transform=a.transAxes)
        a.set_title(title)
    ax = axes[1, 2]
    failures = summary["failures"]
    if failures:
        names = sorted(failures, key=failures.get, reverse=True)
        ax.barh([str(n) for n in names], [failures[n] for n in names], color="tab:red")
    ax.set_title("failure reasons (count)")
    axes[1, 3].axis("off")
    axes[1, 3].text(
        0.0,
        0.9,
        f"policy: {summary['policy']}\nsuite: {summary['suite']}\n"
        f"episodes: {summary['episodes']}\nno plan: {summary['no_plan']}",
        va="top",
        family="monospace",
    )
    fig.tight_layout()
    fig.savefig(path, dpi=100)
    plt.close(fig)
    return Path(path)
