"""Where independent jobs run: in this process, in local worker processes, or on Ray.

The commands decide *what* runs — a list of tasks, a function of one task, and a per-worker
set-up (build the env, load the policy) — and :func:`run_jobs` decides only *where*: the
results are yielded in task order whatever the backend, so a run gives the same output on one
process, on ``--jobs N`` local processes (``multiprocessing``, spawn) and on Ray (``--ray``: a
local Ray started on demand; ``--ray ADDRESS`` or ``RAY_ADDRESS``: an existing cluster).

What a worker reads travels with its set-up, not through the driver's file system: the
bundled configs (``configs/``, or ``LEGJUMP_CONFIGS``'s folder) and any agent directory the
jobs load go as bytes (:class:`Files`, through Ray's object store), are written once per
content digest under the worker's temp folder, and ``LEGJUMP_CONFIGS`` points at that copy; so
a worker on another node, or in another working directory, computes the same result. The code
itself goes as Ray ``py_modules`` (:func:`runtime_env`); third-party packages must be installed
on every node (docs/scale.md).

Stops: closing the iterator (or an exception while it waits: Ctrl-C, SIGTERM) terminates the
local workers at once, or cancels this run's outstanding Ray tasks (force: their worker
processes end) and shuts down a Ray that the command started; tasks of other drivers on a
shared cluster are not touched.
"""

from __future__ import annotations

import contextlib
import hashlib
import multiprocessing as mp
import os
import signal
import tempfile
import threading
import uuid
import warnings
from collections.abc import Callable, Iterable, Iterator
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

from tqdm import tqdm

from agents.cli import Terminated
from agents.workers import ignore_sigint
from leg_env.config import config_dir

RAY_INSTALL = 'pip install -e ".[ray]"'
"""How to install the optional Ray extra (named in the error when it is missing)."""

PACKAGES = ("agents", "leg_env", "planners")
"""The project's packages, shipped to Ray workers as ``py_modules``."""

LOCAL_RAY = ""
"""``Backend.ray`` for ``--ray`` without an address: ``RAY_ADDRESS`` if set, else a local Ray
started for the command."""


@dataclass(frozen=True)
class Backend:
    """Where :func:`run_jobs` runs its tasks.

    Attributes:
        jobs: worker processes (local) or tasks running at once (Ray), >= 1; 1 without Ray runs
            in this process.
        ray: None for local processes; :data:`LOCAL_RAY` for ``--ray``; else a Ray address
            (``ray://host:10001`` or ``host:6379``).
    """

    jobs: int = 1
    ray: str | None = None

    def __post_init__(self) -> None:
        if self.jobs < 1:
            raise ValueError(f"jobs must be >= 1, found {self.jobs}")

    @property
    def parallel(self) -> bool:
        """Whether the tasks run outside this process (each worker then takes one core)."""
        return self.ray is not None or self.jobs > 1


def add_ray_argument(parser: Any) -> None:
    """``--ray [ADDRESS]`` on a command's parser (``args.ray``: None, "" or the address)."""
    parser.add_argument(
        "--ray",
        nargs="?",
        const=LOCAL_RAY,
        default=None,
        metavar="ADDRESS",
        help="run the jobs on Ray: a local Ray started on demand, or the cluster at ADDRESS "
        "(or $RAY_ADDRESS); --jobs tasks at once (docs/scale.md)",
    )


def require_ray() -> None:
    """Raise a one-line :class:`agents.cli.CommandError` saying how to install Ray if it is
    missing."""
    try:
        import ray  # noqa: F401
    except ImportError as exc:
        from agents.cli import CommandError

        raise CommandError(f"--ray: Ray is not installed; install it with {RAY_INSTALL}") from exc


# -- what travels with the jobs ---------------------------------------------------------------


@dataclass(frozen=True)
class Files:
    """Files that travel with the jobs, as bytes: (relative path, content) pairs. A worker
    writes them once per content digest under its temp folder (:meth:`materialize`)."""

    files: tuple[tuple[str, bytes], ...]

    @classmethod
    def of(cls, root: str | os.PathLike, names: Iterable[str] | None = None) -> Files:
        """The files ``names`` (relative to ``root``; default every file under it, recursively,
        bytecode caches left out)."""
        root = Path(root)
        if names is None:
            names = sorted(
                p.relative_to(root).as_posix()
                for p in root.rglob("*")
                if p.is_file() and "__pycache__" not in p.parts
            )
        return cls(tuple((n, (root / n).read_bytes()) for n in names))

    @property
    def digest(self) -> str:
        """SHA-256 (hex) over the names and contents."""
        h = hashlib.sha256()
        for name, data in self.files:
            h.update(name.encode() + b"\0" + len(data).to_bytes(8, "little") + data)
        return h.hexdigest()

    def materialize(self) -> Path:
        """The folder holding the files on this machine, written (into a fresh folder, renamed
        into place) if it is not there yet."""
        target = Path(tempfile.gettempdir()) / "legjump-files" / self.digest[:24]
        if target.is_dir():
            return target
        target.parent.mkdir(parents=True, exist_ok=True)
        staging = Path(tempfile.mkdtemp(dir=target.parent))
        for name, data in self.files:
            (staging / name).parent.mkdir(parents=True, exist_ok=True)
            (staging / name).write_bytes(data)
        try:
            staging.rename(target)
        except OSError:  # another worker of this machine got there first
            import shutil

            shutil.rmtree(staging, ignore_errors=True)
        return target


