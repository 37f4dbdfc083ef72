"""Planner speed: build and solve time of the MIQCP planner next to the paper's numbers.

paper-1 and paper-2 at the paper's resolution (N_r = 3, N_θ = 5, N_t = 3), for every
available solver / torque model (HiGHS polygon MILP — the default —, SCIP polygon, SCIP
quadratic); on paper-2, replans on the already-built model from a perturbed moving start
(all jumps) and from the last touchdown of the plan, perturbed (the remaining jump: what the
closed-loop policy solves after each landing; target 0.1 s), and, for the default, from the
first touchdown of a 3-jump plan (two jumps left); and a
torque-binding case (τ_max lowered to 6 N m on paper-1) so the cost of the true-torque
guarantee shows. Build = numpy assembly of a new structure, and its copy for the second worker
(plus the cvxpy compile for solvers other than HiGHS);
solve = the wall time of one ``plan`` call's search (all rounds of all foothold-segment
sequences, on ``workers`` threads; one row with a single worker), median of ``--repeats``
calls on the built model (replans: over the feasible ones; "plans" counts them, "answers max"
is the slowest of all replans, infeasible ones included). Ratios are
against the paper's 0.71 s (paper-1) and 0.9 s (paper-2) with CPLEX on a desktop, and the
0.25 s target (0.1 s for replans). Prints a markdown table and writes
``benchmarks/results/planner_speed.json``.

    python benchmarks/planner_speed.py [--repeats 5] [--no-scip-quadratic]
"""

from __future__ import annotations

import argparse
import dataclasses
import platform
import statistics
import sys
import time
from pathlib import Path

import cvxpy as cp
import numpy as np

from agents.cli import run_script
from agents.markdown import pipe_table
from agents.stamp import write_result
from leg_env.env_config import load_env_config
from leg_env.robot import load_robot
from leg_env.terrain import load_terrain
from planners import MiqcpPlanner, TouchdownState, check_plan, load_planner_config

STAND_HEIGHT = load_env_config().stand_height
"""m: the env's standing height, the planner's at-rest start."""

OUT = Path(__file__).parent / "results" / "planner_speed.json"
PAPER_S = {"paper-1": 0.71, "paper-2": 0.9}
TARGET_S = 0.25
REPLAN_TARGET_S = 0.1


def run_case(robot, terrain_name, overrides, repeats, label, n_jumps=2, config="miqcp"):
    terrain = load_terrain(terrain_name)
    cfg = load_planner_config(config, overrides=overrides)
    planner = MiqcpPlanner(robot, terrain, cfg, stand_height=load_env_config().stand_height)
    t0 = time.perf_counter()
    first = planner.plan(n_jumps=n_jumps)
    wall_first = time.perf_counter() - t0
    solves = [first.solve_time_s]
    for _ in range(repeats - 1):
        solves.append(planner.plan(n_jumps=n_jumps).solve_time_s)
    chk = check_plan(first, robot, terrain) if first.feasible else None
    row = {
        "case": label,
        "terrain": terrain_name,
        "solver": cfg.solver,
        "torque_model": cfg.torque_model,
        "tau_max": float(robot.tau_max.max()),
        "status": first.status,
        "build_s": first.build_time_s,
        "solve_s_median": statistics.median(solves),
        "solve_s_all": solves,
        "first_call_wall_s": wall_first,
        "objective": first.objective,
        "segments": [j.segment for j in first.jumps] + [first.final["segment"]]
        if first.final
        else [],
        "rounds": first.stats.rounds,
        "sequences": first.stats.sequences,
        "workers": first.stats.workers,
        "worst_torque_ratio": chk.worst_torque_ratio if chk else None,
        "check_ok": chk.ok if chk else None,
        "n_binaries": first.stats.n_binaries,
        "n_constraints": first.stats.n_constraints,
    }
    if terrain_name in PAPER_S:
        row["ratio_vs_paper"] = row["solve_s_median"] / PAPER_S[terrain_name]
        row["ratio_vs_target"] = row["solve_s_median"] / TARGET_S
    return row, planner, first


def _replans(robot, planner, starts, n_jumps):
    """Plan from each start on the built model: solve times of the feasible plans, every
    status, whether all feasible plans pass check_plan, and the solve time of every call
    (infeasible ones too: the time to an answer, without the diagnosis of why, as the
    closed-loop policy asks)."""
    times, statuses, ok, answers = [], [], True, []
    for start in starts:
        p = planner.plan(start, n_jumps=n_jumps, explain=False)
        statuses.append(p.status)
        answers.append(p.solve_time_s)
        if p.feasible:
            times.append(p.solve_time_s)
            ok &= check_plan(p, robot, planner.terrain, start=start).ok
    return times, statuses, ok, answers


def _replan_row(label, planner, times, statuses, ok, answers, build_s):
    median = statistics.median(times) if times else None
    return {
        "case": label,
        "terrain": planner.terrain.name,
        "solver": planner.config.solver,
        "torque_model": planner.config.torque_model,
        "build_s": build_s,
        "solve_s_median": median,
        "solve_s_all": times,
        "solve_s_max": max(times, default=None),
        "plans": f"{len(times)}/{len(statuses)}",
        "answer_s_max": max(answers, default=None),
        "statuses": statuses,
        "check_ok": ok,
        "ratio_vs_target": None if median is None else median / REPLAN_TARGET_S,
    }


