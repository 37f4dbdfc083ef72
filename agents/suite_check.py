"""Build a course suite once: draw its courses, keep those with a plan, record the others.

    python -m agents.suite_check long    # writes the suite's ``dropped`` and prints a report

A draw has a plan when :meth:`planners.policy.PlannerPolicy.plan_course` chains the planner's
jumps from the start to the goal (the receding horizon's first jumps, each next decision from
the last one's planned touchdown, all within the true limits), or, on a course within
fewest-jumps reach, when the planner has a plan. Draws are checked in order until the suite has
``n_terrains``; each dropped draw is written to the suite YAML under ``dropped`` with why, so
the suite's terrains are fixed and never include a course the planner cannot do.
"""

from __future__ import annotations

import argparse
import dataclasses
import sys
from pathlib import Path

import yaml

from agents.suites import Suite, load_suite
from leg_env.config import resolve_config_file
from leg_env.env import LegJumpEnv
from leg_env.terrain import Terrain


def why_no_plan(terrain: Terrain) -> str:
    """ "" where the planner policy has a plan of the whole course from its start, else why."""
    from planners.policy import PlannerPolicy

    env = LegJumpEnv(terrain=terrain)
    try:
        env.reset(seed=0)
        plan = PlannerPolicy(env).plan_course()
        return "" if plan.feasible else plan.message
    finally:
        env.close()


def build(suite: Suite, report=print) -> dict[str, str]:
    """The dropped draws of ``suite`` (index → why), checking draws until it has its
    ``n_terrains``; ``report`` gets one line per draw."""
    if suite.length is None:
        raise ValueError(f"suite {suite.name!r}: only a course suite (with length) is built")
    dropped: dict[str, str] = {}
    kept, j = 0, 0
    while kept < suite.n_terrains:  # type: ignore[operator]
        terrain = suite.draw(j)
        why = why_no_plan(terrain)
        if why:
            dropped[str(j)] = why
            report(f"draw {j}: dropped ({why})")
        else:
            kept += 1
            report(f"draw {j}: kept as terrain {kept - 1} ({terrain.goal[1]:.1f} m)")
        j += 1
    return dropped


def main(argv: list[str] | None = None) -> int:
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("suite", help="course suite name or YAML path")
    args = p.parse_args(argv)
    path = Path(resolve_config_file(args.suite, "suites"))
    suite = dataclasses.replace(load_suite(path), dropped={})
    dropped = build(suite, lambda line: print(line, flush=True))
    text = path.read_text().split("\ndropped:")[0].rstrip("\n") + "\n"
    if dropped:
        listing = {"dropped": dropped}
        text += yaml.safe_dump(listing, sort_keys=False, width=1000, allow_unicode=True)
    path.write_text(text)
    print(f"{suite.name}: {suite.n_terrains} kept, {len(dropped)} dropped -> {path}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
