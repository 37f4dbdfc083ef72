"""Planner-as-policy on an evaluation suite: replanning vs open loop vs random, plus the demo.

Prints the markdown table and writes ``benchmarks/results/policy_eval.json`` (the summaries
without per-episode lists) and the per-policy results under ``benchmarks/results/eval/``.
Targets: replanning succeeds on >= 95 % of the suite's feasible terrains, median
landing error < 3 cm, median decision time < 0.3 s, ``legjump demo`` < 60 s.

    python benchmarks/policy_eval.py [--suite mixed] [--episodes N] [--jobs 2]
"""

from __future__ import annotations

import argparse
import subprocess
import sys
import tempfile
import time
from pathlib import Path

from agents.cli import run_script
from agents.evaluate import evaluate, markdown_table, write_results
from agents.stamp import write_result
from agents.suites import load_suite

OUT = Path(__file__).parent / "results"


def time_demo() -> float:
    """Wall time (s) of ``legjump demo`` in a fresh process, video included."""
    with tempfile.TemporaryDirectory() as tmp:
        t0 = time.perf_counter()
        subprocess.run(
            [sys.executable, "-m", "agents.cli", "demo", "--out", tmp],
            check=False,
            capture_output=True,
        )
        return time.perf_counter() - t0


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--suite", default="mixed")
    parser.add_argument("--episodes", type=int, default=None)
    parser.add_argument("--jobs", type=int, default=2)
    parser.add_argument("--policies", default="planner,planner:open_loop,random")
    args = parser.parse_args()
    suite = load_suite(args.suite)
    summaries = []
    for spec in args.policies.split(","):
        s = evaluate(spec, suite, args.episodes, args.jobs)
        write_results(s, OUT / "eval" / f"{suite.name}-{spec.replace(':', '-')}")
        summaries.append(s)
    demo_s = time_demo()
    print(markdown_table(summaries))
    print(f"\nlegjump demo: {demo_s:.1f} s (target < 60 s)")
    for s in summaries:
        print(f"{s['policy']}: failures {s['failures']}")
    write_result(
        OUT / "policy_eval.json",
        {
            "suite": suite.name,
            "summaries": [{k: v for k, v in s.items() if k != "per_episode"} for s in summaries],
            "demo_wall_s": demo_s,
        },
        indent=2,
    )
    print(f"-> {OUT / 'policy_eval.json'}")


if __name__ == "__main__":
    sys.exit(run_script("policy_eval.py", main))
