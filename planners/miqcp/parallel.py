"""Where the search's threads meet: the best objective, batches, the halves of split proof rounds,
and the tries of never-solved sequences beside a batch.

``workers`` rounds are solved at once on threads, each on its own
:class:`planners.miqcp.session.SolverSession` (HiGHS releases the GIL). What a worker sees of the
others is only the **best objective**, the least objective of the plans found so far: a sequence
whose bound reaches it stops, and a worker whose round ends first solves never-solved sequences'
first rounds with the best objective as cutoff, closing those with nothing below it. Both only stop
work whose plans would lose, so the plan returned does not depend on which solve ends first (the
rounds solved can). A proof round is solved in two halves split at the kept plan's first flight
time, the upper one by a free worker when there is one: each half's result depends only on its own
inputs.
"""

from __future__ import annotations

import threading
import time
from collections.abc import Callable
from concurrent.futures import FIRST_COMPLETED, ThreadPoolExecutor, wait
from dataclasses import dataclass, field

import numpy as np

from planners.miqcp.problem import PlanningProblem, log
from planners.miqcp.refinement import cut_rows
from planners.miqcp.sequences import FootholdSequence
from planners.miqcp.session import Rows, Solution, SolverSession
from planners.status import SolveStatus


class BestObjective:
    """The least objective (N s) of the plans the workers of one search have found so far,
    shared between their threads."""

    def __init__(self) -> None:
        self.value = np.inf
        self._lock = threading.Lock()

    def lower(self, objective: float) -> None:
        with self._lock:
            self.value = min(self.value, objective)

    def beats(self, bound: float) -> bool:
        """Whether some plan is as good as a sequence's ``bound``: that sequence's proof round
        can stop, as it cannot give the plan."""
        return self.value <= bound


@dataclass(eq=False)  # compared by identity: two rounds may offer halves at once
class UpperHalf:
    """The upper half of a split proof round (first flight times above the kept plan's): θ,
    extra rows, cutoff and its round's ``halt``, solved by whichever worker takes it first;
    ``result``, or ``error``, what the solve raised (raised again by the round that waits)."""

    theta: np.ndarray
    cuts: Rows
    cutoff: float
    halt: Callable[[], bool] | None = None
    result: Solution | None = None
    error: BaseException | None = None
    done: threading.Event = field(default_factory=threading.Event)


class Batch:
    """What the workers of one batch share: the search's ``best_objective``; ``prove_at_once``,
    whether a repair's plan goes on to its proof round at once; ``split``, whether that proof round
    is solved as two halves (:func:`split_solve`); and the halves waiting for a free worker."""

    def __init__(self, best_objective: BestObjective, prove_at_once: bool, split: bool) -> None:
        self.best_objective, self.prove_at_once, self.split = best_objective, prove_at_once, split
        self._halves: list[UpperHalf] = []
        self._lock = threading.Lock()

    def offer(self, half: UpperHalf) -> None:
        with self._lock:
            self._halves.append(half)

    def claim(self) -> UpperHalf | None:
        """The oldest half no worker has taken, now taken; None when there is none."""
        with self._lock:
            return self._halves.pop(0) if self._halves else None

    def take_back(self, half: UpperHalf) -> bool:
        """Take ``half`` for its own round's worker; False when a free worker has it."""
        with self._lock:
            if half not in self._halves:
                return False
            self._halves.remove(half)
            return True


def solve_half(session: SolverSession, half: UpperHalf) -> None:
    """Solve ``half`` on ``session`` (cold, keeping the session's last solution). Whatever
    happens, ``half.done`` is set: its round waits for it."""
    try:
        half.result = session.solve(half.theta, half.cutoff, half.cuts, half.halt, False, False)
    except BaseException as exc:  # handed to the round waiting for it
        half.error = exc
    finally:
        half.done.set()


def split_solve(
    session: SolverSession,
    theta: np.ndarray,
    cutoff: float,
    cuts: Rows,
    batch: Batch,
    halt: Callable[[], bool] | None = None,
) -> Solution:
    """The proof round of a kept plan (the session's last solution) in two halves: first
    flight times up to the plan's, from the plan, on this worker, and above it, cold, on the
    first worker free or else here after the first half. The round's result (the better
    half, the lower one on a tie) does not depend on where they ran. Kept as the session's
    last solution unless ``interrupted`` (``halt`` stopped either half)."""
    mdl = session.model
    lam = mdl.cols["lambda"]
    k0 = int(np.argmax(session.values()[lam[0]]))
    if k0 == lam.shape[1] - 1:  # nothing above it
        return session.solve(theta, cutoff, cuts, halt)
    half = UpperHalf(mdl.layout.flights_only(theta, k0, above=True), cuts, cutoff, halt)
    batch.offer(half)
    low = session.solve(
        mdl.layout.flights_only(theta, k0, above=False), cutoff, cuts, halt, keep=False
    )
    if batch.take_back(half):
        solve_half(session, half)
    half.done.wait()
    if half.error is not None:
        raise half.error
    high = half.result
    if SolveStatus.INTERRUPTED in (low.status, high.status):
        return Solution(SolveStatus.INTERRUPTED)
    if high.found and (not low.found or high.objective < low.objective):
        result = high
    else:  # a plan or a failure of the lower half's own, else (infeasible) the upper half's
        result = Solution(
            high.status if low.status is SolveStatus.INFEASIBLE else low.status,
            low.objective,
            low.x,
        )
    session.last = result
    return result


