"""Planner scaling: solve time against the number of workspace cells N_d and against the
number of jumps (the paper's Fig. 10, with its quadratic regression).

paper-2 with the default solver (HiGHS, polygon MILP), 2 jumps, at several (N_r, N_θ): the
paper's resolutions (3 × 4 in Sec. IV-C, 3 × 5 in Sec. III, 3 × 8 in Fig. 2 have 12 to 24
cells) and beyond, to 6 × 10. Quadratic and linear least-squares fits of the median solve time
against N_d, each with its R²; the growth is called quadratic when the N_d² coefficient is
positive and the quadratic fit explains at least :data:`QUADRATIC_R2` of the variance and
:data:`QUADRATIC_GAIN` more than the line does. Then
paper-2 at the default resolution with 1, 2 and 3 jumps (1 jump is infeasible there: its time
is the proof of infeasibility). Solve time is the median of ``--repeats`` ``plan`` calls on the
built model; N_d counts the cells actually used (clipped slivers dropped).

One terrain's time at each resolution is mostly its own refinement path (how many rounds the
dense check adds), so the same sweep also runs over the first ``--suite-terrains`` terrains of
the ``--suite`` (fewest-jumps plans from rest, one call each on the built models) and reports
their median and 90th percentile. Prints a markdown table, writes
``benchmarks/results/planner_scaling.json`` and ``planner_scaling.png``.

    python benchmarks/planner_scaling.py [--repeats 3] [--suite mixed] [--suite-terrains 12]

``--suite-terrains 0`` skips the suite sweep.
"""

from __future__ import annotations

import argparse
import statistics
import sys
from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt
import numpy as np

from agents.cli import run_script
from agents.markdown import pipe_table
from agents.stamp import write_result
from agents.suites import load_suite
from leg_env.env_config import load_env_config
from leg_env.robot import load_robot
from leg_env.terrain import load_terrain
from planners import MiqcpPlanner, load_planner_config

STAND_HEIGHT = load_env_config().stand_height
"""m: the env's standing height, the planner's at-rest start."""

OUT = Path(__file__).parent / "results" / "planner_scaling.json"
RESOLUTIONS = [(2, 3), (2, 4), (3, 4), (3, 5), (4, 5), (3, 8), (4, 6), (5, 6), (5, 8), (6, 8),
               (6, 10)]  # fmt: skip
QUADRATIC_R2 = 0.8
"""Least R² of the quadratic fit for the growth to count as quadratic."""
QUADRATIC_GAIN = 0.05
"""Least R² the quadratic fit must add over the linear one for the N_d² term to matter."""


def fit(nd: np.ndarray, ts: np.ndarray, degree: int) -> tuple[np.ndarray, float]:
    """Least-squares polynomial of ``degree`` (highest power first) and its R²."""
    coef = np.polyfit(nd, ts, degree)
    resid = ts - np.polyval(coef, nd)
    total = float(np.sum((ts - ts.mean()) ** 2))
    return coef, (1.0 - float(np.sum(resid**2)) / total) if total > 0 else 1.0


def _fmt_s(v: float) -> str:
    """s to 3 decimals, – where nothing was measured (no suite sweep)."""
    return "–" if np.isnan(v) else f"{v:.3f}"


