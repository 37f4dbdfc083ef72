"""The ``legjump`` command line: one subcommand per module in :mod:`agents.commands`."""

from __future__ import annotations

import argparse
import importlib
import sys

COMMANDS = ("terrain", "rollout", "plan", "demo", "evaluate")
"""Subcommand modules in ``agents/commands``; each has ``register(subparsers)``."""


def build_parser() -> argparse.ArgumentParser:
    parser = argparse.ArgumentParser(
        prog="legjump",
        description="A boom-mounted leg jumping over terrain: env, MIQCP planner, agents.",
    )
    sub = parser.add_subparsers(dest="command", required=True)
    for name in COMMANDS:
        importlib.import_module(f"agents.commands.{name}").register(sub)
    return parser


def main(argv: list[str] | None = None) -> int:
    args = build_parser().parse_args(argv)
    return int(args.func(args) or 0)


if __name__ == "__main__":
    sys.exit(main())
