"""Closed-loop fidelity of the planner policy: suites × (replan, open loop) × stance feedback,
and model error (``--sim-robot`` variants) on ``mixed``.

Each row is one evaluation (:func:`agents.evaluate.iter_episodes`; "on" is ``--kp``, ``--kd``),
kept under ``benchmarks/results/suite_fidelity/`` as soon as it finishes, so an interrupted run
resumes where it stopped (``--rerun`` evaluates again). The table (success with its 95 % interval,
failures, landing error median / p95 / p99) is printed and written to
``benchmarks/results/suite_fidelity.{json,md}``.

    python benchmarks/suite_fidelity.py [--suites mixed,hard] [--modes replan,open_loop]
        [--feedback off,on] [--variants leg-mass-110,...] [--episodes N] [--kp 300 --kd 30]

Targets (issue 19): replan >= 98 % on every suite, landing error median < 1 cm and p95 < 3 cm;
open loop >= 95 % on mixed with feedback; >= 95 % on mixed under each variant with replanning.
"""

from __future__ import annotations

import argparse
import json
import sys
from pathlib import Path
from typing import Any

import numpy as np

from agents.cli import run_script
from agents.evaluate import iter_episodes, summarise
from agents.markdown import pipe_table
from agents.stamp import stamped, write_result
from agents.suites import load_suite
from leg_env.robot import load_robot
from planners import load_planner_config

ROOT = Path(__file__).resolve().parent.parent
OUT = ROOT / "benchmarks" / "results"
ROWS = OUT / "suite_fidelity"
VARIANTS = ("leg-mass-110", "leg-friction-06", "leg-torque-90", "leg-heavy-leg")


def row_path(suite: str, mode: str, feedback: str, robot: str, gains: tuple[float, float]) -> Path:
    """A row's file: one per suite, mode, gains, sim robot and the planner's edge margin."""
    fb = "off" if feedback == "off" else f"{gains[0]:g}-{gains[1]:g}"
    margin = 100 * load_planner_config().edge_margin
    return ROWS / f"{suite}-{mode}-fb_{fb}-{robot}-m{margin:g}cm.json"


def evaluate_row(
    suite: str, mode: str, feedback: str, robot: str, gains: tuple[float, float], args
) -> dict[str, Any]:
    """One evaluation, summarised with its landing-error p99 (m) and the gains it used."""
    kp, kd = gains if feedback == "on" else (0.0, 0.0)
    env_kwargs: dict[str, Any] = {"controller": {"stance_kp": kp, "stance_kd": kd}}
    if robot != "leg":
        env_kwargs["sim_robot"] = load_robot(robot)
    spec = "planner" if mode == "replan" else "planner:open_loop"
    s = load_suite(suite)
    n = None if args.episodes is None else min(args.episodes, s.n_terrains)
    results = list(iter_episodes(spec, s, n, args.jobs, args.seed, True, env_kwargs))
    summary = summarise(spec, suite, results)
    errors = [e for r in results for e in r.landing_errors]
    row = {k: v for k, v in summary.items() if k != "per_episode"}
    row.update(
        mode=mode,
        feedback=feedback,
        stance_kp=kp,
        stance_kd=kd,
        sim_robot=robot,
        landing_error_p99_m=float(np.percentile(errors, 99)) if errors else None,
        edge_margin_m=load_planner_config().edge_margin,
        failed_terrains=[r.terrain for r in results if not r.success],
        landing_errors_m=errors,
    )
    return row


def fmt(v: float | None, spec: str) -> str:
    return "–" if v is None else format(v, spec)


def _cells(r: dict[str, Any]) -> list[str]:
    """One row of :func:`table`."""
    lo, hi = r["success_ci95"]
    e = r["landing_error_m"]
    cm = " / ".join(
        fmt(None if v is None else 100 * v, ".1f")
        for v in (e["median"], e["p95"], r["landing_error_p99_m"])
    )
    return [
        r["suite"],
        r["mode"],
        "off" if r["feedback"] == "off" else f"on ({r['stance_kp']:g}, {r['stance_kd']:g})",
        f"{100 * r['edge_margin_m']:g}",
        r["sim_robot"],
        r["episodes"],
        f"{r['success_rate']:.3f} [{lo:.2f}, {hi:.2f}]",
        ", ".join(f"{k} {v}" for k, v in r["failures"].items()) or "none",
        cm,
    ]


def table(rows: list[dict[str, Any]]) -> str:
    """The headline table (markdown): one row per suite, mode, feedback, margin and robot."""
    header = ["suite", "mode", "feedback (kp, kd)", "edge margin (cm)", "sim robot", "episodes"]
    header += ["success [95 % CI]", "failures", "landing error median / p95 / p99 (cm)"]
    return pipe_table(header, [_cells(r) for r in rows])


def main() -> None:
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--suites", default="mixed,easy,gaps,slopes,steps,hard,stones")
    p.add_argument("--modes", default="open_loop,replan")
    p.add_argument("--feedback", default="off,on")
    p.add_argument(
        "--variants", default=",".join(VARIANTS), help="sim robots, on mixed with replanning"
    )
    p.add_argument("--episodes", type=int, default=None, help="first N terrains of each suite")
    p.add_argument("--kp", type=float, default=300.0, help="stance_kp (N/m) of 'on'")
    p.add_argument("--kd", type=float, default=30.0, help="stance_kd (N s/m) of 'on'")
    p.add_argument("--seed", type=int, default=0)
    p.add_argument("--jobs", type=int, default=1, help="worker processes per evaluation")
    p.add_argument("--rerun", action="store_true", help="evaluate rows that are kept, again")
    args = p.parse_args()
    gains = (args.kp, args.kd)
    feedback = args.feedback.split(",")
    plan = [
        (suite, mode, fb, "leg")
        for suite in args.suites.split(",")
        if suite
        for mode in args.modes.split(",")
        for fb in feedback
    ]
    plan += [("mixed", "replan", fb, v) for v in args.variants.split(",") if v for fb in feedback]
    ROWS.mkdir(parents=True, exist_ok=True)
    for key in plan:
        path = row_path(*key, gains)
        if path.is_file() and not args.rerun:
            continue
        row = stamped(evaluate_row(*key, gains, args))  # kept, merged with earlier rows
        path.write_text(json.dumps(row, indent=1))
        print(table([row]).splitlines()[-1], flush=True)
    print(write_results())


def write_results() -> str:
    """The table of every kept row, written to ``suite_fidelity.{md,json}``."""
    rows = [json.loads(p.read_text()) for p in sorted(ROWS.glob("*.json"))]
    rows.sort(
        key=lambda r: (
            r["sim_robot"] != "leg",
            r["suite"],
            r["mode"],
            r["stance_kp"],
            r["stance_kd"],
        )
    )
    md = table(rows)
    (OUT / "suite_fidelity.md").write_text(md + "\n")
    slim = [{k: v for k, v in r.items() if k != "landing_errors_m"} for r in rows]
    write_result(OUT / "suite_fidelity.json", {"rows": slim, "table": md})
    return md


if __name__ == "__main__":
    sys.exit(run_script("suite_fidelity.py", main))
