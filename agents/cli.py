"""Minimal ``legjump`` entry point for the planner branch (the lead's cli.py replaces it)."""

from __future__ import annotations

import argparse

from agents.commands import plan


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(prog="legjump")
    sub = parser.add_subparsers(dest="command", required=True)
    plan.register(sub)
    args = parser.parse_args(argv)
    return args.func(args)


if __name__ == "__main__":
    raise SystemExit(main())
