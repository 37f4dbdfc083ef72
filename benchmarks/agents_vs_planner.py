"""The committed comparison: ``legjump benchmark`` over every committed agent and the planner
on every terrain set, the model-error robots and the emulated rig, in three runs into one
directory (the episodes per set shrink with the robot's cost; the cells are kept, so a stopped
run resumes):

* nominal robot ``leg``: every set, the first 20 terrains of each suite;
* the model-error robots ``leg-*``: ``mixed`` (its first 10), ``paper-1`` and ``paper-2``;
* the emulated rig in lockstep: ``easy`` and ``mixed`` (the first 3 of each), ``paper-1`` and
  ``paper-2``.

Those subsets are what 30 minutes of a shared 2-core machine allowed (the planner's cells take
most of it); ``legjump benchmark`` runs any larger one. ``--seeds LABEL=GLOB`` (repeatable) adds
a learner trained from several seeds to every run as one row (``'td3-v3=runs/td3-v3-s[0-9]'``:
the commands in ``models/README.md``); the committed report was made with it. A kept cell is
read back only while the code, configs and model files it ran with are unchanged, so the
planner's cells can be run first and the learners' as their seeds finish.

Then moves the report beside the other results: ``benchmarks/results/agents_vs_planner.json``,
``.md`` (the full table, every cell), ``.png`` (success against cost) and
``agents_vs_planner_aggregate.png`` (IQM with intervals, performance profiles).

    python benchmarks/agents_vs_planner.py [--jobs 1] [--seeds LABEL=GLOB ...]
"""

from __future__ import annotations

import argparse
import sys
from pathlib import Path

from agents.benchmark import default_policies, robots
from agents.cli import main as legjump
from agents.cli import run_script

RESULTS = Path(__file__).resolve().parent / "results"
OUT = RESULTS / "agents_vs_planner"
RUNS = (
    ("leg", None, 20),
    (",".join(r for r in robots() if r.startswith("leg-")), "mixed,paper-1,paper-2", 10),
    ("rig", "easy,mixed,paper-1,paper-2", 3),
)
"""(--robots, --suites or None for all, --episodes) of each run."""


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--jobs", type=int, default=1)
    parser.add_argument("--seeds", action="append", default=[], metavar="LABEL=GLOB")
    args = parser.parse_args()
    policies = ",".join([*default_policies(), *args.seeds])
    for robot_list, suites, episodes in RUNS:
        argv = ["benchmark", "--policies", policies, "--robots", robot_list]
        argv += ["--episodes", str(episodes)]
        argv += ["--suites", suites] if suites else []
        code = legjump([*argv, "--jobs", str(args.jobs), "--out", str(OUT)])
        if code:
            return code
    for name, target in (
        ("benchmark.json", "agents_vs_planner.json"),
        ("benchmark.md", "agents_vs_planner.md"),
        ("pareto.png", "agents_vs_planner.png"),
        ("aggregate.png", "agents_vs_planner_aggregate.png"),
    ):
        (OUT / name).replace(RESULTS / target)
    print(f"-> {RESULTS / 'agents_vs_planner.md'}, .json, .png, _aggregate.png")
    return 0


if __name__ == "__main__":
    sys.exit(run_script("agents_vs_planner.py", main))
