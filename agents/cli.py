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
from collections.abc import Callable

from leg_env.exit_status import EXIT_SIGINT, EXIT_SIGTERM

COMMANDS = (
    "terrain",
    "rollout",
    "plan",
    "demo",
    "evaluate",
    "benchmark",
    "train",
    "imitate",
    "sweep",
    "rig",
    "log",
)
"""Subcommand modules in ``agents/commands``; each has ``register(subparsers)``."""

EXIT_USAGE = 2
"""Exit status of an input error (argparse's own for a bad command line)."""


class CommandError(Exception):
    """An input error a command found: its message names the value and what is wrong."""


SEED_MAX = 2**32 - 1
"""The largest seed: SB3 seeds numpy's legacy generator, which takes 32 bits."""


def check_seed(seed: int, flag: str = "--seed") -> int:
    """``seed`` if it is in [0, :data:`SEED_MAX`].

    Raises:
        CommandError: naming ``flag`` and the value.
    """
    if not 0 <= seed <= SEED_MAX:
        raise CommandError(f"{flag}: expected an integer in [0, 2**32 - 1], found {seed}")
    return seed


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


def _signal_behind(exc: BaseException) -> BaseException | None:
    """The Ctrl-C or SIGTERM that ``exc`` is, or was raised from: a C extension whose
    initialization a signal interrupts (MuJoCo's, during import) raises ``ImportError`` from
    it, and that must exit as the signal does, not as a crash."""
    while exc is not None:
        if isinstance(exc, (KeyboardInterrupt, Terminated)):
            return exc
        exc = exc.__cause__
    return None


def guarded(
    body: Callable[[], int | None],
    label: Callable[[], str],
    debug: Callable[[], bool] = lambda: False,
    error_exit: Callable[[], int] = lambda: EXIT_USAGE,
) -> int:
    """Run ``body`` under the commands' rules: Ctrl-C and SIGTERM unwind it through its
    ``finally`` blocks (which stop its workers) and exit 130 and 143; an input error prints
    ``<label>: error: ...`` and exits ``error_exit()``; each with one line on stderr."""
    in_main = threading.current_thread() is threading.main_thread()
    previous = signal.signal(signal.SIGTERM, _raise_terminated) if in_main else None
    try:
        return int(body() or 0)
    except BaseException as exc:
        signalled = _signal_behind(exc)
        if isinstance(signalled, KeyboardInterrupt):
            print(f"{label()}: interrupted", file=sys.stderr)
            return EXIT_SIGINT
        if isinstance(signalled, Terminated):
            print(f"{label()}: terminated", file=sys.stderr)
            return EXIT_SIGTERM
        if not isinstance(exc, _input_errors()):
            raise
        if debug():
            traceback.print_exc()
        print(f"{label()}: error: {exc}", file=sys.stderr)
        return error_exit()
    finally:
        if in_main:
            signal.signal(signal.SIGTERM, previous)


def run_script(name: str, main: Callable[[], int | None]) -> int:
    """A script's (a benchmark's) ``main`` under :func:`guarded`, labelled ``name``."""
    return guarded(main, lambda: name)


def main(argv: list[str] | None = None) -> int:
    # SIGTERM is handled before the commands' modules load (seconds): it ends cleanly then too
    parsed: list[argparse.Namespace] = []

    def run() -> int | None:
        parsed.append(build_parser().parse_args(argv))
        return parsed[0].func(parsed[0])

    return guarded(
        run,
        lambda: f"legjump {parsed[0].command if parsed else 'startup'}",
        lambda: bool(parsed) and parsed[0].debug,
        lambda: getattr(parsed[0], "input_error_exit", EXIT_USAGE) if parsed else EXIT_USAGE,
    )


if __name__ == "__main__":
    # `python -m agents.cli`: run the importable module's main, so that the CommandError it
    # catches is the class the commands import (this __main__ copy's would miss theirs)
    from agents.cli import main as _main

    sys.exit(_main())
