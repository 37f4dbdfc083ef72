"""The two figures of ``legjump benchmark`` (:mod:`agents.benchmark`): success against cost,
and the aggregates with their intervals."""

from __future__ import annotations

from pathlib import Path
from typing import Any

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt
import numpy as np

COSTS = (
    ("impulse_ns", "median impulse ∫‖F‖ dt over stances (N s)", False),
    ("peak_force_max", "worst landing peak ground force (N)", False),
    ("decision_median_s", "median decision time (s, log)", True),
)
"""The Pareto plot's x axes: key of the pooled costs, label, log scale."""


def _front(points: list[tuple[float, float]]) -> list[tuple[float, float]]:
    """The points no other beats on both lower cost and higher success, by cost."""
    best, out = -1.0, []
    for x, y in sorted(points, key=lambda p: (p[0], -p[1])):
        if y > best:
            out.append((x, y))
            best = y
    return out


def policy_colors(policies: list[str]) -> dict[str, Any]:
    """One distinct colour per policy, by name: matplotlib's ten-colour cycle repeats past ten
    policies, so more take ``tab20``'s twenty (sorted names, so every figure agrees)."""
    names = sorted(set(policies))
    cmap = plt.get_cmap("tab10" if len(names) <= 10 else "tab20")
    return {name: cmap(i % cmap.N) for i, name in enumerate(names)}


def plot_pareto(costs: dict[str, Any], group: str, path: Path) -> Path:
    """Success (filled: without the landing limits; hollow: with them) against each cost of
    :data:`COSTS`, one point per policy, with the Pareto front of the filled points."""
    fig, axes = plt.subplots(1, len(COSTS), figsize=(6 * len(COSTS), 5))
    colors = policy_colors(list(costs))
    for ax, (key, label, log) in zip(axes, COSTS):
        points = []
        for policy, c in costs.items():
            pooled = c["cost_group"]
            if pooled is None or pooled[key] is None:
                continue
            x, color = pooled[key], colors[policy]
            ax.scatter(x, pooled["success"], s=60, color=color, label=policy)
            ax.scatter(x, pooled["success_enforced"], s=60, facecolors="none", edgecolors=color)
            ax.plot([x, x], [pooled["success_enforced"], pooled["success"]], color=color, lw=0.8)
            points.append((x, pooled["success"]))
        if points:
            xs, ys = zip(*_front(points))
            ax.step(xs, ys, where="post", color="grey", ls="--", lw=1, label="Pareto front")
        if log:
            ax.set_xscale("log")
        ax.set_xlabel(label)
        ax.set_ylabel(f"success on the {group} sets")
        ax.set_ylim(-0.05, 1.05)
        ax.grid(alpha=0.3)
    axes[0].legend(fontsize=7, loc="lower left")
    fig.suptitle("success against cost (filled: no landing limits; hollow: limits enforced)")
    fig.tight_layout()
    fig.savefig(path, dpi=90)
    plt.close(fig)
    return path


def plot_aggregate(agg: dict[str, Any], path: Path) -> Path:
    """Per suite group: the interquartile mean of the success rate with its 95 % interval
    (without and with the landing limits), and the performance profile."""
    groups = list(agg["success"])
    colors = policy_colors([p for g in groups for p in agg["success"][g]["policies"]])
    fig, axes = plt.subplots(len(groups), 2, figsize=(13, 2.2 + 2.6 * len(groups)), squeeze=False)
    for row, group in enumerate(groups):
        est = agg["success"][group]
        enforced = agg["success_enforced"].get(group, {"policies": {}})["policies"]
        policies = list(est["policies"])
        ax = axes[row][0]
        ys = np.arange(len(policies))
        for y, p in zip(ys, policies):
            for v, off, style in ((est["policies"][p], 0.15, "o"), (enforced.get(p), -0.15, "s")):
                if v is None:
                    continue
                lo, hi = v["iqm_ci95"]
                ax.plot([lo, hi], [y + off, y + off], color="C0" if style == "o" else "C3")
                ax.plot(v["iqm"], y + off, style, color="C0" if style == "o" else "C3")
        ax.set_yticks(ys, [f"{p} ({len(est['policies'][p]['seeds'])} seed)" for p in policies])
        ax.set_xlim(-0.05, 1.05)
        ax.set_title(f"{group} ({len(est['tasks'])} tasks): IQM of success, 95 % CI")
        ax.grid(alpha=0.3)
        if row == 0:
            ax.plot([], [], "o", color="C0", label="no landing limits")
            ax.plot([], [], "s", color="C3", label="limits enforced")
            ax.legend(fontsize=7, loc="lower left")
        ax = axes[row][1]
        taus = est["taus"]
        for p in policies:
            v = est["policies"][p]
            ax.plot(taus, v["profile"], label=p, color=colors[p])
            lo, hi = v["profile_ci95"]
            ax.fill_between(taus, lo, hi, color=colors[p], alpha=0.15)
        ax.set_xlabel("success rate τ")
        ax.set_ylabel("share of runs with success > τ")
        ax.set_title(f"{group}: performance profile")
        ax.set_ylim(-0.05, 1.05)
        ax.grid(alpha=0.3)
        if row == 0:
            ax.legend(fontsize=7, loc="lower left")
    fig.tight_layout()
    fig.savefig(path, dpi=80)
    plt.close(fig)
    return path
