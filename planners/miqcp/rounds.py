"""One sequence's rounds on one worker: solve, check and refine, repair, and the proof of a
repair's plan, until the sequence has its optimum, is beaten, or needs another batch.

A round's optimum bounds the sequence's final optimum from below (rounds only add rows). Where
a round's checks add rows, the next round is first solved as a repair (:mod:`.repair`); a
repair's plan above the bound becomes the incumbent early, and the full round follows at once
with it as the cutoff ("nothing below" then proves it the sequence's optimum).
"""

from __future__ import annotations

import functools
import time
from dataclasses import dataclass

import numpy as np

from planners.miqcp.extract import extract
from planners.miqcp.parallel import Batch, BestObjective, split_solve
from planners.miqcp.problem import PlanningProblem, log
from planners.miqcp.refinement import check_samples, cut_rows, refine
from planners.miqcp.repair import RepairOutcome, meets_rows, repair
from planners.miqcp.sequences import FootholdSequence
from planners.miqcp.session import SolverSession
from planners.plan import Plan, TouchdownState
from planners.status import SolveStatus


@dataclass(frozen=True)
class RoundResult:
    """What a worker's rounds of one sequence ended with.

    Attributes:
        status: the last round's solver status (``feasible`` when a proof was stopped).
        plan: the best plan of the call (None when no round was below the cutoff).
        final: whether ``plan`` is the sequence's optimum (else an incumbent, the sequence
            stays open).
        solves: solver calls after the first.
        repairs: how many of them were repairs.
    """

    status: SolveStatus
    plan: Plan | None
    final: bool
    solves: int
    repairs: int


@dataclass(frozen=True)
class Advance:
    """After a solved round: its plan (None: a full round is needed), whether it is the
    sequence's optimum, the repair solves, and whether the session holds a feasible point of
    the next full round (a failed repair's) to start it from."""

    plan: Plan | None
    final: bool
    solves: int
    warm: bool


def round_plan(
    prob: PlanningProblem,
    session: SolverSession,
    sequence: FootholdSequence,
    start: TouchdownState,
    base: np.ndarray,
) -> Plan | None:
    """The plan of the session's solved round of ``sequence`` (``base``: the search's θ, for the
    flights' shift), or None when the check or the dense refinement (where the problem has it)
    switched on more of its rows (then it needs another round)."""
    mdl, values = session.model, session.values()
    if check_samples(prob, mdl, values, sequence):
        return None
    shift = mdl.layout.flight_shift(base)
    plan = extract(prob, mdl, values, session.last.objective, start, sequence.rounds, shift)
    return None if prob.refine and refine(prob, mdl, plan, sequence, values) else plan


def advance(
    prob: PlanningProblem,
    session: SolverSession,
    base: np.ndarray,
    sequence: FootholdSequence,
    start: TouchdownState,
    incumbent: float | None,
    best_objective: BestObjective,
) -> Advance:
    """After a solved round of ``sequence``: its plan, or (where the checks add rows) the next
    rounds tried as repairs at the same flight times while they stay exact. No repair once the
    sequence's bound reaches the ``best_objective``. A repair above the bound whose plan the check
    rejects is tried again with the rows it added, up to ``repair_retries`` times."""
    cfg, mdl = prob.config, session.model
    plan = round_plan(prob, session, sequence, start, base)
    solves = retries = 0
    optimum = True  # the session's last solution is the optimum of sequence's last round
    while plan is None and cfg.repair and sequence.rounds < cfg.max_rounds:
        if sequence.bound >= best_objective.value:
            return Advance(None, False, solves, False)
        t0 = time.perf_counter()
        # the last solution, a round's optimum, is the next round's optimum when it meets the
        # rows the check added: no solve, the next level follows
        kept = optimum and meets_rows(prob, session, base, sequence)
        if kept:
            outcome, how = RepairOutcome.KEPT, ""
        else:
            outcome, how = repair(prob, session, base, sequence, incumbent)
        solves += not kept
        if outcome in (RepairOutcome.NONE, RepairOutcome.POINT):
            return Advance(None, False, solves, outcome is RepairOutcome.POINT)
        exact = outcome in (RepairOutcome.EXACT, RepairOutcome.KEPT)
        sequence.rounds += exact
        log.info(
            "%s, segments %s, %s: %.4f N s %s (%.2f s)",
            mdl.name,
            sequence.label(mdl),
            f"round {sequence.rounds}" if exact else "repair",
            session.last.objective,
            "kept (it meets the new rows)" if kept else f"at the same flight times ({how})",
            time.perf_counter() - t0,
        )
        plan = round_plan(prob, session, sequence, start, base)
        if not exact:
            if plan is not None or retries == cfg.repair_retries:
                return Advance(plan, False, solves, False)
            retries += 1
        optimum = exact
    return Advance(plan, plan is not None, solves, False)


