"""Foothold margins against feasibility: for each suite terrain, whether the planner has a plan
from rest (fewest jumps) with each ``edge_margin``, and which terrains a wider margin closes.

The landing error the closed loop shows (``benchmarks/suite_fidelity.py``: p99 over the seven
suites) is what a foothold's distance from its segment's ends must cover; this says what a
margin that wide costs in terrains without a plan.

    python benchmarks/margin_feasibility.py [--margins 0.03,0.035,0.04] [--suites easy,...,stones]

Prints a table and writes ``benchmarks/results/margin_feasibility.json``.
"""

from __future__ import annotations

import argparse
import sys
from pathlib import Path

from agents.cli import run_script
from agents.markdown import pipe_table
from agents.stamp import write_result
from agents.suites import load_suite
from leg_env.env_config import load_env_config
from leg_env.robot import load_robot
from planners import MiqcpPlanner, load_planner_config

OUT = Path(__file__).resolve().parent / "results" / "margin_feasibility.json"
SUITES = "easy,gaps,steps,slopes,mixed,hard,stones"


def feasible(robot, terrain, cfg, stand: float) -> tuple[bool, str]:
    plan = MiqcpPlanner(robot, terrain, cfg, stand_height=stand).plan(explain=False)
    return plan.feasible, plan.message


def main() -> None:
    p = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    p.add_argument("--margins", default="0.03,0.035,0.04", help="edge_margin values (m)")
    p.add_argument("--suites", default=SUITES)
    args = p.parse_args()
    try:
        margins = [float(m) for m in args.margins.split(",")]
    except ValueError:
        p.error(f"--margins {args.margins!r}: comma-separated numbers (m)")
    robot, stand = load_robot(), load_env_config().stand_height
    cfgs = [load_planner_config(overrides={"edge_margin": m}) for m in margins]
    rows, closed = [], {}
    for name in args.suites.split(","):
        suite = load_suite(name)
        counts = [0] * len(margins)
        for i in range(suite.n_terrains):
            terrain = suite.terrain(i)
            ok = [feasible(robot, terrain, cfg, stand)[0] for cfg in cfgs]
            counts = [c + o for c, o in zip(counts, ok, strict=True)]
            if ok[0] and not all(ok):
                closed[terrain.name] = [m for m, o in zip(margins, ok, strict=True) if not o]
            print(f"{terrain.name}: {ok}", file=sys.stderr, flush=True)
        rows.append({"suite": name, "terrains": suite.n_terrains, "feasible": counts})
    text = table(margins, rows)
    print(text)
    print("closed by a wider margin:", closed or "none")
    write_result(OUT, {"margins_m": margins, "suites": rows, "closed": closed, "table": text})
    print(f"wrote {OUT}")


def table(margins: list[float], rows: list[dict]) -> str:
    """The headline table (markdown): per suite, the terrains with a plan at each margin (m)."""
    header = ["suite", "terrains", *(f"feasible at {m * 100:g} cm" for m in margins)]
    return pipe_table(header, [[r["suite"], r["terrains"], *r["feasible"]] for r in rows])


if __name__ == "__main__":
    sys.exit(run_script("margin_feasibility.py", main))
