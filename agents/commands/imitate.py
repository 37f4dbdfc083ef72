"""``legjump imitate``: distil the MIQCP planner into an SB3 policy (BC or DAgger)."""

from __future__ import annotations

import argparse
from pathlib import Path

from agents.imitation_config import METHODS
from agents.parallel import add_ray_argument


def register(sub: argparse._SubParsersAction) -> None:
    p = sub.add_parser("imitate", help="planner distillation by behaviour cloning or DAgger")
    p.add_argument("--method", required=True, choices=METHODS, help="bc or dagger")
    p.add_argument("--out", required=True, help="output directory (model.zip, config.yaml, ...)")
    p.add_argument("--episodes", type=int, default=None, help="expert episodes of the BC data")
    p.add_argument("--rounds", type=int, default=None, help="DAgger rounds")
    p.add_argument("--jobs", type=int, default=1, help="worker processes for the rollouts")
    add_ray_argument(p)
    p.add_argument("--seed", type=int, default=0, help="seed of terrains, mixture and network")
    p.add_argument("--config", default=None, help="imitation YAML (configs/agents/imitation.yaml)")
    p.set_defaults(func=run)


def run(args: argparse.Namespace) -> int:
    from agents.cli import check_seed
    from agents.imitation_config import ImitateSettings
    from agents.outputs import output_dir, removed_if_failed
    from agents.parallel import require_ray

    check_seed(args.seed)
    if args.ray is not None:
        require_ray()
    settings = ImitateSettings(
        args.method,
        Path(args.out),
        args.episodes,
        args.rounds,
        args.jobs,
        args.seed,
        None if args.config is None else Path(args.config),
        ray=args.ray,
    )
    from agents.imitation import imitate  # torch and the planner: after the input is checked

    with removed_if_failed(args.out):  # a failed run leaves no empty folder
        output_dir(args.out, "--out")
        records = imitate(settings)
    last = records[-1]
    print(
        f"{args.method}: {last['samples']} labelled states from {last['episodes']} episodes; "
        f"held-out success {last['heldout_success_rate']:.2f} (expert "
        f"{last['expert_success_rate']:.2f}); -> {args.out}"
    )
    return 0