@dataclass(frozen=True)
class ShippedAgent:
    """An agent directory (``legjump train`` / ``imitate`` output) travelling with the jobs:
    the files loading its model needs, and the model file to load (``model.zip``,
    ``best_model.zip`` or a checkpoint)."""

    files: Files
    model_file: str

    def spec(self) -> str:
        """The policy spec of the copy on this machine (for :func:`agents.policies.make_policy`)."""
        return str(self.files.materialize() / self.model_file)


def ship_agent(spec: str) -> str | ShippedAgent:
    """``spec`` as it travels: an agent directory (or a model file in one) becomes a
    :class:`ShippedAgent` holding ``config.yaml``, the model and its observation statistics;
    ``ALGO:PATH.zip`` becomes absolute (a path docs/scale.md requires to be shared); any other
    spec (planner, random) stays as it is."""
    from agents.agent_dir import CONFIG_FILE, normalizer_file, read_agent_dir
    from agents.policies import SB3_ALGOS, _is_agent_dir

    if not _is_agent_dir(spec):
        kind, sep, path = spec.partition(":")
        if sep and kind.lower() in SB3_ALGOS:  # a pickled checkpoint: on a shared path
            return f"{kind}:{Path(path).resolve()}"
        return spec
    agent = read_agent_dir(spec, trust_pickle=True)
    names = [CONFIG_FILE, agent.model_file]
    if agent.normalize and (agent.path / normalizer_file(agent.model_file)).is_file():
        names.append(normalizer_file(agent.model_file))
    return ShippedAgent(Files.of(agent.path, names), agent.model_file)


def landed(spec: str | ShippedAgent) -> str:
    """In a worker: the policy spec to load (a shipped agent's local copy, else ``spec``)."""
    return spec.spec() if isinstance(spec, ShippedAgent) else spec


@dataclass(frozen=True)
class Setup:
    """A worker's set-up: ``init(*args)`` run once per worker before its first task, with
    ``LEGJUMP_CONFIGS`` pointing at the driver's configs (``configs``). ``key`` tells set-ups
    apart in a Ray worker process that serves several runs."""

    init: Callable[..., None] | None
    args: tuple[Any, ...] = ()
    configs: Files = field(default_factory=lambda: Files.of(config_dir()))
    key: str = field(default_factory=lambda: uuid.uuid4().hex)


_SETUP_DONE: dict[str, str | None] = {"key": None}


def prepare(setup: Setup) -> None:
    """In a worker: the driver's configs in place and ``setup.init`` run, once per set-up."""
    if _SETUP_DONE["key"] == setup.key:
        return
    from agents.agent_dir import EnvVersionWarning

    os.environ["LEGJUMP_CONFIGS"] = str(setup.configs.materialize())
    # the driver read every shipped agent and warned of another env version; once is enough
    warnings.simplefilter("ignore", EnvVersionWarning)
    if setup.init is not None:
        setup.init(*setup.args)
    _SETUP_DONE["key"] = setup.key


def _pool_init(setup: Setup) -> None:
    """A local pool worker leaves Ctrl-C to the main process, which stops the pool."""
    ignore_sigint()
    prepare(setup)


def _ray_call(setup: Setup, fn: Callable[[Any], Any], task: Any) -> Any:
    prepare(setup)
    return fn(task)


# -- running ----------------------------------------------------------------------------------


def runtime_env() -> dict[str, Any]:
    """The Ray runtime environment of the project's workers: its packages as ``py_modules``
    (the driver's code, wherever the worker runs), bytecode caches left out."""
    import importlib

    modules = [str(Path(importlib.import_module(p).__file__).parent) for p in PACKAGES]
    return {"py_modules": modules, "excludes": ["__pycache__", "*.pyc"]}


