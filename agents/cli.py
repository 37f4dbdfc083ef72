"""The ``legjump`` command line: one subcommand per module in :mod:`agents.commands`.

Every command shares one error style: an input error (a bad value, a missing file, a config
that does not load) prints ``legjump <command>: error: <what and which value>`` on stderr and
exits 2, argparse's convention (1 for ``plan``, whose 2 means infeasible), without a traceback
(``--debug`` shows it). Ctrl-C exits 130
and SIGTERM 143, after the command has stopped its workers.
"""

from __future__ import annotations

import argparse
import importlib
import signal
import sys
import threading
import traceback

COMMANDS = ("terrain", "rollout", "plan", "demo", "evaluate", "train", "imitate", "rig", "log")
"""Subcommand modules in ``agents/commands``; each has ``register(subparsers)``."""

EXIT_USAGE = 2
"""Exit status of an input error (argparse's own for a bad command line)."""
EXIT_SIGINT = 128 + signal.SIGINT
EXIT_SIGTERM = 128 + signal.SIGTERM


class CommandError(Exception):
    """An input error a command found: its message names the value and what is wrong."""


class Terminated(BaseException):
    """SIGTERM, raised in the main thread so that ``finally`` blocks stop workers, as for
    Ctrl-C. A BaseException: ``except Exception`` must not swallow it."""


def _input_errors() -> tuple[type[BaseException], ...]:
    """The exceptions that mean bad input rather than a bug: printed without a traceback."""
    from leg_env.config import ConfigError

    return (CommandError, ConfigError, ValueError, FileNotFoundError, IsADirectoryError,
            NotADirectoryError, PermissionError)  # fmt: skip


def build_parser() -> argparse.ArgumentParser:
    parser = argparse.ArgumentParser(
        prog="legjump",
        description="A boom-mounted leg jumping over terrain: env, MIQCP planner, agents.",
    )
    parser.add_argument("--debug", action="store_true", help="show the traceback of an input error")
    sub = parser.add_subparsers(dest="command", required=True)
    for name in COMMANDS:
        importlib.import_module(f"agents.commands.{name}").register(sub)
    return parser


def _raise_terminated(signum, frame) -> None:
    raise Terminated


def main(argv: list[str] | None = None) -> int:
    in_main = threading.current_thread() is threading.main_thread()
    # before the commands' modules load (seconds): a SIGTERM meanwhile ends cleanly too
    previous = signal.signal(signal.SIGTERM, _raise_terminated) if in_main else None
    command, args = "startup", None
    try:
        args = build_parser().parse_args(argv)
        command = args.command
        return int(args.func(args) or 0)
    except KeyboardInterrupt:
        print(f"legjump {command}: interrupted", file=sys.stderr)
        return EXIT_SIGINT
    except Terminated:
        print(f"legjump {command}: terminated", file=sys.stderr)
        return EXIT_SIGTERM
    except _input_errors() as exc:
        if args is not None and args.debug:
            traceback.print_exc()
        print(f"legjump {command}: error: {exc}", file=sys.stderr)
        return getattr(args, "input_error_exit", EXIT_USAGE)
    finally:
        if in_main:
            signal.signal(signal.SIGTERM, previous)


if __name__ == "__main__":
    # `python -m agents.cli`: run the importable module's main, so that the CommandError it
    # catches is the class the commands import (this __main__ copy's would miss theirs)
    from agents.cli import main as _main

    sys.exit(_main())
