"""Solver selection and options: HiGHS and SCIP (open source), Gurobi, CPLEX, MOSEK if installed.

The size-limited pip licences of Gurobi (2000 rows) and CPLEX Community Edition (1000 rows) do
not fit most of these models; when such a solver fails on a model over its limit, the error
(:class:`SolverFailed`) says so with the model size instead of cvxpy's generic "solver failed".
Whether a licence is the size-limited one shows only when the solver runs, so a model over the
limit is still handed to it (a full licence solves it).
"""

from __future__ import annotations

import contextlib
import os
import sys
import threading
from collections.abc import Iterator
from concurrent.futures import ThreadPoolExecutor

import cvxpy as cp
from cvxpy.reductions.solvers.conic_solvers.scip_conif import SCIP as CvxpyScip

from planners.miqcp.config import PlannerConfig
from planners.status import SolveStatus

PACKAGES = {
    "HIGHS": "highspy",
    "SCIP": "pyscipopt",
    "GUROBI": "gurobipy",
    "CPLEX": "cplex",
    "MOSEK": "mosek",
}
SIZE_LIMITS = {"GUROBI": 2000, "CPLEX": 1000}
"""Rows allowed by the free pip licences."""


class SolverUnavailable(RuntimeError):
    """The configured solver is not installed (the message names the package)."""


class SolverFailed(RuntimeError):
    """The configured solver failed on a model (the message says which, and, for a model over
    a free licence's row limit, its size and the solvers to use instead)."""


class SolveInterrupted(BaseException):
    """A solve stopped because the main thread was interrupted (Ctrl-C, SIGTERM). A
    BaseException, like KeyboardInterrupt, so that no ``except Exception`` takes it for a
    solver failure."""


_STOP = threading.Event()
_SCIP_SOLVING: set = set()  # pyscipopt models in SCIPsolve now
_SCIP_LOCK = threading.Lock()


def stopped() -> bool:
    """Whether :func:`interrupt_solves` was called (and its pool has not ended yet)."""
    return _STOP.is_set()


def interrupt_solves() -> None:
    """Stop every solve in flight (SCIP through its own interrupt, ``SCIPinterruptSolve``) and
    refuse new ones until :func:`solver_pool` has ended."""
    _STOP.set()
    with _SCIP_LOCK:
        for model in _SCIP_SOLVING:
            model.interruptSolve()


@contextlib.contextmanager
def solver_pool(workers: int) -> Iterator[ThreadPoolExecutor]:
    """Threads for solves. An exception in the thread that opened it (KeyboardInterrupt,
    SIGTERM's exception, an error) stops the solves in flight before the pool waits for its
    threads, so interrupting a plan takes about one HiGHS node or SCIP check, not the rest of
    the search."""
    pool = ThreadPoolExecutor(workers)
    try:
        yield pool
    except BaseException:
        interrupt_solves()
        raise
    finally:
        pool.shutdown(wait=True)
        _STOP.clear()


class _NoGil:
    """A pyscipopt model whose ``optimize`` releases the GIL (``optimizeNogil``)."""

    def __init__(self, model) -> None:
        self._model = model

    def optimize(self) -> None:
        self._model.optimizeNogil()

    def __getattr__(self, name: str):
        return getattr(self._model, name)


class InterruptibleScip(CvxpyScip):
    """cvxpy's SCIP interface, solving without the GIL (the main thread keeps handling
    signals, and two workers solve at once) and stoppable by :func:`interrupt_solves`. SCIP's
    own Ctrl-C handler is off: it would take the signal from Python, and two solves installing
    and restoring it from two threads can leave it installed."""

    def name(self) -> str:
        return "LEGJUMP_SCIP"

    def _solve(self, model, variables, constraints, data, dims):
        model.setParam("misc/catchctrlc", False)
        with _SCIP_LOCK:
            if _STOP.is_set():
                raise SolveInterrupted
            _SCIP_SOLVING.add(model)
        try:
            solution = super()._solve(_NoGil(model), variables, constraints, data, dims)
        finally:
            with _SCIP_LOCK:
                _SCIP_SOLVING.discard(model)
        if model.getStatus() == "userinterrupt":
            raise SolveInterrupted
        return solution


_SCIP = InterruptibleScip()


def cvxpy_solver(name: str) -> str | CvxpyScip:
    """What cvxpy's ``solve`` and ``get_problem_data`` take for solver ``name``."""
    return _SCIP if name == "SCIP" else name


