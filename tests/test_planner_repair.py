"""planners.miqcp.repair: the cheapest cell combinations, and repairs at fixed flight times
(LPs with every binary fixed, then the MILP in the cell binaries)."""

import dataclasses
import itertools

import numpy as np
import pytest
from pinned import pinned_config

from leg_env.terrain import load_terrain
from planners import TouchdownState
from planners.miqcp.refinement import cut_rows
from planners.miqcp.repair import RepairOutcome, cheapest_combinations, meets_rows, repair
from planners.miqcp.rounds import round_plan
from planners.miqcp.search import Search
from planners.miqcp.sequences import Cut
from planners.miqcp.session import SolverSession


def test_cheapest_combinations_equal_the_sorted_product_prefix():
    rng = np.random.default_rng(3)
    for _ in range(50):
        choices = [
            sorted((float(d), int(c)) for d, c in zip(rng.integers(0, 4, n) * 0.5, range(n)))
            for n in rng.integers(1, 4, rng.integers(1, 6))
        ]  # integer-valued distances: many ties, which the order must break as sorted() does
        full = sorted(itertools.product(*choices), key=lambda c: sum(d for d, _ in c))
        for k in (1, 4, 10):
            assert cheapest_combinations(choices, k) == full[:k]


def test_cheapest_combinations_of_forty_lists_visit_few():
    choices = [[(0.0, 0), (0.1 * i, 1), (0.2 * i, 2)] for i in range(1, 41)]  # 3**40 products
    best = cheapest_combinations(choices, 4)
    assert best[0] == tuple((0.0, 0) for _ in range(40))
    assert [sum(d for d, _ in c) for c in best] == pytest.approx([0.0, 0.1, 0.2, 0.2])


def test_repair_lps_give_points_of_the_repair_milp(make_planner):
    """paper-2's flat-ground sequence, round by round: each repair is solved both ways from
    the same state, its LPs (every binary fixed near the last solution) and the MILP in the
    cell binaries. An LP's point is a point of the MILP, so it is never below the MILP's
    optimum, and it is EXACT only where the MILP is; the LPs do repair some rounds."""
    planner = make_planner(load_terrain("paper-2"), pinned_config())
    prob = planner.problem
    milp_prob = dataclasses.replace(
        prob, config=dataclasses.replace(prob.config, repair_lp_tries=0)
    )
    mdl = planner.model(2, 0)
    start = TouchdownState.at_rest(planner.terrain, planner.stand_height)
    session = SolverSession(mdl, prob.config)
    search = Search(prob, [session], start, 0.0)
    sequence, base, seen = search.open_[0], search.base, []
    for _ in range(prob.config.max_rounds):
        sequence.rounds += 1
        sol = session.solve(sequence.theta(mdl, base, True), None, cut_rows(mdl, sequence))
        assert sol.found
        sequence.bound = sol.objective
        if round_plan(prob, session, sequence, start, base) is not None:
            break
        last = session.last
        milp, _ = repair(milp_prob, session, base, sequence, None)
        milp_value = session.last.objective
        session.last = last
        outcome, how = repair(prob, session, base, sequence, None)
        seen.append((milp, milp_value, outcome, how, session.last.objective))
        session.last = last  # the next full round starts from the round's optimum
    else:
        raise AssertionError("the flat sequence did not converge")
    by_lp = [s for s in seen if s[3] == "LP"]
    assert by_lp and any(outcome is RepairOutcome.EXACT for *_, outcome, _, _ in by_lp)
    gap = prob.config.mip_gap
    for milp, milp_value, outcome, _, value in by_lp:
        if milp in (RepairOutcome.EXACT, RepairOutcome.FEASIBLE):
            assert value >= milp_value * (1 - gap)
        if outcome is RepairOutcome.EXACT:
            assert milp is RepairOutcome.EXACT
        if milp is RepairOutcome.NONE:  # nothing below the cutoff
            assert outcome is RepairOutcome.POINT
        if outcome is RepairOutcome.FEASIBLE:  # a plan below the window: the MILP has one too
            assert milp in (RepairOutcome.EXACT, RepairOutcome.FEASIBLE)


def test_a_repair_with_nothing_below_its_cutoff_keeps_the_last_solution(make_planner):
    """An incumbent below the sequence's bound leaves a repair nothing to find: no plan. Either
    NONE, the session's last solution the round's as before, or POINT, a feasible point of the
    next round above the cutoff as its warm start (HiGHS 1.16 reports one from a MILP whose
    cutoff is below its optimum; 1.15 did not)."""
    planner = make_planner(load_terrain("paper-2"), pinned_config())
    prob = dataclasses.replace(
        planner.problem, config=dataclasses.replace(planner.config, repair_lp_tries=0)
    )
    mdl = planner.model(2, 0)
    start = TouchdownState.at_rest(planner.terrain, planner.stand_height)
    session = SolverSession(mdl, prob.config)
    search = Search(prob, [session], start, 0.0)
    sequence = search.open_[0]
    sequence.rounds = 1
    sol = session.solve(sequence.theta(mdl, search.base, True))
    sequence.bound = sol.objective
    assert meets_rows(prob, session, search.base, sequence)  # the rows it was solved with
    assert round_plan(prob, session, sequence, start, search.base) is None  # the check added rows
    outcome, how = repair(prob, session, search.base, sequence, incumbent=0.5 * sol.objective)
    assert how == "MILP" and outcome in (RepairOutcome.NONE, RepairOutcome.POINT)
    if outcome is RepairOutcome.NONE:
        assert session.last is sol and np.array_equal(session.values(), sol.x)
    else:
        assert session.last.objective >= sol.objective - 1e-6  # not below the round's bound
    sequence.cuts.append(Cut(1, "p", np.array([[0.0, 1.0]]), np.array([-1.0])))  # p_z <= -1 m
    assert not meets_rows(prob, session, search.base, sequence)
