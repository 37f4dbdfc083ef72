"""Planner A/B: the same plans and no slower, against another commit, measured side by side.

For a planner change that must not change any plan (a refactor), this solves the same cases
with this checkout (B) and with a git revision (A), in alternating child processes on the
same machine, and compares them: objective (N s, to ``--tol``) and foothold-segment sequence
of every plan, for the default config and for ``paper-only``, and the median solve time (s)
of each case. The cases: paper-1 and paper-2 (2 jumps), two replans on paper-2 from a
perturbed touchdown (a moving start), and the first ``--per-suite`` terrains of each of the
five original suites in fewest-jumps mode (what the planner policy solves first).

    python benchmarks/planner_ab.py --against HEAD~1 [--repeats 3] [--per-suite 10]
    python benchmarks/planner_ab.py --against HEAD~1 --closed-loop

Prints a table, writes ``benchmarks/results/planner_ab.json``, and exits 1 when a plan
differs. Run it alone: the machine's other load is in the timings. ``--closed-loop`` instead
runs the planner policy (``legjump evaluate --policy planner``) on every episode of the five
suites with each revision and compares the episodes field by field (success, failure, jumps,
reward, torque, landing errors; not the times), writing ``planner_ab_closed_loop.json``.
"""

from __future__ import annotations

import argparse
import inspect
import json
import os
import statistics
import subprocess
import sys
import tempfile
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent
OUT = ROOT / "benchmarks" / "results" / "planner_ab.json"
OUT_CLOSED = ROOT / "benchmarks" / "results" / "planner_ab_closed_loop.json"
SUITES = ("easy", "gaps", "steps", "slopes", "mixed")
CONFIGS = ("miqcp", "paper-only")


def _config(name: str):
    """The named planner config, at this revision or at one from before ``--config``."""
    from leg_env.config import config_dir, load_yaml
    from planners.miqcp import config as planner_config

    if "groups" in load_yaml(config_dir() / "planner" / "paper-only.yaml"):
        return planner_config.load_planner_config(name)
    over = None if name == "miqcp" else load_yaml(config_dir() / "planner" / f"{name}.yaml")
    return planner_config.load_planner_config(overrides=over)


def _planner(robot, terrain, cfg):
    from leg_env.env_config import load_env_config
    from planners import MiqcpPlanner

    if "stand_height" in inspect.signature(MiqcpPlanner).parameters:
        return MiqcpPlanner(robot, terrain, cfg, stand_height=load_env_config().stand_height)
    return MiqcpPlanner(robot, terrain, cfg)


def _row(case: str, plan) -> dict:
    segments = [j.segment for j in plan.jumps] + ([plan.final["segment"]] if plan.final else [])
    return {
        "case": case,
        "status": plan.status,
        "objective": plan.objective,
        "segments": segments,
        "solve_s": plan.solve_time_s,
    }


def worker(config: str, per_suite: int) -> list[dict]:
    """Every case of one config in this process (the revision on ``sys.path``)."""
    import numpy as np

    from agents.suites import load_suite
    from leg_env.robot import load_robot
    from leg_env.terrain import load_terrain
    from planners import TouchdownState

    robot = load_robot("leg")
    cfg = _config(config)
    rows = []
    for name in ("paper-1", "paper-2"):
        planner = _planner(robot, load_terrain(name), cfg)
        plan = planner.plan(n_jumps=2)
        rows.append(_row(name, plan))
        if name == "paper-2" and plan.feasible:  # what the policy solves after a landing
            rng = np.random.default_rng(0)
            second = plan.jumps[1]
            for k in range(2):
                start = TouchdownState(
                    second.foothold,
                    second.segment,
                    tuple(np.add(second.com_touchdown, rng.normal(0, 0.005, 2))),
                    tuple(np.add(second.vel_touchdown, rng.normal(0, 0.05, 2))),
                )
                rows.append(_row(f"paper-2 replan {k}", planner.plan(start, n_jumps=1)))
    for suite_name in SUITES:
        suite = load_suite(suite_name)
        for i in range(per_suite):
            terrain = suite.terrain(i)
            rows.append(_row(terrain.name, _planner(robot, terrain, cfg).plan()))
    return rows


def _run(tree: Path, config: str, per_suite: int) -> list[dict]:
    env = dict(os.environ, PYTHONPATH=str(tree), LEGJUMP_CONFIGS=str(tree / "configs"))
    out = subprocess.run(
        [sys.executable, __file__, "--worker", config, "--per-suite", str(per_suite)],
        env=env, cwd=tree, check=True, capture_output=True, text=True,
    )  # fmt: skip
    return json.loads(next(line for line in out.stdout.splitlines() if line.startswith("[")))


def compare(a: list[list[dict]], b: list[list[dict]], tol: float) -> list[dict]:
    """Per case: whether A's and B's plans agree, and each side's median solve time."""
    rows = []
    for k, first in enumerate(a[0]):
        other = b[0][k]
        same = first["status"] == other["status"] and first["segments"] == other["segments"]
        if first["objective"] is not None or other["objective"] is not None:
            same &= None not in (first["objective"], other["objective"]) and abs(
                first["objective"] - other["objective"]
            ) <= tol * max(1.0, abs(first["objective"]))
        rows.append({
            "case": first["case"],
            "same": bool(same),
            "a": {key: first[key] for key in ("status", "objective", "segments")},
            "b": {key: other[key] for key in ("status", "objective", "segments")},
            "a_solve_s": statistics.median(r[k]["solve_s"] for r in a),
            "b_solve_s": statistics.median(r[k]["solve_s"] for r in b),
        })  # fmt: skip
    return rows


