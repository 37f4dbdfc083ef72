"""The report of ``legjump benchmark`` (:mod:`agents.benchmark`) over every cell in a
directory: ``benchmark.json``, ``benchmark.md``, ``pareto.png`` and ``aggregate.png``."""

from __future__ import annotations

import math
from pathlib import Path
from typing import Any

from agents.benchmark import NOMINAL, BenchmarkConfig
from agents.benchmark_cells import read_cells
from agents.benchmark_stats import aggregate
from agents.markdown import pipe_table
from agents.stamp import write_result


def _f(v: float | None, spec: str) -> str:
    return "–" if v is None or (isinstance(v, float) and math.isnan(v)) else format(v, spec)


def markdown(
    cells: list[dict[str, Any]], agg: dict[str, Any], config: BenchmarkConfig, full: bool = True
) -> str:
    """The report: success per set on the nominal robot (without / with the landing limits),
    the costs, the robots, the aggregates, and (``full``) every cell."""
    policies = list(agg["costs"])
    nominal = [c for c in cells if c["cell"]["robot"] == NOMINAL]
    sets = sorted({c["cell"]["set"] for c in nominal}, key=lambda s: (config.group_of(s), s))
    by = {}
    for c in nominal:
        by.setdefault((c["cell"]["policy"], c["cell"]["set"]), []).append(c)

    def rate(p, s):
        cs = by.get((p, s))
        if not cs:
            return "–"
        n = sum(c["episodes"] for c in cs)
        free = sum(c["successes"] for c in cs) / n
        enforced = sum(c["success_rate_enforced"] * c["episodes"] for c in cs) / n
        return f"{free:.2f} / {enforced:.2f}"

    parts = [
        "Success without / with the landing limits (robot YAML `landing_limits`), nominal "
        "robot; episodes per set in the header.",
        pipe_table(
            [
                "policy",
                *[
                    f"{s} ({max(c['episodes'] for c in nominal if c['cell']['set'] == s)})"
                    for s in sets
                ],
            ],
            [[p, *[rate(p, s) for s in sets]] for p in policies],
        ),
    ]
    rows = []
    for p in policies:
        k = agg["costs"][p]["cost_group"]
        if k is None:
            continue
        rows.append(
            [
                p,
                str(k["episodes"]),
                _f(k["success"], ".2f"),
                _f(k["success_enforced"], ".2f"),
                _f(k["jumps"], ".0f"),
                _f(k["impulse_ns"], ".2f"),
                _f(k["work_j"], ".2f"),
                _f(k["cost_of_transport"], ".2f"),
                _f(k["sim_time_s"], ".2f"),
                f"{_f(k['touchdown_speed_median'], '.2f')} / {_f(k['touchdown_speed_max'], '.2f')}",
                f"{_f(k['peak_force_median'], '.0f')} / {_f(k['peak_force_max'], '.0f')}",
                f"{_f(k['decision_median_s'] and k['decision_median_s'] * 1e3, '.3f')} / "
                f"{_f(k['decision_p95_s'] and k['decision_p95_s'] * 1e3, '.3f')}",
            ]
        )
    parts += [
        f"Costs on the `{config.cost_group}` sets, nominal robot, episodes pooled: medians over "
        "successful episodes (impulse ∫‖F‖ dt over stances, positive joint work, cost of "
        "transport, simulated time to the goal); touchdown speed and peak normal ground force "
        "over every landing, median / max.",
        pipe_table(
            [
                "policy",
                "episodes",
                "success",
                "success (limits)",
                "jumps",
                "impulse (N s)",
                "work (J)",
                "CoT",
                "sim time (s)",
                "touchdown speed (m/s)",
                "peak force (N)",
                "decision median / p95 (ms)",
            ],
            rows,
        ),
    ]
    robot_names = list(dict.fromkeys(c["cell"]["robot"] for c in cells))
    rows = []
    for p in policies:
        r = agg["costs"][p]["robots"]
        cells_p = [
            f"{_f(r[x]['success'], '.2f')} / {_f(r[x]['success_enforced'], '.2f')} "
            f"({r[x]['episodes']})"
            if x in r
            else "–"
            for x in robot_names
        ]
        rows.append([p, *cells_p])
    parts += [
        "Success without / with the landing limits per robot, pooled over the sets each ran "
        "(episodes in brackets): the model-error robots (`leg-*`: the simulator builds it, the "
        "controller and the planner keep `leg`) and the emulated rig in lockstep.",
        pipe_table(["policy", *robot_names], rows),
    ]
    for name, est in (
        ("success", agg["success"]),
        ("success with the limits", agg["success_enforced"]),
    ):
        rows = []
        for group, g in est.items():
            for p, v in g["policies"].items():
                lo, hi = v["iqm_ci95"]
                seeds = len(v["seeds"])
                rows.append(
                    [
                        group,
                        p,
                        str(seeds),
                        str(len(g["tasks"])),
                        f"{v['iqm']:.2f}",
                        f"[{lo:.2f}, {hi:.2f}]",
                        " ".join(f"{m:.2f}" for m in v["per_seed_mean"]),
                    ]
                )
        parts += [
            f"Interquartile mean of the {name} rate per suite group (rliable; 95 % stratified-"
            "bootstrap interval over seeds and tasks; one seed: the tasks' spread only).",
            pipe_table(
                ["group", "policy", "seeds", "tasks", "IQM", "95 % CI", "per-seed mean"], rows
            ),
        ]
    if not full:
        return "\n\n".join(parts) + "\n"
    rows = [
        [
            c["cell"]["policy"] + (f"@{c['cell']['seed']}" if c["cell"]["seed"] else ""),
            c["cell"]["robot"],
            c["cell"]["set"],
            str(c["episodes"]),
            f"{c['success_rate']:.2f}",
            f"{c['success_rate_enforced']:.2f}",
            str(c["no_plan"]),
            _f(c["impulse_ns"]["median"], ".2f"),
            _f(c["touchdown_speed"]["max"], ".2f"),
            _f(c["landing_peak_force"]["max"], ".0f"),
            _f(c["decision_time_s"]["median"] and c["decision_time_s"]["median"] * 1e3, ".3f"),
            ", ".join(f"{k} {v}" for k, v in sorted(c["failures"].items(), key=str)) or "–",
            (c["provenance"]["git_commit"] or "–")[:8],
        ]
        for c in cells
    ]
    parts += [
        "Every cell (impulse: median of successes; speed, force: max over landings).",
        pipe_table(
            [
                "policy",
                "robot",
                "set",
                "episodes",
                "success",
                "success (limits)",
                "no plan",
                "impulse (N s)",
                "touchdown speed max",
                "peak force max (N)",
                "decision median (ms)",
                "failures",
                "commit",
            ],
            rows,
        ),
    ]
    return "\n\n".join(parts) + "\n"


def slim(cell: dict[str, Any]) -> dict[str, Any]:
    """A cell without its episodes, but with each episode's outcome."""
    out = {k: v for k, v in cell.items() if k != "per_episode"}
    out["episode_success"] = [e["success"] for e in cell["per_episode"]]
    return out


def write_report(out: Path, config: BenchmarkConfig) -> dict[str, Path]:
    """``benchmark.json``, ``benchmark.md``, ``pareto.png`` and ``aggregate.png`` of every
    cell in ``out``."""
    from agents.benchmark_plot import plot_aggregate, plot_pareto

    cells = read_cells(out)
    agg = aggregate(cells, config)
    paths = {
        "json": out / "benchmark.json",
        "md": out / "benchmark.md",
        "pareto": out / "pareto.png",
        "aggregate": out / "aggregate.png",
    }
    md = markdown(cells, agg, config)
    report = {
        "cells": [slim(c) for c in cells],
        "aggregates": agg,
        "table": markdown(cells, agg, config, full=False),
    }
    write_result(paths["json"], report)  # stamped: this run's commit, versions, machine
    paths["md"].write_text(md)
    plot_pareto(agg["costs"], config.cost_group, paths["pareto"])
    plot_aggregate(agg, paths["aggregate"])
    return paths
