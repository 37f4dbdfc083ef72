"""One worker's solver of one built model: the solver's copy of the program, and the last
solution it keeps as the warm start of its next solve.

A :class:`planners.miqcp.model.BuiltModel` never changes; everything a solve changes is here.
Each parallel worker has its own session (a session holds one solution), all of the same model.
"""

from __future__ import annotations

import threading
from collections.abc import Callable
from dataclasses import dataclass

import cvxpy as cp
import numpy as np
import scipy.sparse as sp

from planners.miqcp.config import PlannerConfig
from planners.miqcp.highs import HighsProgram
from planners.miqcp.model import BuiltModel
from planners.miqcp.solvers import (
    CUTOFF_OPTIONS,
    STATUS,
    SolveInterrupted,
    SolverFailed,
    cvxpy_solver,
    failure_message,
    n_rows,
    solver_options,
    solver_pool,
    stdout_to_stderr,
    stopped,
)
from planners.status import SolveStatus

Rows = tuple[sp.csr_matrix, np.ndarray]
"""Extra rows (A, u), ``A x <= u`` over the stacked x, for one solve."""


@dataclass(frozen=True)
class Solution:
    """A solve's status, objective (N s) and column values (None without a feasible
    solution)."""

    status: SolveStatus
    objective: float | None = None
    x: np.ndarray | None = None

    @property
    def found(self) -> bool:
        """Whether the solve returned a solution it calls optimal or feasible."""
        return self.status.found


class SolverSession:
    """The configured solver on ``model``: HiGHS takes the program directly
    (:mod:`planners.miqcp.highs`); the others get cvxpy's compile once, so a re-solve only
    applies the new θ."""

    def __init__(self, model: BuiltModel, cfg: PlannerConfig) -> None:
        self.model = model
        self.config = cfg
        self.last: Solution | None = None
        """The last solution kept: the warm start of the next solve."""
        self.highs: HighsProgram | None = None
        self._problem = None
        if cfg.solver == "HIGHS":
            self.highs = HighsProgram(model.data)
        else:
            self._problem = model.data.problem()
            self._problem[1].value = np.zeros(model.data.n_theta)
            self._problem[0].get_problem_data(cvxpy_solver(cfg.solver), enforce_dpp=True)

    def values(self) -> np.ndarray:
        """The column values of the last solution kept."""
        if self.last is None or self.last.x is None:
            raise RuntimeError("the session has no solution")
        return self.last.x

    def solve(
        self,
        theta: np.ndarray,
        cutoff: float | None = None,
        cuts: Rows | None = None,
        halt: Callable[[], bool] | None = None,
        warm: bool = True,
        keep: bool = True,
    ) -> Solution:
        """Solve at ``theta`` with the config's options and the extra rows ``cuts``.

        ``cutoff`` (where the solver takes one) prunes every node whose bound is not below it:
        when no solution beats it, the status is ``infeasible`` or the solution returned is not
        below it (HiGHS keeps a worse one its heuristics found), so callers compare the
        objective. ``warm``: start from the last solution kept (HiGHS; cvxpy's other solvers
        start from their own last result); HiGHS repairs an infeasible start with a small
        sub-MIP. ``keep``: the result becomes the last solution (not when ``interrupted``, nor
        when the cutoff left nothing below it: the last solution stays the next warm start).
        ``halt`` (HiGHS only): stops the solve once it returns True (``interrupted``).

        Raises :class:`SolverFailed` (with the model size) when a solver fails, and
        :class:`SolveInterrupted` once :func:`solvers.interrupt_solves` was called. A SCIP
        solve of the main thread runs in a thread of its own, so that a signal stops it."""
        if stopped():
            raise SolveInterrupted
        if self.config.solver == "SCIP" and threading.current_thread() is threading.main_thread():
            with solver_pool(1) as pool:
                return pool.submit(self.solve, theta, cutoff, cuts, halt, warm, keep).result()
        opts = solver_options(self.config)
        if self.highs is not None:
            start = self.last.x if warm and self.last is not None else None
            with stdout_to_stderr():
                result = Solution(
                    *self.highs.solve(theta, opts, start, cuts, halt=halt, cutoff=cutoff)
                )
        else:
            if cutoff is not None and self.config.solver in CUTOFF_OPTIONS:
                opts[CUTOFF_OPTIONS[self.config.solver]] = cutoff
            result = self._solve_cvxpy(theta, opts, cuts)
        # a cutoff that left nothing below it keeps the last solution as the next warm start
        cut = cutoff is not None and result.status is SolveStatus.INFEASIBLE
        if keep and result.status is not SolveStatus.INTERRUPTED and not cut:
            self.last = result
        return result

    def solve_lp(self, theta: np.ndarray, cuts: Rows, fixed: np.ndarray) -> Solution:
        """The LP with every binary fixed at ``fixed`` (HiGHS only), cold; nothing kept."""
        if self.highs is None:
            raise RuntimeError("LPs with fixed binaries need HiGHS")
        return Solution(*self.highs.solve(theta, solver_options(self.config), None, cuts, fixed))

    def _solve_cvxpy(self, theta: np.ndarray, opts: dict, cuts: Rows | None) -> Solution:
        problem, param, x_bin, x_cont = self._problem
        param.value = theta
        if cuts is not None and cuts[0].shape[0]:
            x = cp.hstack([x_bin, x_cont])
            problem = cp.Problem(problem.objective, [*problem.constraints, cuts[0] @ x <= cuts[1]])
        name = self.config.solver
        try:
            with stdout_to_stderr():
                problem.solve(solver=cvxpy_solver(name), warm_start=True, **opts)
        except cp.SolverError as exc:
            raise SolverFailed(failure_message(name, n_rows(problem), str(exc))) from exc
        status = STATUS.get(problem.status, SolveStatus.ERROR)
        if problem.status not in cp.settings.SOLUTION_PRESENT:
            return Solution(status)
        x = np.concatenate([np.asarray(x_bin.value).ravel(), np.asarray(x_cont.value).ravel()])
        return Solution(status, float(problem.value), x)