def dominated(
    prob: PlanningProblem,
    session: SolverSession,
    base: np.ndarray,
    sequence: FootholdSequence,
    best_objective: float,
    halt: Callable[[], bool] | None = None,
) -> bool:
    """Whether the first round of the never-solved ``sequence`` has nothing below ``best_objective``
    (an objective a worker's plan has reached): then the sequence cannot give the plan. False when
    ``halt`` stops it first. A cold solve: the session keeps its last solution."""
    t0 = time.perf_counter()
    mdl = session.model
    theta = sequence.theta(mdl, base, prob.config.torque_model == "polygon")
    sol = session.solve(
        theta, best_objective, cut_rows(mdl, sequence), halt, warm=False, keep=False
    )
    out = sol.status is SolveStatus.INFEASIBLE or (sol.found and sol.objective >= best_objective)
    log.info(
        "%s, segments %s, beside the batch: %s (%.2f s)",
        mdl.name,
        sequence.label(mdl),
        "nothing below the incumbent" if out else "left open",
        time.perf_counter() - t0,
    )
    return out


Rounds = Callable[[SolverSession, np.ndarray, FootholdSequence, float | None, Batch], object]
"""A sequence's rounds on a worker's session (:func:`planners.miqcp.rounds.run_rounds`)."""


def run_batch(
    prob: PlanningProblem,
    pool: ThreadPoolExecutor,
    sessions: list[SolverSession],
    batch: list[FootholdSequence],
    base: np.ndarray,
    cutoff: float | None,
    best_objective: BestObjective,
    open_: list[FootholdSequence],
    rounds: Rounds,
) -> tuple[list, list[FootholdSequence]]:
    """Solve a batch: ``rounds`` of each sequence on its worker's session (the i-th sequence
    on the i-th session), returning their results in batch order, and the open sequences not
    in the batch and never solved that a free worker meanwhile showed to be no better than
    the ``best_objective`` (:func:`dominated`).

    A worker whose round ends first takes such a sequence while the others still run. Neither
    the sessions' states nor the sequences' change, and a sequence it does not close stays for
    the batches to come, so the plan found is the one without it."""
    spare = [q for q in open_ if q.rounds == 0 and all(q is not b for b in batch)]
    # a round whose repair found a plan goes on to its proof at once only while the other
    # workers can try every never-solved sequence beside it; otherwise those take turns first
    shared = Batch(
        best_objective, prove_at_once=len(spare) < len(sessions), split=len(sessions) > 1
    )
    jobs = {
        pool.submit(rounds, s, base.copy(), sequence, cutoff, shared): s
        for sequence, s in zip(batch, sessions, strict=False)
    }
    idle = sessions[len(batch) :]
    if sessions[0].highs is None:  # only HiGHS's solves can be stopped when the batch ends
        spare = []
    halt = threading.Event()
    tries: dict = {}  # future -> (sequence, session)
    helps: dict = {}  # future -> session, for the halves of proof rounds
    waiting, running = set(jobs), set(jobs)
    try:
        while waiting:
            poll = (
                0.005 if idle else None
            )  # a half, or a lower best objective, may come while all run
            done, _ = wait(running, timeout=poll, return_when=FIRST_COMPLETED)
            for fut in done:
                running.discard(fut)
                waiting.discard(fut)
                idle.append(jobs.get(fut) or helps.get(fut) or tries[fut][1])
            # tries first (short, and what they close needs no batch of its own); a half no
            # free worker takes is solved by its own round's worker after its first half
            while waiting and idle and spare and best_objective.value < np.inf:
                sequence, s = spare.pop(0), idle.pop()
                fut = pool.submit(
                    dominated, prob, s, base.copy(), sequence, best_objective.value, halt.is_set
                )
                tries[fut] = sequence, s
                running.add(fut)
            while idle and (half := shared.claim()):
                s = idle.pop()
                fut = pool.submit(solve_half, s, half)
                helps[fut] = s
                running.add(fut)
    finally:  # a try still running when the batch ends (or fails) stops, leaving its sequence
        halt.set()
    wait([*tries, *helps])
    return [fut.result() for fut in jobs], [q for fut, (q, _) in tries.items() if fut.result()]