def midsequence_case(robot, planner, plan, replans, label, touchdown=None, seed=0):
    """Replan the remaining jumps from a stance's touchdown (default: the last one),
    perturbed (seeded) by ~1 cm and ~5 cm/s as a measured touchdown would be: what the
    closed-loop policy does after every landing. A first call builds the structure (fewer
    jumps, that segment's slope); the median is over the feasible replans (some perturbed
    touchdowns leave Ω, or cannot be caught inside it: infeasible, and fast)."""
    last = len(plan.jumps) - 1 if touchdown is None else touchdown
    jump = plan.jumps[last]
    rng = np.random.default_rng(seed)
    starts = []
    for _ in range(replans + 1):
        d = rng.normal(size=4) * [0.01, 0.01, 0.05, 0.05]
        com = (jump.com_touchdown[0] + d[0], jump.com_touchdown[1] + d[1])
        vel = (jump.vel_touchdown[0] + d[2], jump.vel_touchdown[1] + d[3])
        starts.append(TouchdownState(jump.foothold, jump.segment, com, vel))
    left = len(plan.jumps) - last
    build = planner.plan(starts[0], n_jumps=left).build_time_s
    times, statuses, ok, answers = _replans(robot, planner, starts[1:], left)
    label = f"{label}: replan from touchdown {last} ({left} jump{'s' if left > 1 else ''} left)"
    return _replan_row(label, planner, times, statuses, ok, answers, build)


def replan_case(robot, planner, plan, replans, label):
    """Replan all jumps from the first touchdown moved by 1, 2, … cm forward, 1 cm down and
    moving at 0, 5, … cm/s: replanning from a moving state on the built model."""
    j0 = plan.jumps[0]
    starts = [
        TouchdownState(j0.foothold, j0.segment, (j0.com_touchdown[0] + 0.01 * (i + 1),
                       j0.com_touchdown[1] - 0.01), (0.05 * i, 0.0))
        for i in range(replans)
    ]  # fmt: skip
    times, statuses, ok, answers = _replans(robot, planner, starts, len(plan.jumps))
    label = f"{label}: replan, perturbed moving start (all jumps)"
    return _replan_row(label, planner, times, statuses, ok, answers, 0.0)


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--repeats", type=int, default=5)
    ap.add_argument("--replans", type=int, default=20, help="perturbed touchdowns per replan case")
    ap.add_argument("--no-scip-quadratic", action="store_true", help="skip the slow SCIP MIQCP")
    ap.add_argument("--no-scip", action="store_true", help="skip SCIP altogether")
    args = ap.parse_args()
    robot = load_robot()
    rows = []
    variants = [
        ("HiGHS polygon (default)", "miqcp", {}),
        ("HiGHS polygon, 1 worker", "miqcp", {"workers": 1}),
        ("HiGHS polygon, paper's rows only", "paper-only", {}),
    ]
    if "SCIP" in cp.installed_solvers() and not args.no_scip:
        variants.append(("SCIP polygon", "miqcp", {"solver": "SCIP"}))
        if not args.no_scip_quadratic:
            quadratic = {"solver": "SCIP", "torque_model": "quadratic"}
            variants.append(("SCIP quadratic", "miqcp", quadratic))
    for label, config, ov in variants:
        reps = args.repeats if ov.get("solver", "HIGHS") == "HIGHS" else 1
        for name in ("paper-1", "paper-2"):
            row, planner, plan = run_case(robot, name, ov, reps, label, config=config)
            rows.append(row)
            print(f"{label:24s} {name}: solve {row['solve_s_median']:.3f} s", flush=True)
            if name == "paper-2" and ov.get("solver", "HIGHS") == "HIGHS" and "workers" not in ov:
                rows.append(replan_case(robot, planner, plan, args.repeats, label))
                rows.append(midsequence_case(robot, planner, plan, args.replans, label))
                if not ov and config == "miqcp":  # two jumps left: a 3-jump plan's first touchdown
                    three = planner.plan(n_jumps=3)
                    rows.append(
                        midsequence_case(
                            robot, planner, three, args.replans, f"{label}, 3 jumps", touchdown=1
                        )
                    )
    weak = dataclasses.replace(
        robot, torque_limit=dataclasses.replace(robot.torque_limit, hip=6.0, knee=6.0)
    )
    row, _, _ = run_case(weak, "paper-1", {}, 1, "HiGHS polygon, τ_max = 6 N m (binding)")
    rows.append(row)
    text = table(rows)
    print(text)
    write_result(
        OUT,
        {
            "machine": platform.processor() or platform.machine(),
            "mip_gap": 1e-4,
            "paper_s": PAPER_S,
            "target_s": TARGET_S,
            "rows": rows,
            "table": text,
        },
    )
    print(f"wrote {OUT}")


def table(rows: list[dict]) -> str:
    """The headline table (markdown): per case its times (s), against the paper's and the
    target, and its plan; – where a case has no such value."""
    header = ["case", "terrain", "build s", "solve s (median)", "÷ paper", "÷ target"]
    header += ["objective N s", "segments", "rounds", "workers", "worst τ ratio", "plans"]
    header += ["max s", "answers max s"]

    def cells(r: dict) -> list[str]:
        def f(k, fmt="{:.3f}"):
            return fmt.format(r[k]) if r.get(k) is not None else "–"

        return [
            r["case"],
            r["terrain"],
            f("build_s"),
            f("solve_s_median"),
            f("ratio_vs_paper", "{:.2f}"),
            f("ratio_vs_target", "{:.2f}"),
            f("objective", "{:.4f}"),
            r.get("segments", "–"),
            r.get("rounds", "–"),
            r.get("workers", "–"),
            f("worst_torque_ratio", "{:.3f}"),
            r.get("plans", "–"),
            f("solve_s_max"),
            f("answer_s_max"),
        ]

    return pipe_table(header, [cells(r) for r in rows])


if __name__ == "__main__":
    sys.exit(run_script("planner_speed.py", main))
