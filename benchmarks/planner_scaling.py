"""Planner scaling: solve time against the number of workspace cells N_d and against the
number of jumps (the paper's Fig. 10, with its quadratic regression).

paper-2 with the default solver (HiGHS, polygon MILP), 2 jumps, at several (N_r, N_θ); then
paper-2 at the default resolution with 1, 2 and 3 jumps (1 jump is infeasible there: its time
is the proof of infeasibility). Solve time is the median of ``--repeats`` ``plan`` calls on the
built model; N_d counts the cells actually used (clipped slivers dropped).

One terrain's time at each resolution is mostly its own refinement path (how many rounds the
dense check adds), so the same sweep also runs over the first ``--suite-terrains`` terrains of
the ``--suite`` (fewest-jumps plans from rest, one call each on the built models) and reports
their median and 90th percentile. Prints a markdown table, writes
``benchmarks/results/planner_scaling.json`` and ``planner_scaling.png``.

    python benchmarks/planner_scaling.py [--repeats 3] [--suite mixed] [--suite-terrains 12]
"""

from __future__ import annotations

import argparse
import json
import statistics
import sys
from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt
import numpy as np

from agents.cli import run_script
from agents.suites import load_suite
from leg_env.env_config import load_env_config
from leg_env.robot import load_robot
from leg_env.terrain import load_terrain
from planners import MiqcpPlanner, load_planner_config

STAND_HEIGHT = load_env_config().stand_height
"""m: the env's standing height, the planner's at-rest start."""

OUT = Path(__file__).parent / "results" / "planner_scaling.json"
RESOLUTIONS = [(2, 3), (2, 4), (3, 4), (3, 5), (4, 5), (4, 6), (5, 6)]


def timed(planner, n_jumps, repeats):
    plans = [planner.plan(n_jumps=n_jumps) for _ in range(repeats)]
    return plans[0], statistics.median(p.solve_time_s for p in plans)