def failure_message(solver: str, rows: int, reason: str) -> str:
    """What :class:`SolverFailed` says for ``solver`` failing with ``reason`` on a model of
    ``rows`` rows."""
    limit = SIZE_LIMITS.get(solver)
    if limit is not None and rows > limit:
        return (
            f"solver {solver}: the model has {rows} rows, over the {limit}-row limit of "
            f"{solver}'s free (size-limited) licence; use HIGHS or SCIP, or a full licence "
            f"({solver} said: {reason})"
        )
    return f"solver {solver} failed on a model of {rows} rows: {reason}"


def check_solver(name: str) -> None:
    if name not in cp.installed_solvers():
        raise SolverUnavailable(
            f"solver {name} is not installed: pip install {PACKAGES.get(name, name.lower())} "
            f"(installed: {', '.join(cp.installed_solvers())})"
        )


def check_highs_options(cfg: PlannerConfig) -> None:
    """Raise ValueError naming the first of ``highs_options`` that HiGHS rejects (an unknown
    name or a value of the wrong type or range)."""
    import highspy

    with stdout_to_stderr():  # HiGHS prints its banner on stdout with its first instance
        h = highspy.Highs()
    h.setOptionValue("output_flag", False)
    for name, value in cfg.highs_options.items():
        if h.setOptionValue(name, value) == highspy.HighsStatus.kError:
            raise ValueError(f"highs_options: HiGHS rejects {name} = {value!r}")


def solver_options(cfg: PlannerConfig) -> dict:
    """cvxpy ``solve`` keyword arguments for the configured solver."""
    gap, tl = cfg.mip_gap, cfg.time_limit_s
    name = cfg.solver
    if name == "HIGHS":
        return {"mip_rel_gap": gap, "time_limit": tl, **cfg.highs_options}
    if name == "SCIP":
        return {"scip_params": {"limits/gap": gap, "limits/time": tl}}
    if name == "GUROBI":
        return {"MIPGap": gap, "TimeLimit": tl}
    if name == "CPLEX":
        return {"cplex_params": {"mip.tolerances.mipgap": gap, "timelimit": tl}}
    return {"mosek_params": {"MSK_DPAR_MIO_TOL_REL_GAP": gap, "MSK_DPAR_OPTIMIZER_MAX_TIME": tl}}


def n_rows(problem: cp.Problem) -> int:
    m = problem.size_metrics
    return int(m.num_scalar_eq_constr + m.num_scalar_leq_constr)


_REDIRECT = {"lock": threading.Lock(), "depth": 0, "saved": -1}


@contextlib.contextmanager
def stdout_to_stderr():
    """C-level solver banners (HiGHS prints one with its first instance) go to stderr, so planner
    users' stdout (``legjump plan --json``) stays clean: file descriptor 1, which C code
    writes to whatever Python's ``sys.stdout`` is. Nestable and thread-safe: the outermost
    entry redirects it, the last exit restores it."""
    with _REDIRECT["lock"]:
        if _REDIRECT["depth"] == 0:
            _flush()
            _REDIRECT["saved"] = os.dup(1)
            os.dup2(2, 1)
        _REDIRECT["depth"] += 1
    try:
        yield
    finally:
        with _REDIRECT["lock"]:
            _REDIRECT["depth"] -= 1
            if _REDIRECT["depth"] == 0:
                _flush()
                os.dup2(_REDIRECT["saved"], 1)
                os.close(_REDIRECT["saved"])


def _flush() -> None:
    with contextlib.suppress(AttributeError, OSError, ValueError):
        sys.stdout.flush()


CUTOFF_OPTIONS = {"GUROBI": "Cutoff"}
"""Solver options, through cvxpy, that prune every node whose bound is not below a given
objective (HiGHS takes its cutoff in :meth:`planners.miqcp.highs.HighsProgram.solve`)."""


STATUS = {
    cp.OPTIMAL: SolveStatus.OPTIMAL,
    cp.OPTIMAL_INACCURATE: SolveStatus.FEASIBLE,
    cp.INFEASIBLE: SolveStatus.INFEASIBLE,
    cp.INFEASIBLE_INACCURATE: SolveStatus.INFEASIBLE,
    cp.USER_LIMIT: SolveStatus.TIME_LIMIT,
}
"""cvxpy status → the planner's status; anything else is ``error``."""
