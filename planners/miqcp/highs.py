"""HiGHS through its own API (highspy) for the planner's MILP (the polygon torque model).

The program is already in matrix form (:class:`planners.miqcp.builder.ProgramData`, θ only in
right-hand sides), so it goes to HiGHS as it is: the rows in cvxpy's order (equalities, then
inequalities), the binaries first, the same options. cvxpy's HiGHS interface costs two things
this does not: a compile per model copy, and a dual-ray solve after every infeasible MIP, which
most of the search's cut-off rounds are. The other solvers, and the quadratic torque model, go
through cvxpy.
"""

from __future__ import annotations

from collections.abc import Callable
from typing import TYPE_CHECKING

import highspy
import numpy as np
import scipy.sparse as sp

from planners.status import SolveStatus

if TYPE_CHECKING:
    from planners.miqcp.builder import ProgramData

STATUS = {
    "kOptimal": SolveStatus.OPTIMAL,
    "kInfeasible": SolveStatus.INFEASIBLE,
    # the model is bounded (every column has finite bounds), so this is infeasible
    "kUnboundedOrInfeasible": SolveStatus.INFEASIBLE,
    "kTimeLimit": SolveStatus.TIME_LIMIT,
    "kIterationLimit": SolveStatus.TIME_LIMIT,
    "kSolutionLimit": SolveStatus.TIME_LIMIT,
}
"""HiGHS model status → the planner's status; anything else is ``error``."""


class HighsProgram:
    """One model copy's program, ready for HiGHS: a solve sets the row bounds from θ.

    Each solve uses a new ``highspy.Highs``: no solver state passes from one solve to the next,
    only the ``start`` solution the caller hands in (the model's last one).
    """

    def __init__(self, data: ProgramData) -> None:
        a_eq, b_eq, r_eq = data.eq
        a_in, b_in, r_in = data.ineq
        a = sp.vstack([a_eq, a_in]).tocsc()
        self._b = sp.vstack([b_eq, b_in]).tocsr()
        self._r = np.concatenate([r_eq, r_in])
        self._n_eq = a_eq.shape[0]
        n, nb = a.shape[1], data.n_binaries
        lp = highspy.HighsLp()
        lp.num_col_, lp.num_row_ = n, a.shape[0]
        lp.col_cost_ = data.c
        lower = np.concatenate([np.zeros(nb), data.lb])
        upper = np.concatenate([np.ones(nb), data.ub])
        lp.col_lower_, lp.col_upper_ = lower, upper
        lp.a_matrix_.format_ = highspy.MatrixFormat.kColwise
        lp.a_matrix_.start_ = a.indptr
        lp.a_matrix_.index_ = a.indices
        lp.a_matrix_.value_ = a.data
        lp.integrality_ = [highspy.HighsVarType.kInteger] * nb + [
            highspy.HighsVarType.kContinuous
        ] * (n - nb)
        self._lp = lp

    def solve(
        self,
        theta: np.ndarray,
        options: dict,
        start: np.ndarray | None,
        cuts: tuple[sp.csr_matrix, np.ndarray] | None = None,
        fixed: np.ndarray | None = None,
        halt: Callable[[], bool] | None = None,
        cutoff: float | None = None,
    ) -> tuple[str, float | None, np.ndarray | None]:
        """Status, objective and column values (None without a feasible solution) at θ, with
        the extra rows ``cuts`` = (A, u), ``A x <= u``, for this solve only. ``fixed``: a value
        for every binary column, which then is a continuous column fixed there: an LP (no
        ``start``). ``halt``: once it returns True, the MILP stops at its next node (HiGHS's
        interrupt callback, which takes the GIL at every node, so only where it is wanted):
        status ``interrupted``.

        ``cutoff`` (N s): the MILP stops as soon as its dual bound is within ``options``'
        ``mip_rel_gap`` below it, through the same callback: status ``infeasible``, nothing
        below it by more than the gap (a solve that ends before, e.g. in presolve, returns its
        optimum, which may lie above the cutoff). HiGHS's own ``objective_bound`` option
        would not do: HiGHS resets it to infinity for a MIP (and says so in its log)."""
        rhs = self._r + self._b @ theta
        lower = rhs.copy()
        lower[self._n_eq :] = -highspy.kHighsInf
        self._lp.row_lower_ = lower
        self._lp.row_upper_ = rhs
        h = highspy.Highs()
        for name, value in options.items():  # highs_options are checked by the config
            h.setOptionValue(name, value)
        h.passModel(self._lp)
        if fixed is not None:
            nb = len(fixed)
            cols = np.arange(nb, dtype=np.int32)
            h.changeColsBounds(nb, cols, fixed, fixed)
            h.changeColsIntegrality(nb, cols, np.full(nb, highspy.HighsVarType.kContinuous))
            start = None
        if cuts is not None and cuts[0].shape[0]:
            a, upper = cuts
            a = sp.csr_matrix(a)
            h.addRows(
                a.shape[0],
                np.full(a.shape[0], -highspy.kHighsInf),
                upper,
                a.nnz,
                a.indptr.astype(np.int32),
                a.indices.astype(np.int32),
                a.data,
            )
        if start is not None:
            sol = highspy.HighsSolution()
            sol.col_value = start
            sol.value_valid = True
            h.setSolution(sol)
        floor = None if cutoff is None else cutoff - options.get("mip_rel_gap", 0.0) * abs(cutoff)
        bounded: list[bool] = []  # the dual bound reached the cutoff
        raised: list[BaseException] = []  # raised in the callback, re-raised after the solve
        if floor is not None or halt is not None:

            def stop(event) -> None:
                try:
                    if halt is not None and halt():
                        event.interrupt()
                    elif floor is not None and event.data_out.mip_dual_bound >= floor:
                        bounded.append(True)
                        event.interrupt()
                except BaseException as exc:  # HiGHS drops what a callback raises: a Ctrl-C's
                    raised.append(exc)  # or SIGTERM's exception, raised in this thread by the
                    event.interrupt()  # signal handler, would be lost and the command go on

            h.cbMipInterrupt.subscribe(stop)
        h.run()
        if raised:
            raise raised[0]
        if h.getModelStatus().name == "kInterrupt":
            # with the bound at the cutoff less the gap, no solution lies further below it
            return (SolveStatus.INFEASIBLE if bounded else SolveStatus.INTERRUPTED), None, None
        status = STATUS.get(h.getModelStatus().name, SolveStatus.ERROR)
        info = h.getInfo()
        if (
            status in (SolveStatus.INFEASIBLE, SolveStatus.ERROR)
            or info.primal_solution_status != 2
        ):  # 2: feasible
            return status, None, None
        return status, float(info.objective_function_value), np.array(h.getSolution().col_value)