def suite_times(robot, suite, n_terrains, config, overrides) -> list[float]:
    """Solve times (s) of fresh fewest-jumps plans from rest on the suite's first terrains,
    each on its built models (a first call builds them)."""
    times = []
    for terrain in suite.terrains(n_terrains):
        cfg = load_planner_config(config, overrides=overrides)
        planner = MiqcpPlanner(robot, terrain, cfg, stand_height=STAND_HEIGHT)
        planner.plan()
        times.append(planner.plan().solve_time_s)
    return times


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--repeats", type=int, default=3)
    ap.add_argument("--terrain", default="paper-2")
    ap.add_argument("--suite", default="mixed")
    ap.add_argument("--suite-terrains", type=int, default=12)
    ap.add_argument(
        "--config",
        default="miqcp",
        help="planner config: a bundled name (miqcp, paper-only) or a YAML path",
    )
    args = ap.parse_args()
    robot = load_robot()
    terrain = load_terrain(args.terrain)
    suite = load_suite(args.suite)
    by_cells = []
    for n_r, n_theta in RESOLUTIONS:
        cells = {"n_r": n_r, "n_theta": n_theta}
        cfg = load_planner_config(args.config, overrides=cells)
        planner = MiqcpPlanner(robot, terrain, cfg, stand_height=STAND_HEIGHT)
        plan, solve = timed(planner, 2, args.repeats)
        n_d = len(planner.groups[0].workspace.cells)
        suite_s = suite_times(robot, suite, args.suite_terrains, args.config, cells)
        by_cells.append({"n_r": n_r, "n_theta": n_theta, "n_d": n_d, "solve_s": solve,
                         "build_s": plan.build_time_s, "status": plan.status,
                         "objective": plan.objective, "suite_solve_s": suite_s,
                         "suite_median_s": float(np.median(suite_s)),
                         "suite_p90_s": float(np.percentile(suite_s, 90))})  # fmt: skip
        print(f"N_r={n_r} N_θ={n_theta} N_d={n_d}: {solve:.3f} s {plan.status}; {suite.name} "
              f"median {np.median(suite_s):.3f} s", flush=True)  # fmt: skip
    cfg = load_planner_config(args.config)
    planner = MiqcpPlanner(robot, terrain, cfg, stand_height=STAND_HEIGHT)
    by_jumps = []
    for n in (1, 2, 3):
        plan, solve = timed(planner, n, args.repeats)
        by_jumps.append({"n_jumps": n, "solve_s": solve, "build_s": plan.build_time_s,
                         "status": plan.status, "objective": plan.objective})  # fmt: skip
        print(f"{n} jump(s): {solve:.3f} s {plan.status}", flush=True)
    nd = np.array([r["n_d"] for r in by_cells], float)
    ts = np.array([r["solve_s"] for r in by_cells])
    fit = np.polyfit(nd, ts, 2)
    suite_med = np.array([r["suite_median_s"] for r in by_cells])
    suite_fit = np.polyfit(nd, suite_med, 2)
    suite_head = f"{suite.name} ({args.suite_terrains}) median / p90 s"
    lines = [f"| N_r × N_θ | N_d | build s | solve s | status | objective N s | {suite_head} |",
             "| --- | --- | --- | --- | --- | --- | --- |"]  # fmt: skip
    for r in by_cells:
        obj = f"{r['objective']:.4f}" if r["objective"] is not None else "–"
        lines.append(f"| {r['n_r']} × {r['n_theta']} | {r['n_d']} | {r['build_s']:.3f} | "
                     f"{r['solve_s']:.3f} | {r['status']} | {obj} | "
                     f"{r['suite_median_s']:.3f} / {r['suite_p90_s']:.3f} |")  # fmt: skip
    lines += ["", "| jumps | build s | solve s | status |", "| --- | --- | --- | --- |"]
    for r in by_jumps:
        lines.append(
            f"| {r['n_jumps']} | {r['build_s']:.3f} | {r['solve_s']:.3f} | {r['status']} |"
        )
    lines.append("")
    for name, f in ((args.terrain, fit), (f"{suite.name} median", suite_fit)):
        lines.append(
            f"quadratic fit, {name}: T_solve ≈ {f[0]:.2e}·N_d² + {f[1]:.2e}·N_d + {f[2]:.3f} s"
        )
    table = "\n".join(lines)
    print(table)
    fig, (a1, a2) = plt.subplots(1, 2, figsize=(10, 4))
    xs = np.linspace(nd.min(), nd.max(), 100)
    a1.plot(nd, ts, "o", color="C0", label=f"{args.terrain}, 2 jumps (median of {args.repeats})")
    a1.plot(xs, np.polyval(fit, xs), "-", color="C0", label=f"{args.terrain}, quadratic fit")
    a1.plot(nd, suite_med, "s", color="C1",
            label=f"{suite.name}: median of {args.suite_terrains} terrains")  # fmt: skip
    a1.plot(xs, np.polyval(suite_fit, xs), "--", color="C1", label=f"{suite.name}, quadratic fit")
    a1.set_xlabel("number of cells N_d")
    a1.set_ylabel("solve time (s)")
    a1.set_title("HiGHS polygon MILP")
    a1.legend(fontsize=7, loc="best", framealpha=0.4)  # see-through: points may lie under it
    a2.bar([str(r["n_jumps"]) for r in by_jumps], [r["solve_s"] for r in by_jumps])
    for i, r in enumerate(by_jumps):
        a2.text(i, r["solve_s"], r["status"], ha="center", va="bottom", fontsize=8)
    a2.set_xlabel("jumps")
    a2.set_ylabel("solve time (s)")
    a2.set_title(f"{args.terrain}, N_r = 3, N_θ = 5")
    fig.tight_layout()
    OUT.parent.mkdir(parents=True, exist_ok=True)
    fig.savefig(OUT.with_suffix(".png"), dpi=90)
    data = {"by_cells": by_cells, "by_jumps": by_jumps, "quadratic_fit": fit.tolist(),
            "suite": suite.name, "suite_terrains": args.suite_terrains,
            "suite_quadratic_fit": suite_fit.tolist()}  # fmt: skip
    OUT.write_text(json.dumps({**data, "config": args.config, "table": table}, indent=1))
    print(f"wrote {OUT} and {OUT.with_suffix('.png')}")


if __name__ == "__main__":
    sys.exit(run_script("planner_scaling.py", main))
