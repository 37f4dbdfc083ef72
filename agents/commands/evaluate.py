"""``legjump evaluate``: run a policy over an evaluation suite, write results and a plot.

Stopped by Ctrl-C or SIGTERM, it stops its workers and writes the episodes finished so far,
marked ``"partial": true``, before it exits (130 or 143).
"""

from __future__ import annotations

import argparse
import contextlib

from agents.agent_dir import TRUST_PICKLE_HELP
from agents.cli import CommandError, check_seed
from agents.parallel import add_ray_argument
from leg_env.config import bundled_names


def register(sub: argparse._SubParsersAction) -> None:
    p = sub.add_parser("evaluate", help="evaluate a policy on a seeded terrain suite")
    p.add_argument(
        "--policy",
        required=True,
        help="planner | planner:open_loop | nlp[:zeros|:heuristic|:miqcp] | random | an agent "
        "directory (models/dagger: its "
        "model.zip) | a model in one (runs/ppo/best_model.zip) | ALGO:PATH.zip (an SB3 file, "
        "with --trust-pickle)",
    )
    p.add_argument(
        "--suite", required=True, help=f"suite name {bundled_names('suites')} or YAML path"
    )
    p.add_argument("--episodes", type=int, default=None, help="first N terrains (default all)")
    p.add_argument("--jobs", type=int, default=1, help="worker processes (--ray: tasks at once)")
    add_ray_argument(p)
    p.add_argument("--seed", type=int, default=0, help="base seed of env and policy")
    p.add_argument(
        "--sim-robot",
        default=None,
        help="robot YAML (path or name in configs/robot/) the simulator builds; the policy and "
        "the controller keep the default robot (model error)",
    )
    p.add_argument("--out", default=None, help="output directory (default results/SUITE-POLICY)")
    p.add_argument("--trust-pickle", action="store_true", help=TRUST_PICKLE_HELP)
    p.set_defaults(func=run)


def _check_loads(spec: str, trust_pickle: bool) -> None:
    """A trained policy's files load (once, here, not in every worker); pickle-based files
    only with ``trust_pickle``."""
    from agents.agent_config import sb3_refusal
    from agents.policies import make_policy
    from leg_env.env import LegJumpEnv

    if spec.partition(":")[0] not in ("random", "planner", "nlp"):
        with sb3_refusal(f"--policy {spec!r}: does not load"):
            make_policy(spec, LegJumpEnv(), trust_pickle)


def run(args: argparse.Namespace) -> int:
    from agents.outputs import output_dir, removed_if_failed
    from agents.parallel import require_ray
    from agents.policies import check_policy_spec
    from agents.suites import load_suite
    from leg_env.robot import load_robot

    check_seed(args.seed)
    suite = load_suite(args.suite)
    check_policy_spec(args.policy, args.trust_pickle)
    if args.episodes is not None and not 1 <= args.episodes <= suite.n_terrains:
        raise CommandError(f"--episodes must be in [1, {suite.n_terrains}], found {args.episodes}")
    if args.jobs < 1:
        raise CommandError(f"--jobs must be >= 1, found {args.jobs}")
    if args.ray is not None:
        require_ray()
    env_kwargs = {}
    if args.sim_robot is not None:
        try:
            env_kwargs["sim_robot"] = load_robot(args.sim_robot)
        except (OSError, ValueError) as exc:
            raise CommandError(f"--sim-robot {args.sim_robot}: {exc}") from exc
    _check_loads(args.policy, args.trust_pickle)
    tag = args.policy.replace(":", "-").replace("/", "_")
    out_arg = args.out or f"results/{suite.name}-{tag}"
    with removed_if_failed(out_arg):  # a failed run leaves no empty folder
        return _evaluate(args, suite, env_kwargs, output_dir(out_arg, "--out"))


def _evaluate(args: argparse.Namespace, suite, env_kwargs: dict, out) -> int:
    from agents.evaluate import iter_episodes, markdown_table, summarise, write_results

    results = []
    episodes = iter_episodes(
        args.policy,
        suite,
        args.episodes,
        args.jobs,
        args.seed,
        env_kwargs=env_kwargs,
        policy_options={"trust_pickle": True} if args.trust_pickle else None,
        ray=args.ray,
    )
    try:
        with contextlib.closing(episodes):
            results.extend(episodes)
    except BaseException:
        if results:  # what finished is kept, marked partial
            partial = summarise(args.policy, suite.name, results, True)
            paths = write_results(partial, out, plot=False)  # no plot: exit promptly
            print(f"partial results ({len(results)} episodes) -> {paths['json']}")
        raise
    summary = summarise(args.policy, suite.name, results)
    paths = write_results(summary, out)
    print(markdown_table([summary]))
    print("failures:", summary["failures"] or "none")
    for kind, path in paths.items():
        print(f"{kind:>4} -> {path}")
    return 0
