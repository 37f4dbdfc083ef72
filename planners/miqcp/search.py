"""The search over foothold-segment sequences for one jump count: which sequence to solve
next, the incumbent, and pruning. The threads are :mod:`.parallel`'s.

Each sequence (the segments of the N − 1 intermediate footholds, fixed through θ) refines its
own samples, and a round's optimum bounds its final optimum from below. The open sequences
whose bound is within ``sequence_window`` of the lowest take turns, fewest rounds first
(:func:`planners.miqcp.sequences.next_sequence`), each solve with the incumbent's objective as
the solver's cutoff; a sequence whose bound reaches the incumbent is pruned. Taking turns lets
the sequence cheapest to finish set the cutoff for the harder rounds of the others. Batches of
``workers`` rounds start with the same cutoff and are taken in the order chosen, so the plan
does not depend on timing.

The result is the optimum over all sequences, each with the refinement its own plan needs.
That refinement depends on the solutions met on the way (which of equal optima the solver
returns decides where the dense check adds rows), so the result is optimal for the program its
refinement ended with, not a lower bound over every refinement.
"""

from __future__ import annotations

import dataclasses
import functools
import itertools
import time
from collections.abc import Callable
from dataclasses import dataclass, field

import numpy as np

from planners.miqcp.diagnose import why_infeasible
from planners.miqcp.extract import plan_of
from planners.miqcp.parallel import BestObjective, run_batch
from planners.miqcp.problem import PlanningProblem, log
from planners.miqcp.rounds import RoundResult, run_rounds
from planners.miqcp.sequences import FootholdSequence, next_sequence, start_levels
from planners.miqcp.session import SolverSession
from planners.miqcp.solvers import solver_pool, stdout_to_stderr
from planners.plan import Plan, TouchdownState
from planners.plan_check import check_plan
from planners.status import PlanStatus, SolveStatus


@dataclass
class _Counts:
    """What a search did: solves, repairs, sequences pruned by the incumbent, and sequences
    closed by a free worker beside a batch (:func:`planners.miqcp.parallel.dominated`)."""

    rounds: int = 0
    repairs: int = 0
    pruned: int = 0
    closed_beside: int = 0


