"""Whole-course planning against course length: the enumerating fewest-jumps search, the
one-MILP mode (:func:`planners.miqcp.whole_course.plan_whole_course`) and the receding chain.

The courses are prefixes of the gallery's ``course-9m``: the goal on the middle half of its
k-th platform (k = ``--platforms``; the whole course, with its own goal, at 11). Per prefix:

* **enumerated** — ``MiqcpPlanner.plan()`` with ``max_jumps`` = ``jump_limit``: fewest jumps,
  one foothold sequence at a time; refused (``max_sequences``) where a count opens too many;
* **one MILP** — per count from one jump up, the oracle's MILP with Ξ free (every cell exact),
  at most ``--time-limit`` s a solve, then the refinement of its sequence;
* **receding chain** — :meth:`planners.policy.PlannerPolicy.plan_course`: two-jump plans
  toward the course graph's targets, chained from each plan's first landing (a plan of the
  whole course, not proved optimal).

Writes ``benchmarks/results/whole_course.json`` and ``whole_course.png`` (solve time against
course length, one marker per method, labelled with the jumps found).

    python benchmarks/whole_course.py [--platforms 2 3 4 5 7 11] [--time-limit 60]
"""

from __future__ import annotations

import argparse
import dataclasses
import json
import os
import platform
import sys
import time
from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt

sys.path.insert(0, str(Path(__file__).resolve().parent.parent))

from agents.markdown import pipe_table
from agents.stamp import write_result
from leg_env.config import to_dict
from leg_env.env import LegJumpEnv
from leg_env.env_config import load_env_config
from leg_env.robot import load_robot
from leg_env.terrain import Terrain, load_terrain
from planners import MiqcpPlanner, load_planner_config
from planners.miqcp.planner import ProblemTooLarge
from planners.miqcp.whole_course import plan_whole_course
from planners.plan import TouchdownState
from planners.policy import PlannerPolicy

OUT = Path(__file__).parent / "results" / "whole_course.json"


def prefix(course: Terrain, k: int) -> Terrain:
    """``course`` up to its k-th platform, the goal on that platform's middle half (all of
    ``course``, with its own goal, where k is its number of platforms)."""
    if k >= len(course.segments):
        return course
    segs = course.segments[:k]
    last = segs[-1]
    quarter = 0.25 * (last.x1 - last.x0)
    return Terrain(f"{course.name}-{k}", segs, (last.x0 + quarter, last.x1 - quarter), course.start)


def run(k: int, course: Terrain, time_limit: float) -> dict:
    robot, stand = load_robot(None), load_env_config().stand_height
    terrain = prefix(course, k)
    cfg = load_planner_config()
    row: dict = {"platforms": k, "length_m": terrain.goal[1] - terrain.start}
    enum_cfg = dataclasses.replace(cfg, max_jumps=cfg.jump_limit)
    t0 = time.perf_counter()
    try:
        plan = MiqcpPlanner(robot, terrain, enum_cfg, stand_height=stand).plan(explain=False)
        row["enumerated"] = {"status": plan.status, "jumps": len(plan.jumps),
                             "objective": plan.objective}  # fmt: skip
    except ProblemTooLarge as exc:
        row["enumerated"] = {"status": "refused", "jumps": None, "why": str(exc)}
    row["enumerated"]["time_s"] = time.perf_counter() - t0
    milp_cfg = dataclasses.replace(cfg, time_limit_s=time_limit)
    t0 = time.perf_counter()
    plan = plan_whole_course(MiqcpPlanner(robot, terrain, milp_cfg, stand_height=stand))
    row["one_milp"] = {
        "status": plan.status, "jumps": len(plan.jumps), "objective": plan.objective,
        "samples_objective": plan.stats.samples_objective,
        "counts": to_dict(plan.stats.whole_course), "time_s": time.perf_counter() - t0,
    }  # fmt: skip
    env = LegJumpEnv(terrain=terrain)
    env.reset(seed=0)
    t0 = time.perf_counter()
    chain = PlannerPolicy(env).plan_course(TouchdownState.at_rest(terrain, stand))
    row["receding_chain"] = {"status": chain.status, "why": chain.message,
                             "jumps": len(chain.jumps), "objective": chain.objective,
                             "time_s": time.perf_counter() - t0}  # fmt: skip
    env.close()
    return row


def table(rows: list[dict]) -> str:
    """The headline table (markdown): per course, each mode's answer and time (s)."""

    def cell(r: dict) -> str:
        n = f"{r['jumps']} jumps, " if r.get("jumps") else ""
        return f"{r['status']}: {n}{r['time_s']:.1f} s"

    header = ["platforms", "length (m)", "enumerated", "one MILP", "receding chain"]
    cells = [
        [r["platforms"], f"{r['length_m']:.2f}"]
        + [cell(r[k]) for k in ("enumerated", "one_milp", "receding_chain")]
        for r in rows
    ]
    return pipe_table(header, cells)


def plot(rows: list[dict], path: Path) -> None:
    fig, ax = plt.subplots(figsize=(7, 4))
    for key, label, marker in (
        ("enumerated", "enumerated search", "o"),
        ("one_milp", "one MILP (oracle) + refinement", "s"),
        ("receding_chain", "receding chain (not proved)", "^"),
    ):
        xs = [r["length_m"] for r in rows]
        ys = [r[key]["time_s"] for r in rows]
        ax.semilogy(xs, ys, marker=marker, label=label)
        for x, y, r in zip(xs, ys, rows, strict=True):
            st = r[key]
            tag = f"{st['jumps']}" if st["status"] in ("optimal", "feasible") else st["status"]
            ax.annotate(tag, (x, y), textcoords="offset points", xytext=(3, 3), fontsize=7)
    ax.set_xlabel("course length, start to goal (m)")
    ax.set_ylabel("wall time (s)")
    ax.set_title("Whole-course planning on prefixes of course-9m (labels: jumps or status)")
    ax.legend(fontsize=8)
    fig.tight_layout()
    fig.savefig(path, dpi=120)


def main() -> None:
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--platforms", type=int, nargs="+", default=[2, 3, 4, 5, 7, 11])
    p.add_argument("--time-limit", type=float, default=60.0, help="s per one-MILP solve")
    args = p.parse_args()
    course = load_terrain("course-9m")
    rows = []
    for k in args.platforms:
        rows.append(run(k, course, args.time_limit))
        print(table(rows).splitlines()[-1], flush=True)
    plot(rows, OUT.with_suffix(".png"))
    data = {
        "machine": f"{platform.processor() or platform.machine()}, {os.cpu_count()} cores "
        "(shared with other runs while measured)",
        "time_limit_s": args.time_limit,
        "rows": rows,
        "table": table(rows),
    }
    write_result(OUT, json.loads(json.dumps(data, default=float)))
    print(table(rows))


if __name__ == "__main__":
    main()
