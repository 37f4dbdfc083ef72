"""``legjump benchmark``: every policy × terrain set × robot, with costs, limits and aggregates.

    legjump benchmark [--policies planner,models/td3,td3=runs/td3-s*] [--suites easy,paper-2]
        [--robots leg,leg-mass-110,rig] --episodes N --out DIR [--jobs J]

Each cell is kept as it finishes (``DIR/cells/``), so a run stopped by Ctrl-C or SIGTERM
(which stop its workers and the emulated rig) resumes where it was; the report
(``benchmark.json``, ``benchmark.md``, ``pareto.png``, ``aggregate.png``) covers every cell in
``DIR``, so runs with different ``--robots`` or ``--suites`` into one ``DIR`` add up
(:mod:`agents.benchmark`).
"""

from __future__ import annotations

import argparse


def register(sub: argparse._SubParsersAction) -> None:
    p = sub.add_parser("benchmark", help="every policy on every terrain set and robot: one table")
    p.add_argument(
        "--policies",
        default=None,
        help="comma-separated: planner, planner-relaxed (its final-landing speed bounds at the "
        "robot's landing limits), any --policy of evaluate, or LABEL=GLOB for several seeds of "
        "one learner (td3=runs/td3-s*); default: planner, planner-relaxed and models/*",
    )
    p.add_argument(
        "--suites",
        default=None,
        help="comma-separated terrain sets: bundled suites and bundled terrains (a set of one); "
        "default all",
    )
    p.add_argument(
        "--robots",
        default="leg",
        help="comma-separated: leg, the model-error variants leg-* (configs/robot/), rig (the "
        "emulated rig in lockstep); default leg",
    )
    p.add_argument("--episodes", type=int, required=True, help="first N terrains of each set")
    p.add_argument("--jobs", type=int, default=1, help="worker processes per cell (rig: 1)")
    p.add_argument("--out", required=True, help="output directory (cells are kept there)")
    p.set_defaults(func=run)


def _choose(given: str | None, known: list[str], flag: str) -> list[str]:
    from agents.cli import CommandError

    if given is None:
        return known
    names = [n for n in given.split(",") if n]
    unknown = [n for n in names if n not in known]
    if unknown or not names:
        raise CommandError(f"{flag}: unknown {unknown or given!r}; known: {known}")
    return names


def run(args: argparse.Namespace) -> int:
    from agents.agent_dir import provenance
    from agents.benchmark import (
        default_policies,
        load_benchmark_config,
        parse_policies,
        robots,
        terrain_sets,
    )
    from agents.benchmark_cells import inputs_digest, run_cell
    from agents.benchmark_report import write_report
    from agents.cli import CommandError
    from agents.outputs import output_dir

    if args.episodes < 1:
        raise CommandError(f"--episodes must be >= 1, found {args.episodes}")
    if args.jobs < 1:
        raise CommandError(f"--jobs must be >= 1, found {args.jobs}")
    config = load_benchmark_config()
    sets = terrain_sets()
    chosen = _choose(args.suites, list(sets), "--suites")
    robot_names = _choose(args.robots, robots(), "--robots")
    items = default_policies() if args.policies is None else args.policies.split(",")
    try:
        runs = parse_policies([i for i in items if i], config)
    except ValueError as exc:
        raise CommandError(str(exc)) from exc
    out = output_dir(args.out, "--out")
    stamp = provenance()
    inputs = {run.spec: inputs_digest(run.spec) for run in runs}  # each policy's files read once
    total = len(runs) * len(chosen) * len(robot_names)
    done = 0
    for robot in robot_names:
        for name in chosen:
            for policy in runs:
                summary = run_cell(policy, name, sets[name], robot, args.episodes, args.jobs,
                                   out, stamp, inputs[policy.spec])  # fmt: skip
                done += 1
                print(
                    f"[{done}/{total}] {policy.tag} on {name} ({robot}): success "
                    f"{summary['success_rate']:.2f}, with limits "
                    f"{summary['success_rate_enforced']:.2f} ({summary['episodes']} episodes)",
                    flush=True,
                )
    paths = write_report(out, config)
    for kind, path in paths.items():
        print(f"{kind:>9} -> {path}")
    return 0