def growth(nd: np.ndarray, ts: np.ndarray) -> dict:
    """The quadratic and linear fits of ``ts`` (s) against ``nd`` and the verdict."""
    quad, r2_quad = fit(nd, ts, 2)
    lin, r2_lin = fit(nd, ts, 1)
    quadratic = bool(quad[0] > 0 and r2_quad >= QUADRATIC_R2 and r2_quad - r2_lin >= QUADRATIC_GAIN)
    return {"quadratic_fit": quad.tolist(), "r2_quadratic": r2_quad, "linear_fit": lin.tolist(),
            "r2_linear": r2_lin, "quadratic": quadratic}  # fmt: skip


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
        n_d = len(planner.slope_groups[0].workspace.cells)
        suite_s = suite_times(robot, suite, args.suite_terrains, args.config, cells) or [np.nan]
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
    terrain_growth = growth(nd, ts)
    quad_fit = np.array(terrain_growth["quadratic_fit"])
    suite_med = np.array([r["suite_median_s"] for r in by_cells])
    with_suite = args.suite_terrains > 0
    suite_growth = growth(nd, suite_med) if with_suite else None
    suite_fit = np.array(suite_growth["quadratic_fit"]) if suite_growth else None
    data = {"by_cells": by_cells, "by_jumps": by_jumps, "repeats": args.repeats,
            "quadratic_fit": terrain_growth["quadratic_fit"], "growth": terrain_growth,
            "suite": suite.name, "suite_terrains": args.suite_terrains,
            "suite_growth": suite_growth,
            "suite_quadratic_fit": None if suite_fit is None else suite_fit.tolist()}  # fmt: skip
    text = table(data, args.terrain)
    print(text)
    fig, (a1, a2) = plt.subplots(1, 2, figsize=(10, 4))
    xs = np.linspace(nd.min(), nd.max(), 100)
    a1.plot(nd, ts, "o", color="C0", label=f"{args.terrain}, 2 jumps (median of {args.repeats})")
    r2 = terrain_growth["r2_quadratic"]
    a1.plot(xs, np.polyval(quad_fit, xs), "-", color="C0",
            label=f"{args.terrain}, quadratic fit (R² {r2:.2f})")  # fmt: skip
    if suite_fit is not None:
        a1.plot(nd, suite_med, "s", color="C1",
                label=f"{suite.name}: median of {args.suite_terrains} terrains")  # fmt: skip
        a1.plot(xs, np.polyval(suite_fit, xs), "--", color="C1",
                label=f"{suite.name}, quadratic fit")  # fmt: skip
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
    write_result(OUT, {**data, "config": args.config, "table": text})
    print(f"wrote {OUT} and {OUT.with_suffix('.png')}")


def table(data: dict, terrain: str) -> str:
    """The headline tables (markdown): the 2-jump solve on ``terrain`` (and the suite's median)
    per cell count, the solve per jump count, and the growth fits of the solve time (s)."""
    suite_head = f"{data['suite']} ({data['suite_terrains']}) median / p90 s"
    by_cells = [
        [
            f"{r['n_r']} × {r['n_theta']}",
            r["n_d"],
            f"{r['build_s']:.3f}",
            f"{r['solve_s']:.3f}",
            r["status"],
            f"{r['objective']:.4f}" if r["objective"] is not None else "–",
            f"{_fmt_s(r['suite_median_s'])} / {_fmt_s(r['suite_p90_s'])}",
        ]
        for r in data["by_cells"]
    ]
    by_jumps = [
        [r["n_jumps"], f"{r['build_s']:.3f}", f"{r['solve_s']:.3f}", r["status"]]
        for r in data["by_jumps"]
    ]
    fits = [(terrain, data["growth"])]
    if data["suite_growth"]:
        fits.append((f"{data['suite']} median", data["suite_growth"]))
    lines = []
    for name, g in fits:
        f, lin = g["quadratic_fit"], g["linear_fit"]
        verdict = "quadratic" if g["quadratic"] else "not quadratic"
        lines.append(
            f"quadratic fit, {name}: T_solve ≈ {f[0]:.2e}·N_d² + {f[1]:.2e}·N_d + {f[2]:.3f} s, "
            f"R² {g['r2_quadratic']:.3f} (linear {lin[0]:.2e}·N_d + {lin[1]:.3f} s, R² "
            f"{g['r2_linear']:.3f}): {verdict}"
        )
    header = ["N_r × N_θ", "N_d", "build s", "solve s", "status", "objective N s", suite_head]
    return "\n\n".join(
        [
            pipe_table(header, by_cells),
            pipe_table(["jumps", "build s", "solve s", "status"], by_jumps),
            "\n".join(lines),
        ]
    )


if __name__ == "__main__":
    sys.exit(run_script("planner_scaling.py", main))
