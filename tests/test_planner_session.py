"""planners.miqcp.session (and the HiGHS program under it): a solve at a θ, cutoffs, warm
starts kept or not, and the solver errors."""

import dataclasses

import cvxpy as cp
import highspy
import numpy as np
import pytest
import scipy.sparse as sp

from leg_env.terrain import load_terrain
from planners import TouchdownState
from planners.miqcp.sequences import start_levels
from planners.miqcp.session import SolverSession
from planners.miqcp.solvers import SIZE_LIMITS, SolverFailed, n_rows, solver_options


@pytest.fixture(scope="module")
def paper1(make_planner, stand_height):
    """paper-1's 2-jump model and θ at rest with the exact cells at the paper's samples,
    κ = 1 and every foothold segment allowed."""
    planner = make_planner(load_terrain("paper-1"))
    mdl = planner.model(2, 0)
    s = TouchdownState.at_rest(planner.terrain, stand_height)
    base = mdl.layout.at_start(s.com, s.com_vel, s.foothold, s.segment)
    hull, exact = start_levels(mdl, planner.config.refinement(2), relaxed=False)
    n = len(mdl.points)
    theta = mdl.layout.for_round(base, hull, exact, np.ones(n), np.zeros(n), (0,))
    theta[mdl.layout.slice("segment_off")] = 0.0
    return planner, mdl, theta


def test_highs_api_solves_the_program_cvxpy_states(paper1):
    """The program handed to HiGHS directly is the cvxpy problem: same optimum and a solution
    that meets every row; an infeasible θ gives no solution, and nothing is kept when asked."""
    planner, mdl, theta = paper1
    session = SolverSession(mdl, planner.config)
    sol = session.solve(theta)
    assert sol.status == "optimal" and session.last is sol
    problem, param, _, _ = mdl.data.problem()
    param.value = theta
    problem.solve(solver="HIGHS", **solver_options(planner.config))
    assert sol.objective == pytest.approx(problem.value, rel=2e-4)
    (a_in, b_in, r_in), (a_eq, b_eq, r_eq) = mdl.data.ineq, mdl.data.eq
    x = sol.x
    assert np.all(a_in @ x <= r_in + b_in @ theta + 1e-5)
    assert np.allclose(a_eq @ x, r_eq + b_eq @ theta, atol=1e-5)
    assert mdl.data.c @ x == pytest.approx(sol.objective)
    # ProgramData.satisfies (the planner's test whether new rows cut a solution off) agrees
    none = (sp.csr_matrix((0, len(x))), np.zeros(0))
    assert mdl.data.satisfies(x, theta, none, 1e-5)
    row = sp.csr_matrix(mdl.data.c)  # c x <= 0.99 c x*: an extra row cutting x off
    assert not mdl.data.satisfies(x, theta, (row, np.array([0.99 * sol.objective])), 1e-5)
    closed = theta.copy()
    closed[mdl.layout.slice("flight_off")] = 1.0  # no flight time allowed
    assert not mdl.data.satisfies(x, closed, none, 1e-5)
    off = session.solve(closed, keep=False)
    assert off.status == "infeasible" and off.x is None and session.last is sol
    assert session.solve(closed).x is None and session.last.status == "infeasible"


def test_cutoff_keeps_the_optimum_and_cell_shrink_holds(paper1):
    """A cutoff above the optimum keeps it (the search prunes with the incumbent's objective);
    θ's shrink keeps the sample that far inside its cell."""
    planner, mdl, theta = paper1
    session = SolverSession(mdl, planner.config)
    best = session.solve(theta).objective
    again = session.solve(theta, cutoff=best * 1.001)
    assert again.status == "optimal" and again.objective == pytest.approx(best, rel=2e-4)
    shrunk = theta.copy()
    shrunk[mdl.layout.slice("shrink").stop - 1] = 0.01  # the final touchdown: exact cells
    sol = session.solve(shrunk)
    assert sol.status == "optimal"
    p = sol.x[mdl.cols["p"]][-1]
    depth = max(-np.max(c.a @ p - c.b) for c in planner.slope_groups[0].workspace.cells)
    assert depth >= 0.01 - 1e-6
    assert sol.objective >= best * (1 - 2e-4)