def run_rounds(
    prob: PlanningProblem,
    start: TouchdownState,
    session: SolverSession,
    base: np.ndarray,
    sequence: FootholdSequence,
    cutoff: float | None,
    batch: Batch,
) -> RoundResult:
    """Rounds of ``sequence`` on a worker's session (a worker thread) while they stay below the
    ``cutoff`` and the best objective: a round and its repairs, and the next full round at once when
    a repair failed but left a feasible point of it (its warm start), or, with the batch's
    ``prove_at_once``, found a plan above the round's bound (an incumbent: the full round follows
    with it as the cutoff, solved in two halves where the batch has ``split`` on, and stopped once
    the best objective reaches the sequence's bound; the plan then stays an incumbent that cannot
    win, and the session keeps it as its last solution)."""
    cfg, mdl = prob.config, session.model
    polygon = cfg.torque_model == "polygon"
    solves = repairs = 0
    kept: Plan | None = None  # a repair's plan above the bound: the cutoff from then on
    best_objective = batch.best_objective
    proof = False  # this round proves `kept` (or finds a better plan)
    while True:
        t0 = time.perf_counter()
        sequence.rounds += 1
        theta = sequence.theta(mdl, base, polygon)
        rows = cut_rows(mdl, sequence)
        # another sequence's plan at or below this one's bound ends a proof (HiGHS)
        halt = functools.partial(best_objective.beats, sequence.bound) if proof else None
        if proof and batch.split:
            sol = split_solve(session, theta, cutoff, rows, batch, halt)
        else:
            sol = session.solve(theta, cutoff, rows, halt)
        if sol.status is SolveStatus.INTERRUPTED:
            return RoundResult(SolveStatus.FEASIBLE, kept, False, solves, repairs)
        proof = False
        if sol.found:
            outcome = f"{sol.status} {sol.objective:.4f} N s"
        else:
            cut = sol.status is SolveStatus.INFEASIBLE and cutoff is not None
            outcome = "nothing below the incumbent" if cut else sol.status
        log.info(
            "%s, segments %s, round %d: %s (%.2f s)",
            mdl.name,
            sequence.label(mdl),
            sequence.rounds,
            outcome,
            time.perf_counter() - t0,
        )
        if not sol.found:
            if sol.status is SolveStatus.INFEASIBLE and kept is not None:  # none below its plan
                return RoundResult(SolveStatus.OPTIMAL, kept, True, solves, repairs)
            return RoundResult(sol.status, None, False, solves, repairs)
        sequence.bound = sol.objective
        if not prob.below(sequence.bound, cutoff) or sequence.bound >= best_objective.value:
            # no better than the incumbent; `kept`, when the cutoff, is within the gap
            final = kept is not None and not prob.below(sequence.bound, cutoff)
            return RoundResult(sol.status, kept, final, solves, repairs)
        step = advance(prob, session, base, sequence, start, cutoff, best_objective)
        solves, repairs = solves + step.solves, repairs + step.solves
        if step.plan is not None:
            best_objective.lower(step.plan.objective)
            if step.final or not batch.prove_at_once or sequence.rounds >= cfg.max_rounds:
                return RoundResult(sol.status, step.plan, step.final, solves, repairs)
            kept, cutoff, proof = step.plan, step.plan.objective, True
        elif not step.warm or sequence.rounds >= cfg.max_rounds:
            return RoundResult(sol.status, kept, False, solves, repairs)
        solves += 1
