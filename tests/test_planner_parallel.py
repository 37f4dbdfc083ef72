"""planners.miqcp.parallel: the best objective, batches and halves, the tries beside a batch, and
split proof rounds, on paper-2's 2-jump model (sequences: the intermediate foothold on the flat
ground, the stone, the platform)."""

import threading
import time
from concurrent.futures import ThreadPoolExecutor

import numpy as np
import pytest
import scipy.sparse as sp
from pinned import pinned_config

from leg_env.terrain import load_terrain
from planners import TouchdownState
from planners.miqcp import parallel
from planners.miqcp.parallel import (
    Batch,
    BestObjective,
    UpperHalf,
    run_batch,
    solve_half,
    split_solve,
)
from planners.miqcp.refinement import cut_rows
from planners.miqcp.rounds import run_rounds
from planners.miqcp.search import Search
from planners.miqcp.session import Solution, SolverSession
from planners.miqcp.solvers import SolverFailed

PINNED = pinned_config(edge_margin=0.035)
"""The pinned program at a 3.5 cm edge margin: the paper-2 objectives below are its."""


@pytest.fixture(scope="module")
def paper2(make_planner):
    """paper-2's planner and plan at the 3.5 cm edge margin the tests' objectives are of."""
    planner = make_planner(load_terrain("paper-2"), PINNED)
    return planner, planner.plan()


def _flat_search(planner, stand_height):
    """Fresh sessions (one per worker) at rest, the start's θ, and the three unsolved
    sequences."""
    start = TouchdownState.at_rest(planner.terrain, stand_height)
    mdl = planner.model(2, 0)
    sessions = [SolverSession(mdl, planner.config) for _ in range(2)]
    search = Search(planner.problem, sessions, start, 0.0)
    return start, sessions, search.base, search.open_


def _rounds(planner, start):
    return lambda *args: run_rounds(planner.problem, start, *args)


def test_batch_hands_out_each_half_once():
    """Halves offered by two rounds at once: a free worker claims the oldest, a round takes
    back only its own untaken one, and none is handed out twice."""
    batch = Batch(BestObjective(), prove_at_once=True, split=True)
    rows = (sp.csr_matrix((0, 3)), np.zeros(0))
    first, second = (UpperHalf(np.zeros(3), rows, 7.0) for _ in range(2))
    batch.offer(first)
    batch.offer(second)
    assert batch.take_back(second) and not batch.take_back(second)
    assert batch.claim() is first and batch.claim() is None
    assert not batch.take_back(first)


def test_best_objective_only_falls():
    best = BestObjective()
    assert not best.beats(1e9)
    best.lower(7.2)
    best.lower(7.5)
    assert best.value == 7.2 and best.beats(7.2) and not best.beats(7.1)


def test_free_workers_close_sequences_the_best_objective_beats(paper2, stand_height, monkeypatch):
    """A batch of paper-2's flat-ground sequence alone leaves the second worker free. With a best
    objective below every sequence's first round (flat 7.19, stone 7.32, platform 8.26 N s), the
    flat round stops there without a plan or repair, and the free worker, while the batch runs (held
    here until it is done), closes the other two, leaving them unsolved and its session's warm start
    as it was. With no best objective at first, the flat round's repair finds the optimum's plan,
    and its proof round follows at once when the free worker can try every never-solved sequence
    beside it (one here), not when two are to take turns. A first round above the best objective is
    dominated, one below it is not; a try still running when the batch ends is stopped."""
    planner, plan = paper2
    start, sessions, base, seqs = _flat_search(planner, stand_height)
    sessions[1].last = warm = Solution("optimal", 1.0, np.zeros(sessions[1].model.data.n_columns))
    best = BestObjective()
    best.lower(7.0)
    tried, both_tried = [], threading.Event()
    real = parallel.dominated

    def counted(*args):
        tried.append(real(*args))
        if len(tried) == 2:
            both_tried.set()
        return tried[-1]

    def held(*args):
        assert both_tried.wait(60)
        return run_rounds(planner.problem, start, *args)

    monkeypatch.setattr(parallel, "dominated", counted)
    with ThreadPoolExecutor(2) as pool:
        results, dominated = run_batch(
            planner.problem, pool, sessions, seqs[:1], base, None, best, seqs, held
        )
    (result,) = results
    assert (result.status, result.plan, result.final, result.solves) == ("optimal", None, False, 0)
    assert seqs[0].rounds == 1 and seqs[0].bound == pytest.approx(7.1887, abs=1e-3)
    assert dominated == seqs[1:] and [q.rounds for q in seqs[1:]] == [0, 0]
    assert sessions[1].last is warm
    monkeypatch.undo()
    for others, proved in ((1, True), (2, False)):
        start, sessions, base, seqs = _flat_search(planner, stand_height)
        with ThreadPoolExecutor(2) as pool:
            results, dominated = run_batch(
                planner.problem,
                pool,
                sessions,
                seqs[:1],
                base,
                None,
                BestObjective(),
                seqs[: 1 + others],
                _rounds(planner, start),
            )
        (result,) = results
        assert result.status == "optimal" and result.final == proved
        assert all(q in seqs[1:] for q in dominated)
        assert result.plan.objective == pytest.approx(plan.objective, rel=2e-4)
    stone = seqs[1]
    sessions[1].last = warm
    assert parallel.dominated(planner.problem, sessions[1], base, stone, 7.30)
    assert not parallel.dominated(planner.problem, sessions[1], base, stone, 7.35)
    assert sessions[1].last is warm
    halt = threading.Event()  # set when the batch ends: a try still running stops
    halt.set()
    theta = stone.theta(sessions[1].model, base, True)
    sol = sessions[1].solve(theta, None, cut_rows(sessions[1].model, stone), halt.is_set)
    assert sol.status == "interrupted" and sessions[1].last is warm


