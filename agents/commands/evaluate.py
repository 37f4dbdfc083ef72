"""``legjump evaluate``: run a policy over an evaluation suite, write results and a plot."""

from __future__ import annotations

import argparse
from pathlib import Path

from agents.evaluate import evaluate, markdown_table, write_results
from agents.suites import bundled_suites, load_suite


def register(sub: argparse._SubParsersAction) -> None:
    p = sub.add_parser("evaluate", help="evaluate a policy on a seeded terrain suite")
    p.add_argument(
        "--policy",
        required=True,
        help="planner | planner:open_loop | random | ALGO:PATH.zip (e.g. ppo:m.zip)",
    )
    p.add_argument("--suite", required=True, help=f"suite name {bundled_suites()} or YAML path")
    p.add_argument("--episodes", type=int, default=None, help="first N terrains (default all)")
    p.add_argument("--jobs", type=int, default=1, help="worker processes")
    p.add_argument("--seed", type=int, default=0, help="base seed of env and policy")
    p.add_argument("--out", default=None, help="output directory (default results/SUITE-POLICY)")
    p.set_defaults(func=run)


def run(args: argparse.Namespace) -> int:
    suite = load_suite(args.suite)
    summary = evaluate(args.policy, suite, args.episodes, args.jobs, args.seed)
    tag = args.policy.replace(":", "-").replace("/", "_")
    out = Path(args.out or f"results/{suite.name}-{tag}")
    paths = write_results(summary, out)
    print(markdown_table([summary]))
    print("failures:", summary["failures"] or "none")
    for kind, path in paths.items():
        print(f"{kind:>4} -> {path}")
    return 0