@contextlib.contextmanager
def ray_session(address: str) -> Iterator[bool]:
    """Ray connected for the block: the session already there (a test's, a sweep's), else
    ``ray.init`` at ``address`` (:data:`LOCAL_RAY`: ``RAY_ADDRESS`` or a new local Ray),
    disconnected at the end, which shuts down a Ray it started. Yields whether it connected."""
    import ray

    if ray.is_initialized():
        yield False
        return
    # Ray's core installs a C handler that ends the process on SIGTERM: the command's own
    # handlers (agents.cli.guarded) are put back, so a stop unwinds through the finally blocks
    in_main = threading.current_thread() is threading.main_thread()
    handlers = {s: signal.getsignal(s) for s in (signal.SIGINT, signal.SIGTERM)} if in_main else {}
    ray.init(
        address=address or None,
        runtime_env=runtime_env(),
        include_dashboard=False,
        log_to_driver=False,
        configure_logging=False,
    )
    for sig, handler in handlers.items():
        signal.signal(sig, handler)
    try:
        yield True
    finally:
        ray.shutdown()


def run_jobs(
    fn: Callable[[Any], Any],
    tasks: list[Any],
    setup: Setup,
    backend: Backend = Backend(),
    progress: bool = False,
    desc: str = "jobs",
    unit: str = "ep",
) -> Iterator[Any]:
    """``fn(task)`` for each of ``tasks``, yielded in task order as they finish, each worker
    set up by ``setup`` first (``fn`` and ``setup.init``: module-level functions, so a worker
    imports them).

    Closing the iterator, or an exception while it waits (Ctrl-C, SIGTERM), stops what is
    still running: local workers are terminated, Ray tasks cancelled (module docstring).
    """
    with tqdm(total=len(tasks), desc=desc, disable=not progress, unit=unit) as bar:
        if backend.ray is not None:
            results = _ray_results(fn, tasks, setup, backend)
        elif backend.jobs > 1:
            results = _pool_results(fn, tasks, setup, backend.jobs)
        else:
            results = _here(fn, tasks, setup)
        with contextlib.closing(results):
            for result in results:
                yield result
                bar.update()


def _here(fn: Callable[[Any], Any], tasks: list[Any], setup: Setup) -> Iterator[Any]:
    if setup.init is not None:
        setup.init(*setup.args)
    for task in tasks:
        yield fn(task)


def _pool_results(
    fn: Callable[[Any], Any], tasks: list[Any], setup: Setup, jobs: int
) -> Iterator[Any]:
    pool = mp.get_context("spawn").Pool(jobs, _pool_init, (setup,))
    try:
        yield from pool.imap(fn, tasks)
        pool.close()
    finally:
        pool.terminate()
        pool.join()


@contextlib.contextmanager
def _signals_through_ray() -> Iterator[None]:
    """Re-raise a signal's exception (``Terminated``, ``KeyboardInterrupt``) that a Ray call
    turned into a ``SystemError`` (Ray's Cython wait runs the Python signal handler, and an
    exception the handler raises comes back as "returned a result with an exception set")."""
    try:
        yield
    except SystemError as exc:
        cause = exc.__cause__ or exc.__context__
        if isinstance(cause, (KeyboardInterrupt, Terminated)):
            raise cause from None
        raise


def _ray_results(
    fn: Callable[[Any], Any], tasks: list[Any], setup: Setup, backend: Backend
) -> Iterator[Any]:
    """At most ``backend.jobs`` tasks in flight (one CPU each); results kept until their turn."""
    import ray

    with ray_session(backend.ray) as connected:
        call = ray.remote(num_cpus=1, max_retries=0)(_ray_call)
        setup_ref = ray.put(setup)
        fn_ref = ray.put(fn)
        running: dict[Any, int] = {}
        done: dict[int, Any] = {}
        submitted = 0
        try:
            for turn in range(len(tasks)):
                while turn not in done:
                    while submitted < len(tasks) and len(running) < backend.jobs:
                        running[call.remote(setup_ref, fn_ref, tasks[submitted])] = submitted
                        submitted += 1
                    with _signals_through_ray():
                        ready, _ = ray.wait(list(running), num_returns=1)
                        done[running.pop(ready[0])] = ray.get(ready[0])
                yield done.pop(turn)
        finally:
            # a Ray this run connected to ends its tasks when it disconnects (the driver owns
            # them); force-cancelling them first can race their completion and abort Ray's
            # core worker ("Tried to complete task that was not pending"), so only a session
            # that outlives this run (a test's, a sweep's) has this run's tasks cancelled
            if not connected:
                for ref in running:
                    ray.cancel(ref, force=True)