def closed_loop(old: Path, out: Path) -> dict:
    """Episode-by-episode comparison of the planner policy on the five suites, A vs B."""
    suites, differ = {}, 0
    for suite in SUITES:
        runs = {}
        for side, tree in (("a", old), ("b", ROOT)):
            print(f"closed loop: {suite} with {side}", file=sys.stderr)
            env = dict(os.environ, PYTHONPATH=str(tree), LEGJUMP_CONFIGS=str(tree / "configs"))
            cmd = [sys.executable, "-m", "agents.cli", "evaluate", "--policy", "planner"]
            cmd += ["--suite", suite, "--jobs", "1", "--out", str(out / f"{side}-{suite}")]
            done = out / f"{side}-{suite}" / "results.json"
            if not done.is_file():  # an earlier run's suite is kept: the comparison resumes
                subprocess.run(cmd, env=env, cwd=tree, check=True, capture_output=True)
            runs[side] = json.loads(done.read_text())
        eps = [runs[s]["per_episode"] for s in ("a", "b")]
        keys = [k for k in eps[0][0] if "time" not in k]
        bad = [x["index"] for x, y in zip(*eps, strict=True) if any(x[k] != y[k] for k in keys)]
        differ += len(bad)
        rates = [runs[s]["success_rate"] for s in ("a", "b")]
        suites[suite] = {"episodes": len(eps[0]), "success": rates, "differ": bad, "fields": keys}
    return {"suites": suites, "episodes_differ": differ, "table": closed_loop_table(suites)}


def closed_loop_table(suites: dict) -> str:
    """The closed-loop table (markdown): per suite, both sides' success and the episodes that
    differ."""
    from agents.markdown import pipe_table  # here: the worker runs revision A's tree

    header = ["suite", "episodes", "A success", "B success", "episodes that differ"]
    rows = [
        [suite, s["episodes"], f"{s['success'][0]:.3f}", f"{s['success'][1]:.3f}", len(s["differ"])]
        for suite, s in suites.items()
    ]
    return pipe_table(header, rows)


def table(result: dict) -> str:
    """The plans table (markdown): per config and case, whether the plans are the same and
    both sides' median solve times (s), then each config's total."""
    from agents.markdown import pipe_table  # here: the worker runs revision A's tree

    rows = []
    for config, c in result["configs"].items():
        for row in c["cases"]:
            ratio = row["b_solve_s"] / row["a_solve_s"] if row["a_solve_s"] else float("nan")
            rows.append(
                [
                    config,
                    row["case"],
                    "yes" if row["same"] else "NO",
                    f"{row['a_solve_s']:.3f}",
                    f"{row['b_solve_s']:.3f}",
                    f"{ratio:.2f}",
                ]
            )
        total_a, total_b = c["total_a_s"], c["total_b_s"]
        rows.append(
            [config, "total", "", f"{total_a:.2f}", f"{total_b:.2f}", f"{total_b / total_a:.2f}"]
        )
    head = f"A = {result['against']}, B = this checkout; median solve s of {result['repeats']} runs"
    return head + "\n\n" + pipe_table(["config", "case", "same plan", "A s", "B s", "B / A"], rows)


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--against", default="HEAD", help="git revision A (default HEAD)")
    parser.add_argument("--repeats", type=int, default=3, help="runs of each side")
    parser.add_argument("--per-suite", type=int, default=10, help="terrains of each suite")
    parser.add_argument("--tol", type=float, default=1e-6, help="objective tolerance (relative)")
    parser.add_argument("--closed-loop", action="store_true", help="compare suite episodes")
    parser.add_argument(
        "--runs", type=Path, help="--closed-loop: keep the evaluations here (and resume them)"
    )
    parser.add_argument("--worker", choices=CONFIGS, help=argparse.SUPPRESS)
    args = parser.parse_args()
    if args.worker:
        print(json.dumps(worker(args.worker, args.per_suite)))
        return
    from agents.stamp import write_result  # not in the worker, which runs revision A's tree

    if args.repeats < 1 or args.per_suite < 0:
        parser.error(f"--repeats {args.repeats} / --per-suite {args.per_suite}: too small")
    with tempfile.TemporaryDirectory() as tmp:
        old = Path(tmp) / "a"
        subprocess.run(
            ["git", "-C", str(ROOT), "worktree", "add", "-q", "--detach", str(old), args.against],
            check=True,
        )
        try:
            if args.closed_loop:
                runs = args.runs or Path(tmp)
                result = {"against": args.against, **closed_loop(old, runs)}
                write_result(OUT_CLOSED, result)
                print(result["table"] + f"\n\nwrote {OUT_CLOSED}")
                sys.exit(1 if result["episodes_differ"] else 0)
            result = {"against": args.against, "repeats": args.repeats, "configs": {}}
            for config in CONFIGS:
                runs = {"a": [], "b": []}
                for r in range(args.repeats):
                    for side, tree in (("a", old), ("b", ROOT)):
                        print(f"{config}: run {r + 1}/{args.repeats} of {side}", file=sys.stderr)
                        runs[side].append(_run(tree, config, args.per_suite))
                result["configs"][config] = compare(runs["a"], runs["b"], args.tol)
        finally:
            subprocess.run(["git", "-C", str(ROOT), "worktree", "remove", "--force", str(old)])
    differ = 0
    for config, rows in result["configs"].items():
        differ += sum(not row["same"] for row in rows)
        total_a = sum(r["a_solve_s"] for r in rows)
        total_b = sum(r["b_solve_s"] for r in rows)
        result["configs"][config] = {"cases": rows, "total_a_s": total_a, "total_b_s": total_b}
    result["table"] = table(result)
    print(result["table"])
    result["plans_differ"] = differ
    write_result(OUT, result)
    print(f"\n{differ} plan(s) differ; wrote {OUT}")
    sys.exit(1 if differ else 0)


if __name__ == "__main__":
    main()