def test_lps_fix_every_binary(paper1):
    """``solve_lp`` fixes the binaries at the given values: the LP at the MILP's binaries has
    the MILP's optimum, and one at another flight time is dearer or infeasible."""
    planner, mdl, theta = paper1
    session = SolverSession(mdl, planner.config)
    milp = session.solve(theta)
    fixed = np.round(milp.x[: mdl.data.n_binaries])
    lp = session.solve_lp(theta, (sp.csr_matrix((0, mdl.data.n_columns)), np.zeros(0)), fixed)
    assert lp.status == "optimal" and lp.objective == pytest.approx(milp.objective, rel=1e-6)
    assert session.last is milp
    lam = mdl.cols["lambda"][0]
    moved = fixed.copy()
    k = int(np.argmax(fixed[lam]))
    moved[lam] = 0.0
    moved[lam[k - 3]] = 1.0
    other = session.solve_lp(theta, (sp.csr_matrix((0, mdl.data.n_columns)), np.zeros(0)), moved)
    assert other.status == "infeasible" or other.objective > milp.objective


def test_a_cutoff_below_the_optimum_stops_the_milp_with_nothing_below(paper1, monkeypatch):
    """A cutoff under the optimum ends the MILP once its dual bound reaches it (HiGHS's
    interrupt callback: HiGHS itself ignores ``objective_bound`` for a MIP): ``infeasible``,
    in fewer simplex iterations than the solve to the optimum. The session keeps the optimum
    as its warm start."""
    planner, mdl, theta = paper1
    session = SolverSession(mdl, planner.config)
    iterations = []
    run = highspy.Highs.run

    def counted(h):
        status = run(h)
        iterations.append(h.getInfo().simplex_iteration_count)
        return status

    monkeypatch.setattr(highspy.Highs, "run", counted)
    best = session.solve(theta, warm=False).objective
    cut = session.solve(theta, cutoff=best * 0.97, warm=False)
    assert cut.status == "infeasible" and cut.x is None and session.last.objective == best
    assert iterations[1] < iterations[0]


def test_an_exception_raised_in_the_node_callback_ends_the_solve(paper1):
    """A Ctrl-C's or SIGTERM's handler that runs while HiGHS calls back into Python raises
    there, and HiGHS drops what its callback raises and solves on (the command would then run
    on for minutes): the solve interrupts HiGHS and raises it once HiGHS returns."""
    planner, mdl, theta = paper1
    session = SolverSession(mdl, planner.config)
    calls = []

    def signalled() -> bool:
        calls.append(1)
        raise KeyboardInterrupt

    with pytest.raises(KeyboardInterrupt):
        session.solve(theta, halt=signalled, warm=False)
    assert len(calls) == 1  # interrupted at the first callback, not solved on
    assert session.solve(theta, warm=False).status == "optimal"  # the session goes on


def test_solver_over_a_free_licence_limit_is_named(make_planner, monkeypatch):
    """A cvxpy solver failing on a model over its free licence's row limit (Gurobi's pip
    licence: 2000 rows) says so with the model's size; under the limit it says the size and
    the solver's reason. (The solver is simulated: gurobipy is not a dependency.)"""
    planner = make_planner(load_terrain("paper-2"))
    mdl = planner.model(2, 0)

    def fail(self, *args, **kwargs):
        raise cp.SolverError("Solver 'GUROBI' failed.")

    monkeypatch.setattr(cp.Problem, "get_problem_data", lambda self, *a, **k: None)
    monkeypatch.setattr(cp.Problem, "solve", fail)
    theta = np.zeros(mdl.data.n_theta)
    rows = n_rows(mdl.data.problem()[0])
    assert rows > SIZE_LIMITS["GUROBI"]
    session = SolverSession(mdl, dataclasses.replace(planner.config, solver="GUROBI"))
    limit = f"the model has {rows} rows, over the 2000-row limit of GUROBI's free"
    with pytest.raises(SolverFailed, match=limit + r".*use HIGHS or SCIP"):
        session.solve(theta)
    session = SolverSession(mdl, dataclasses.replace(planner.config, solver="MOSEK"))
    with pytest.raises(SolverFailed, match=f"MOSEK failed on a model of {rows} rows: Solver"):
        session.solve(theta)