def test_proof_round_stops_once_another_plan_beats_the_sequence(paper2, stand_height):
    """paper-2's flat-ground sequence finds its repair's plan (7.192 N s) and goes on to its
    proof round at once. Where another worker's plan reaches the flat sequence's bound
    (7.1887 N s) meanwhile (a best objective that drops to 7.0 when the plan is reported, here), the
    proof stops, whole or in halves: the plan stays an incumbent, not the sequence's optimum,
    and the session keeps it as its last solution (the next round's warm start)."""

    class Beaten(BestObjective):
        def lower(self, objective):
            super().lower(min(objective, 7.0))

    planner, plan = paper2
    for split in (False, True):
        start, sessions, base, seqs = _flat_search(planner, stand_height)
        batch = Batch(Beaten(), prove_at_once=True, split=split)
        result = run_rounds(planner.problem, start, sessions[0], base, seqs[0], None, batch)
        assert result.status == "feasible" and not result.final
        assert result.plan.objective == pytest.approx(plan.objective, rel=2e-4)
        assert sessions[0].last.objective == pytest.approx(result.plan.objective)
        assert seqs[0].bound == pytest.approx(7.1887, abs=1e-3)


def test_split_proof_rounds_do_not_depend_on_where_halves_run(paper2, stand_height, monkeypatch):
    """paper-2's flat-ground sequence up to its repair's plan (not yet proved), then its proof
    round three ways: whole, in two halves both on its own worker, and with the upper half
    taken by a free worker's session. With the plan's objective as the cutoff nothing lies
    below; with a cutoff above it the halves give the same status, objective and solution
    wherever they ran, the whole round's optimum within the MIP gap, and the free worker's
    session keeps its warm start. A half whose solver fails hands the error to its round,
    which raises it."""
    planner, plan = paper2
    start, sessions, base, seqs = _flat_search(planner, stand_height)
    flat, cfg = seqs[0], planner.config
    batch = Batch(BestObjective(), prove_at_once=False, split=False)
    kept = run_rounds(planner.problem, start, sessions[0], base, flat, None, batch)
    assert kept.status == "optimal" and not kept.final
    assert kept.plan.objective == pytest.approx(plan.objective, rel=2e-4)
    here, warm = sessions[0], sessions[0].last
    sessions[1].last = helper_warm = Solution("optimal", 1.0, warm.x.copy())
    theta = flat.theta(here.model, base, True)
    rows = cut_rows(here.model, flat)
    cutoff = kept.plan.objective

    def proof(how, cutoff=cutoff):
        here.last = warm
        if how == "whole":
            return here.solve(theta, cutoff, rows)
        batch = Batch(BestObjective(), prove_at_once=True, split=True)
        if how == "helper":

            def take():
                while (half := batch.claim()) is None:
                    time.sleep(0.001)
                solve_half(sessions[1], half)

            helper = threading.Thread(target=take)
            helper.start()
        result = split_solve(here, theta, cutoff, rows, batch)
        if how == "helper":
            helper.join()
        return result

    # nothing below the kept plan (by more than the gap), proved whole or in halves
    assert proof("whole").status == proof("here").status == "infeasible"
    loose = cutoff * 1.01  # the optimum, found whole or in halves wherever they ran
    whole, alone, helped = proof("whole", loose), proof("here", loose), proof("helper", loose)
    assert alone.status == helped.status == whole.status == "optimal"
    assert alone.objective == helped.objective and np.array_equal(alone.x, helped.x)
    assert alone.objective == pytest.approx(whole.objective, rel=cfg.mip_gap)
    assert sessions[1].last is helper_warm
    # a solver failure in a half reaches its round (no worker waits for it forever)
    failed = SolverFailed("solver HIGHS failed on a model of 3242 rows: test")
    real, calls = type(here).solve, []

    def second_fails(self, *args, **kwargs):
        calls.append(args)
        if len(calls) == 2:
            raise failed
        return real(self, *args, **kwargs)

    monkeypatch.setattr(type(here), "solve", second_fails)
    half = UpperHalf(theta, rows, cutoff)
    calls.append(None)  # this half's solve is the second call
    solve_half(sessions[1], half)
    assert half.done.is_set() and half.error is failed
    assert sessions[1].last is helper_warm
    calls.clear()  # the lower half solves, the upper (here, on this worker) fails
    here.last = warm
    with pytest.raises(SolverFailed, match="test"):
        split_solve(
            here, theta, cutoff, rows, Batch(BestObjective(), prove_at_once=True, split=True)
        )
    assert len(calls) == 2
