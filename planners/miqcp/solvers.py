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
from collections.abc import Callable, Iterator
from concurrent.futures import ThreadPoolExecutor

import cvxpy as cp
import numpy as np
import scipy.sparse as sp
from cvxpy.reductions.solvers.conic_solvers.scip_conif import SCIP as CvxpyScip

from planners.miqcp.builder import BuiltModel
from planners.miqcp.config import PlannerConfig
from planners.miqcp.highs import HighsProgram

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


CUTOFF_OPTIONS = {"HIGHS": "objective_bound", "GUROBI": "Cutoff"}
"""Solver options that prune every node whose bound is not below a given objective."""


_STATUS = {
    cp.OPTIMAL: "optimal",
    cp.OPTIMAL_INACCURATE: "feasible",
    cp.INFEASIBLE: "infeasible",
    cp.INFEASIBLE_INACCURATE: "infeasible",
    cp.USER_LIMIT: "time_limit",
}
"""cvxpy status → the planner's status; anything else is ``error``."""


def prepare(mdl: BuiltModel, cfg: PlannerConfig) -> None:
    """Ready a built model for the configured solver, once: HiGHS takes the program directly
    (:mod:`planners.miqcp.highs`); the others get cvxpy's compile, so a re-solve only applies
    the new θ."""
    mdl.theta.value = np.zeros(mdl.theta.shape)
    if cfg.solver == "HIGHS":
        mdl.highs = HighsProgram(mdl.data)
    else:
        mdl.problem.get_problem_data(cvxpy_solver(cfg.solver), enforce_dpp=True)


def solve(
    mdl: BuiltModel,
    cfg: PlannerConfig,
    cutoff: float | None = None,
    cuts: tuple[sp.csr_matrix, np.ndarray] | None = None,
    halt: Callable[[], bool] | None = None,
) -> str:
    """Solve at the model's θ with the config's options and the extra rows ``cuts`` = (A, u),
    ``A x <= u`` over the stacked x (this solve only; cvxpy's solvers compile the problem
    again when there are any); returns ``optimal``, ``feasible``
    (inaccurate), ``infeasible``, ``time_limit`` or ``error`` and leaves the objective (N s)
    and column values in ``mdl.objective`` and ``mdl.solution`` (None without a solution).
    Raises :class:`SolverFailed` (with the model size) when a solver fails.

    ``cutoff`` (where the solver takes one) prunes every node whose bound is not below it:
    when no solution beats it, the status is ``infeasible`` or the solution returned is not
    below it (HiGHS keeps a worse one its heuristics found), so callers compare the objective.
    Warm-started from ``mdl.solution`` (HiGHS; cvxpy's other solvers from their last result):
    HiGHS repairs an infeasible start with a small sub-MIP, which pays on the search's rounds.

    ``halt`` (HiGHS only): stops the solve once it returns True (status ``interrupted``).

    Raises :class:`SolveInterrupted` once :func:`interrupt_solves` was called. A SCIP solve
    of the main thread runs in a thread of its own, so that a signal stops it at once.
    """
    if _STOP.is_set():
        raise SolveInterrupted
    if cfg.solver == "SCIP" and threading.current_thread() is threading.main_thread():
        with solver_pool(1) as pool:
            return pool.submit(solve, mdl, cfg, cutoff, cuts, halt).result()
    opts = solver_options(cfg)
    if cutoff is not None and cfg.solver in CUTOFF_OPTIONS:
        opts[CUTOFF_OPTIONS[cfg.solver]] = cutoff
    problem = mdl.problem
    if cuts is not None and cuts[0].shape[0] and mdl.highs is None:
        x = cp.hstack([mdl.x_bin, mdl.x_cont])
        problem = cp.Problem(problem.objective, [*problem.constraints, cuts[0] @ x <= cuts[1]])
    try:
        with stdout_to_stderr():
            if mdl.highs is not None:
                status, mdl.objective, mdl.solution = mdl.highs.solve(
                    mdl.theta.value, opts, mdl.solution, cuts, halt=halt
                )
                return status
            problem.solve(solver=cvxpy_solver(cfg.solver), warm_start=True, **opts)
    except cp.SolverError as exc:
        raise SolverFailed(failure_message(cfg.solver, n_rows(problem), str(exc))) from exc
    if problem.status in cp.settings.SOLUTION_PRESENT:
        mdl.objective = float(problem.value)
        mdl.solution = np.concatenate(
            [np.asarray(mdl.x_bin.value).ravel(), np.asarray(mdl.x_cont.value).ravel()]
        )
    else:
        mdl.objective = mdl.solution = None
    return _STATUS.get(problem.status, "error")
