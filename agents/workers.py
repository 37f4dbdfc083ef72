"""Worker processes of the commands (``evaluate``'s pool, ``train``'s ``SubprocVecEnv``): they
leave Ctrl-C to the main process, and the main process stops them at once when it is
interrupted.

A terminal sends Ctrl-C's SIGINT to the whole process group. A worker that took it would die
mid-message, and the main process would see a broken pipe (``EOFError``) instead of its own
``KeyboardInterrupt``; so workers ignore SIGINT and the main process, unwinding, terminates
them. It does not ask them to exit: a worker may be mid-step, with a reply the main process
never read, and a polite ``close`` would wait on the pipe forever.
"""

from __future__ import annotations

import signal
from collections.abc import Callable
from typing import Any


def ignore_sigint() -> None:
    """In a worker process: leave Ctrl-C to the main process, which stops the worker."""
    signal.signal(signal.SIGINT, signal.SIG_IGN)


def in_worker(make: Callable[[], Any]) -> Callable[[], Any]:
    """``make`` (an env factory that runs in a worker process) after :func:`ignore_sigint`."""

    def init() -> Any:
        ignore_sigint()
        return make()

    return init


def terminate_vec_env(venv: Any) -> None:
    """Stop the worker processes of an SB3 vec env (under any wrappers) at once, without the
    ``close`` handshake, and mark it closed; a vec env without processes is left as it is."""
    base = venv.unwrapped
    processes = getattr(base, "processes", None)
    if processes is None or base.closed:
        return
    for process in processes:
        process.terminate()
    for process in processes:
        process.join()
    for remote in base.remotes:
        remote.close()
    base.closed = True
