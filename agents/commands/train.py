"""``legjump train``: train a Stable-Baselines3 agent on LegJump-v3 into an output directory."""

from __future__ import annotations

import argparse
from pathlib import Path

from agents.agent_config import ALGOS
from agents.agent_dir import TRUST_PICKLE_HELP
from agents.cli import CommandError


def register(sub: argparse._SubParsersAction) -> None:
    p = sub.add_parser("train", help="train an SB3 agent (ppo, sac, td3) with a curriculum")
    p.add_argument("--algo", default=None, help=f"one of {list(ALGOS)}")
    p.add_argument("--out", default=None, help="output directory (model.zip, config.yaml, ...)")
    p.add_argument("--timesteps", type=int, default=None, help="budget in jumps")
    p.add_argument("--n-envs", type=int, default=None, help="worker envs (processes)")
    p.add_argument("--seed", type=int, default=0, help="seed of model, envs and terrains")
    p.add_argument("--config", default=None, help="hyperparameter YAML (configs/agents/ALGO.yaml)")
    p.add_argument("--training", default=None, help="curriculum/eval YAML (training.yaml)")
    p.add_argument("--init", default=None, help="agent directory to start PPO from (BC/DAgger)")
    p.add_argument("--resume", default=None, help="a checkpoint of a run to continue")
    p.add_argument("--trust-pickle", action="store_true", help=TRUST_PICKLE_HELP)
    p.set_defaults(func=run)


def run(args: argparse.Namespace) -> int:
    if args.resume is None:
        if args.algo is None or args.out is None:
            raise CommandError("--algo and --out are required (unless --resume)")
        if args.algo not in ALGOS:
            raise CommandError(f"--algo: unknown algorithm {args.algo!r}; valid are {list(ALGOS)}")
    from agents.train import TrainSettings, interactive, resume, train  # torch: after the checks

    if args.resume is not None:
        given = [
            f"--{k.replace('_', '-')}"
            for k in ("timesteps", "n_envs", "config", "training", "init")
            if getattr(args, k) is not None
        ]
        if given:
            raise CommandError(f"--resume continues with the run's own settings; drop {given}")
        result = resume(Path(args.resume), interactive(), args.trust_pickle)
        if args.out is not None and Path(args.out).resolve() != result.out.resolve():
            raise CommandError(f"--out {args.out!r}: the checkpoint belongs to {result.out}")
    else:
        settings = TrainSettings(
            args.algo,
            Path(args.out),
            args.timesteps,
            args.n_envs,
            args.seed,
            None if args.config is None else Path(args.config),
            None if args.training is None else Path(args.training),
            None if args.init is None else Path(args.init),
            interactive(),
            args.trust_pickle,
        )
        result = train(settings)
    print(
        f"trained {result.timesteps} jumps in {result.wall_time_s:.0f} s; best held-out success "
        f"{result.best_success_rate}; -> {result.out}"
    )
    return 0