@dataclass
class Search:
    """The search of one jump count from ``start`` on the sessions of one model (one per
    worker), with the flights' ``shift`` (θ's ``flight_shift``; None: ballistic) and, where
    given, their ``flights`` (grid indices) fixed, over ``only`` the sequences given where they
    are (each a tuple of indices into the model's segments; :mod:`.whole_course`): open and
    closed sequences and the incumbent."""

    prob: PlanningProblem
    sessions: list[SolverSession]
    start: TouchdownState
    build_s: float
    shift: np.ndarray | None = None
    flights: np.ndarray | None = None
    only: tuple[tuple[int, ...], ...] | None = None  # the sequences to search (None: all)
    open_: list[FootholdSequence] = field(default_factory=list)
    closed: list[FootholdSequence] = field(default_factory=list)  # infeasible, or nothing below
    best: Plan | None = None
    counts: _Counts = field(default_factory=_Counts)
    refined: bool = False  # some sequence got rows of the dense refinement

    def __post_init__(self) -> None:
        mdl, cfg = self.sessions[0].model, self.prob.config
        self.base = mdl.layout.at_start(
            self.start.com,
            self.start.com_vel,
            self.start.foothold,
            self.start.segment,
            self.shift,
            self.flights,
        )
        relaxed = mdl.n_jumps >= cfg.relax_cells_min_jumps
        self.hull, self.exact = start_levels(mdl, cfg.refinement(mdl.n_jumps), relaxed)
        n_pts = len(mdl.points)
        self.open_ = [
            FootholdSequence(
                segments, self.hull.copy(), self.exact.copy(), np.ones(n_pts), np.zeros(n_pts)
            )
            for segments in (
                self.only
                if self.only is not None
                else itertools.product(range(len(mdl.segment_ids)), repeat=mdl.n_jumps - 1)
            )
        ]
        self._t0 = time.perf_counter()

    def _stop(self, status: PlanStatus, message: str) -> Plan:
        """The search's plan without jumps: ``status`` and why (``message``)."""
        return plan_of(
            self.prob,
            self.sessions[0].model,
            status,
            build_s=self.build_s,
            solve_s=time.perf_counter() - self._t0,
            rounds=self.counts.rounds,
            message=message,
        )

    def run(self) -> tuple[Plan, Callable[[], str] | None]:
        """The optimal plan, and, when every sequence is infeasible, the diagnosis saying why
        (to call only if that message is wanted)."""
        cfg, mdl = self.prob.config, self.sessions[0].model
        n_seq = len(self.open_)
        best_objective = BestObjective()
        rounds = functools.partial(run_rounds, self.prob, self.start)
        with solver_pool(len(self.sessions)) as pool, stdout_to_stderr():
            while self.open_:
                self._prune()
                batch = self._batch()
                if any(q.rounds >= cfg.max_rounds for q in batch):
                    msg = f"no torque-feasible plan after {cfg.max_rounds} rounds"
                    return self._stop(PlanStatus.ERROR, msg), None
                cutoff = None if self.best is None else self.best.objective
                results, dominated = run_batch(
                    self.prob,
                    pool,
                    self.sessions,
                    batch,
                    self.base,
                    cutoff,
                    best_objective,
                    self.open_,
                    rounds,
                )
                self.counts.rounds += len(dominated)
                self.counts.closed_beside += len(dominated)
                for sequence in dominated:
                    self._close(sequence)
                for sequence, result in zip(batch, results, strict=True):
                    if failure := self._take(sequence, result):
                        return failure, None
        if self.best is None:
            why = functools.partial(
                why_infeasible,
                self.prob,
                self.sessions[0],
                self.base,
                self.hull,
                self.exact,
                self.closed,
            )
            return self._stop(PlanStatus.INFEASIBLE, f"{mdl.n_jumps} jump(s) infeasible"), why
        counts = self.counts
        stats = dataclasses.replace(
            self.best.stats,
            rounds=counts.rounds,
            repairs=counts.repairs,
            sequences=n_seq,
            pruned=counts.pruned,
            closed_beside=counts.closed_beside,
            workers=len(self.sessions),
            program="refined" if self.refined else "samples",
        )
        solve_s = time.perf_counter() - self._t0
        plan = dataclasses.replace(
            self.best, solve_time_s=solve_s, build_time_s=self.build_s, stats=stats
        )
        return plan, None

    def _prune(self) -> None:
        """Close the open sequences bounded below by the incumbent (within the MIP gap)."""
        if self.best is not None:
            kept = [q for q in self.open_ if self.prob.below(q.bound, self.best.objective)]
            self.counts.pruned += len(self.open_) - len(kept)
            self.open_ = kept

    def _batch(self) -> list[FootholdSequence]:
        """Up to ``workers`` sequences, in the order :func:`next_sequence` takes them."""
        batch: list[FootholdSequence] = []
        while len(batch) < len(self.sessions) and (
            sequence := next_sequence(self.open_, batch, self.prob.config.sequence_window)
        ):
            batch.append(sequence)
        return batch

    def _close(self, sequence: FootholdSequence) -> None:
        self.open_.remove(sequence)
        self.closed.append(sequence)

    def _take(self, sequence: FootholdSequence, result: RoundResult) -> Plan | None:
        """Account for one sequence's rounds; a plan that beats the incumbent becomes it.
        Returns the search's failure (a solver status or a plan failing check_plan), if any."""
        mdl = self.sessions[0].model
        self.counts.rounds += 1 + result.solves
        self.counts.repairs += result.repairs
        self.refined |= sequence.refined(mdl, self.prob.config.refinement(mdl.n_jumps))
        if result.status is SolveStatus.INFEASIBLE:  # (or nothing better than the incumbent)
            self._close(sequence)
            return None
        if not result.status.found:
            return self._stop(
                PlanStatus.of(result.status),
                f"{mdl.n_jumps} jump(s): solver returned {result.status}",
            )
        plan = result.plan
        if plan is None:
            return None  # pruned below, or the sequence's next round has more rows
        worst, violations = None, []
        if mdl.to_goal:
            prob = self.prob
            chk = check_plan(
                plan, prob.robot, prob.terrain, prob.bounds, self.start, prob.config.dense_check
            )
            if not chk.ok and prob.refine:
                return self._stop(
                    PlanStatus.ERROR, "plan failed check_plan: " + "; ".join(chk.violations)
                )
            worst, violations = chk.worst_torque_ratio, list(chk.violations)
        if result.final:  # the sequence's optimum: it is done
            self.open_.remove(sequence)
        if self.best is None or plan.objective < self.best.objective:
            rows = sum(len(c.b) for c in sequence.cuts)
            stats = dataclasses.replace(
                plan.stats,
                worst_torque_ratio=worst,
                refinement_rows=rows,
                # only without the dense refinement (the samples' program)
                check_violations=tuple(violations) or None,
            )
            self.best = dataclasses.replace(plan, stats=stats)
            log.info("%s: incumbent %.4f N s", mdl.name, self.best.objective)
        return None
