"""``MiqcpPlanner``: the paper's MIQCP (Sec. II) with relax-and-check and torque refinement.

One call of :meth:`MiqcpPlanner.plan` for N jumps solves ONE model (exact flight on a
flight-time grid, see :mod:`planners.miqcp.flight`) repeatedly with new θ, one foothold-segment
sequence (the segments of the N - 1 intermediate footholds, fixed through θ) at a time:

1. **relax-and-check** of the cells: at the ``n_t`` samples the cell disjunction is relaxed to
   the convex hull of the cells; after each solve every sample is checked to lie in a cell whose
   torque constraint it meets, and the exact disjunction is switched on for those that fail —
   exact, since the reduced model relaxes the full one (issue 3, lesson a). An infeasible
   relaxation proves the sequence infeasible. The first stance's touchdown sample is the start
   state itself (CoM offset and the GRF's fixed first coefficient, m g up): it has no rows, and
   :meth:`MiqcpPlanner.plan` checks it lies in Ω and carries the weight within τ_max.
2. **dense refinement**: true torques (IK) and Ω are checked at ``dense_check`` instants per
   stance. The samples between the ``n_t`` (refinement candidates, off at first) are not the
   paper's model: a violation switches on the neighbouring candidates' hull rows, and a used
   candidate that leaves Ω or exceeds the limit gets **rows of the true model at its
   configuration** — the boundary of the Ω rows it crosses (a tangent of a circle, the line of
   a straight row) and the true torque ±Jᵀ(p) F / τ_max ≤ κ with J by IK there. The cells' X_d
   bound is far more conservative than the true torque between the cells' sample points (1.5×
   it early in a paper-2 stance), and made perturbed replans infeasible; the rows hold where
   they were made, and the next round's check adds rows where the solution moved. Where a
   violation lies between used samples, their bound κ is lowered by ``torque_tighten`` (the
   rows hold at the samples only) and, outside Ω, the boundary rows (candidates) or the cells
   (the paper's samples) move in by the depth and ``cell_shrink``. So a returned plan never
   exceeds τ_max nor leaves Ω; when the tightened model becomes infeasible the status is
   ``infeasible`` with a message naming the torque limit or Ω.
   Where a check adds rows, the next round is first solved as a **repair**: at the flight
   times of the last solution (fixed through θ), a small MILP in the cell binaries, tried
   first as a few LPs with the cells fixed too (at the exact samples' nearest cells; HiGHS
   only). Rows only raise the optimum, so a repair within ``mip_gap`` of the last optimum is
   the next round's optimum (so is the last solution itself when it meets the new rows: then
   no solve); one within ``repair_window`` is a plan that becomes the incumbent early, and
   the full round follows at once on the same worker with it as the cutoff (nothing below it:
   it is the sequence's optimum); otherwise the full round follows too — at once on the same
   worker when the repair left a feasible point of it (above the window), which starts it:
   HiGHS then has a good cutoff of its own.
3. the plan is rebuilt by forward integration and must pass :func:`planners.plan.check_plan`.

**Search over sequences** (issue 3, lesson d): each sequence refines its own samples, and a
round's optimum bounds that sequence's final optimum from below (rounds only add rows). The open
sequences whose bound is within ``sequence_window`` of the lowest take turns, fewest rounds
first, each solve with the incumbent's objective as the solver's cutoff; a sequence whose bound
reaches the incumbent is pruned. Taking turns lets the sequence that is cheapest to finish set
the cutoff for the harder rounds of the others. ``workers`` rounds are solved at once on threads
(each worker has its own copy of the model; HiGHS releases the GIL), in batches taken in the
order chosen, each round with its repairs (and the full rounds their points and plans start)
on its worker. What a worker sees of the others is only the **bar**, the least objective of
the plans found so far: a sequence whose bound reaches it stops, and a worker whose round ends
first solves never-solved sequences' first rounds with the bar as cutoff, closing those with
nothing below it. Both only stop work whose plans would lose, so the plan returned does not
depend on which solve ends first (the rounds solved can). A proof round (after a repair's
plan) is solved in two halves split at the plan's first flight time, the upper one by a free
worker when there is one: each half's result depends only on its own inputs. The result is the
optimum over all sequences, each with the refinement its own plan needs. That refinement
depends on the solutions met on the way (which of equal optima the solver returns decides
where the dense check adds rows), so the result is optimal for the program its refinement
ended with, not a lower bound over every refinement: on paper-2 the flat-ground sequence ends
with 7.192 N s here, with 7.300 N s when repairs skip their LPs, and other refinement paths
(an encoding of the flight-time choice with binaries for T > t_m, with the cells' X_d bound at
the candidates) ended with 7.196 N s on it; all pass the dense check.
Progress (each round and repair, each new incumbent) goes to the ``planners.miqcp.planner``
logger at INFO level.

Models are built once per (N, start slope) and re-solved with a new θ (touchdown state,
switches, torque scales, sequence): replanning from a moving state does not rebuild.

**Fewest-jumps mode** tries 1, 2, … jumps. When 1 jump fails it first solves the take-off
model (the first stance and a flight to a landing anywhere, :meth:`MiqcpPlanner.takes_off`):
without a take-off no count has a plan, and the search ends there.
"""

from __future__ import annotations

import contextlib
import functools
import heapq
import itertools
import logging
import threading
import time
from collections.abc import Callable
from concurrent.futures import FIRST_COMPLETED, ThreadPoolExecutor, wait
from dataclasses import dataclass, field

import numpy as np
import scipy.sparse as sp

from leg_env.action import ActionBounds, load_action_bounds
from leg_env.config import to_dict
from leg_env.robot import (
    GRAVITY,
    RobotParams,
    com_jacobian,
    stance_torque_ratio,
    workspace_margin,
)
from leg_env.terrain import Terrain
from planners.miqcp.builder import (
    N_START,
    SLOPE_DECIMALS,
    START_SAMPLE,
    BuiltModel,
    SlopeGroup,
    build_model,
    goal_footholds,
    make_groups,
    slope_groups,
)
from planners.miqcp.config import PlannerConfig, load_planner_config
from planners.miqcp.solvers import (
    check_highs_options,
    check_solver,
    prepare,
    solve,
    solver_options,
    solver_pool,
    stdout_to_stderr,
)
from planners.miqcp.workspace import boundary_rows
from planners.plan import (
    TOL_SURFACE,
    Plan,
    PlanJump,
    TouchdownState,
    check_plan,
    stance_profile,
)

_log = logging.getLogger(__name__)
TOL_CHECK = 1e-7
"""Slack (m, or normalised torque) accepted when testing a sample against a cell."""
TOL_REFINE = 1e-9
"""Torque-ratio / workspace-margin slack of the dense refinement (stricter than check_plan)."""
TOL_SOLVER = 1e-7
"""Row violation (the rows' units) up to which a solution still meets a row: HiGHS's primal
feasibility tolerance."""
CUT_SLACK = 1e-6
"""Normalised torque a true-torque row keeps below κ (above the solver's row tolerance, so the
solution it returns passes the refinement's check at the row's configuration)."""


class ProblemTooLarge(ValueError):
    """The problem is beyond the configured size (``jump_limit``, ``max_sequences``)."""


@dataclass(frozen=True)
class _Cut:
    """Rows ``a x <= b`` (κ b - CUT_SLACK for torque rows) on one sample's CoM offset p (m)
    or GRF F (N), added to every solve of the sequence that found them: the refinement's rows
    of the true model at that sample (torque by IK and Jᵀ F, Ω by its boundary)."""

    sample: int
    column: str  # "p" or "F"
    a: np.ndarray
    b: np.ndarray


@dataclass
class _Sequence:
    """Search state of one foothold-segment sequence (indices into the model's segments):
    its sample levels (hull, exact), torque scales κ, cell shrinks (m), true-torque rows,
    rounds solved and a lower bound on its final optimum (N s: the last round's optimum).

    The sequence fixes the footholds' segments, so the slope of each sample, and with it
    each of its cuts, is fixed too."""

    segments: tuple[int, ...]
    hull: np.ndarray
    exact: np.ndarray
    kappa: np.ndarray
    shrink: np.ndarray
    cuts: list[_Cut] = field(default_factory=list)
    rounds: int = 0
    bound: float = -np.inf


class _Bar:
    """The least objective (N s) of the plans the workers of one search have found so far,
    shared between their threads: a sequence whose bound reaches it cannot give the plan,
    so its worker stops there. It only stops work whose plans would lose, so the plan a search
    returns does not depend on when each worker sees it; the rounds solved can."""

    def __init__(self) -> None:
        self.value = np.inf
        self._lock = threading.Lock()

    def lower(self, objective: float) -> None:
        with self._lock:
            self.value = min(self.value, objective)


@dataclass(eq=False)  # compared by identity: two rounds may offer halves at once
class _Half:
    """The upper half of a split proof round (first flight times above the kept plan's):
    θ, extra rows, cutoff and its round's ``halt``, solved by whichever worker takes it
    first; ``result`` = (status, objective, column values), or ``error``, what the solve
    raised (raised again by the round that waits for it)."""

    theta: np.ndarray
    cuts: tuple[sp.csr_matrix, np.ndarray]
    cutoff: float
    halt: Callable[[], bool] | None = None
    result: tuple | None = None
    error: BaseException | None = None
    done: threading.Event = field(default_factory=threading.Event)


class _Batch:
    """What the workers of one batch share: the search's ``bar``; ``go_on``, whether a
    repair's plan goes on to its proof round at once; ``split``, whether that proof round is
    solved as two halves (:meth:`MiqcpPlanner._split_solve`); and the halves waiting for a
    free worker."""

    def __init__(self, bar: _Bar, go_on: bool, split: bool) -> None:
        self.bar, self.go_on, self.split = bar, go_on, split
        self._halves: list[_Half] = []
        self._lock = threading.Lock()

    def offer(self, half: _Half) -> None:
        with self._lock:
            self._halves.append(half)

    def claim(self) -> _Half | None:
        """The oldest half no worker has taken, now taken; None when there is none."""
        with self._lock:
            return self._halves.pop(0) if self._halves else None

    def take_back(self, half: _Half) -> bool:
        """Take ``half`` for its own round's worker; False when a free worker has it."""
        with self._lock:
            if half not in self._halves:
                return False
            self._halves.remove(half)
            return True


def _beaten(bar: _Bar, bound: float) -> bool:
    """Whether some plan (the ``bar``) is as good as a sequence's ``bound``: that sequence's
    proof round can stop, as it cannot give the plan."""
    return bar.value <= bound


@contextlib.contextmanager
def _aside(mdl: BuiltModel):
    """A cold solve on ``mdl`` (no start) that leaves the model as it was: its last solution
    (the warm start of its next round), objective and θ."""
    saved = mdl.objective, mdl.solution, mdl.theta.value
    mdl.solution = None
    try:
        yield
    finally:
        mdl.objective, mdl.solution, mdl.theta.value = saved


def cheapest_combinations(
    choices: list[list[tuple[float, int]]], k: int
) -> list[tuple[tuple[float, int], ...]]:
    """The ``k`` combinations of one entry per list with the least summed distance, in the
    order of ``sorted(itertools.product(*choices), key=summed distance)`` (ties by position).

    Each list must be sorted by distance. A best-first walk over index tuples from a heap: it
    visits O(k · len(choices)) tuples, where the product has exponentially many.
    """
    if k <= 0 or any(not c for c in choices):
        return []

    def cost(idx: tuple[int, ...]) -> float:
        return sum(choices[i][j][0] for i, j in enumerate(idx))

    first = (0,) * len(choices)
    heap = [(cost(first), first)]
    seen = {first}
    out = []
    while heap and len(out) < k:
        _, idx = heapq.heappop(heap)
        out.append(tuple(choices[i][j] for i, j in enumerate(idx)))
        for i in range(len(idx)):
            if idx[i] + 1 < len(choices[i]):
                nxt = (*idx[:i], idx[i] + 1, *idx[i + 1 :])
                if nxt not in seen:
                    seen.add(nxt)
                    heapq.heappush(heap, (cost(nxt), nxt))
    return out


def _next_sequence(
    open_: list[_Sequence], taken: list[_Sequence], window: float
) -> _Sequence | None:
    """Of the open sequences not ``taken`` that are unsolved or whose bound is within
    ``window`` (a share) of the lowest bound, the one with the fewest rounds (so unsolved ones
    first), then the lowest bound. None when there is none."""
    bounds = [q.bound for q in open_ if q.rounds > 0]
    lowest = min(bounds, default=np.inf)
    near = [
        q
        for q in open_
        if all(q is not b for b in taken)
        and (q.rounds == 0 or q.bound <= lowest + abs(lowest) * window)
    ]
    return min(near, key=lambda q: (q.rounds, q.bound), default=None)


class MiqcpPlanner:
    """Plans N jumps to the goal of ``terrain`` (see the module docstring for the method).

    Args:
        robot: the leg.
        terrain: the ground, goal and start.
        config: resolutions and solver; default ``configs/planner/miqcp.yaml``.
        bounds: the env's action box; default ``configs/env/action.yaml``.
        stand_height: m of the base above the start foothold in the at-rest start that
            :meth:`plan` uses when given no start: the env's ``stand_height``, so both start
            alike. None: :meth:`plan` needs a start.
    """

    def __init__(
        self,
        robot: RobotParams,
        terrain: Terrain,
        config: PlannerConfig | None = None,
        bounds: ActionBounds | None = None,
        stand_height: float | None = None,
    ) -> None:
        self.robot = robot
        self.terrain = terrain
        self.config = config or load_planner_config()
        self.stand_height = stand_height
        self.bounds = bounds or load_action_bounds()
        check_solver(self.config.solver)
        check_highs_options(self.config)
        t0 = time.perf_counter()
        self.groups = make_groups(robot, terrain, self.config)
        self._setup_time_s = time.perf_counter() - t0
        self._models: dict[tuple[int, int, bool], list[BuiltModel]] = {}
        self._group_of = slope_groups(robot, terrain, self.config)

    # -- models -------------------------------------------------------------------------------

    def model(
        self, n_jumps: int, start_group: int, copy: int = 0, to_goal: bool = True
    ) -> BuiltModel:
        """The built model of this structure, ready for the solver (:func:`solvers.prepare`),
        built on first use; ``copy`` > 0 are the parallel workers' own copies (a model holds
        one θ and one solution); ``to_goal=False``: the take-off model (see
        :func:`planners.miqcp.builder.build_model`)."""
        copies = self._models.setdefault((n_jumps, start_group, to_goal), [])
        while len(copies) <= copy:
            t0 = time.perf_counter()
            if copies:  # the same program: only the cvxpy problem is new
                mdl = copies[0].copy()
            else:
                mdl = build_model(
                    self.robot,
                    self.terrain,
                    self.config,
                    self.bounds,
                    self.groups,
                    n_jumps,
                    start_group,
                    to_goal,
                )
            prepare(mdl, self.config)
            mdl.build_time_s = time.perf_counter() - t0
            copies.append(mdl)
        return copies[copy]

    # -- planning -----------------------------------------------------------------------------

    def plan(
        self, start: TouchdownState | None = None, n_jumps: int | None = None, explain: bool = True
    ) -> Plan:
        """Optimal plan from ``start`` (default: at rest on ``terrain.start``).

        Args:
            start: touchdown state of the first stance.
            n_jumps: number of jumps; None tries 1, 2, … ``max_jumps`` (fewest-jumps mode) and
                returns the first feasible plan.
            explain: when there is no plan, say why in the message: relaxed models are solved
                again for it, one or two MILPs more (0.05–0.07 s on the touchdowns of mixed-029
                with no plan, where proving that took 0.03 s). The closed-loop policy, which
                only needs to know, turns it off; the message then says which jump counts
                failed, not why.

        Returns:
            A :class:`Plan`; ``status == "infeasible"`` (no jumps, ``stats["message"]`` saying
            so, and why with ``explain``) when no plan exists. A feasible plan has passed
            :func:`check_plan`.

        Each worker's first solve is warm-started from its last solution of the previous call
        (a replan from a nearby state: paper-2's last-jump replans with the paper's rows only
        0.19 s against 0.40 s cold). The optimum does not depend on it, but where several
        plans share it, which one is returned can depend on the calls before; the same calls
        in the same order give the same plans.
        """
        cfg = self.config
        if start is None and self.stand_height is None:
            raise ValueError("start: None needs the planner's stand_height, which is None")
        start = start or TouchdownState.at_rest(self.terrain, self.stand_height)
        self._validate_start(start)
        if n_jumps is not None and n_jumps < 1:
            raise ValueError(f"n_jumps must be >= 1, found {n_jumps}")
        if n_jumps is not None and n_jumps > cfg.jump_limit:
            raise ProblemTooLarge(
                f"n_jumps {n_jumps} is beyond the configured size: jump_limit is {cfg.jump_limit}"
            )
        counts = [n_jumps] if n_jumps is not None else list(range(1, cfg.max_jumps + 1))
        if problem := self._start_problem(start):
            return Plan(
                "infeasible", cfg.solver, 0.0, 0.0, None, to_dict(self.robot),
                self.terrain.to_dict(), stats={"mip_gap_tol": cfg.mip_gap, "message": problem},
            )  # fmt: skip
        total_build = total_solve = 0.0
        failed: list[tuple[Plan, Callable[[], str] | None]] = []
        result: Plan | None = None
        no_takeoff = False
        for n in counts:
            result, why = self._plan_n(start, n)
            total_build += result.build_time_s
            total_solve += result.solve_time_s
            if result.feasible:
                break
            failed.append((result, why))
            if n == 1 and len(counts) > 1:  # before proving more jumps infeasible one by one
                takeoff, _ = self._plan_n(start, 1, to_goal=False)
                total_build += takeoff.build_time_s
                total_solve += takeoff.solve_time_s
                if no_takeoff := takeoff.status == "infeasible":  # proved, not timed out
                    break
        if result is None:  # counts is never empty
            raise RuntimeError("no jump count to try")
        stats = dict(result.stats)
        if not result.feasible:
            # diagnosed only now: fewest-jumps mode skips the diagnosis of the counts that a
            # larger one beats (paper-2: 0.1 s of re-solves for the 1-jump message)
            t0 = time.perf_counter()
            messages = [
                f"{r.message}: {why()}" if why and explain else r.message for r, why in failed
            ]
            if no_takeoff:
                messages.append(
                    "no take-off from this start (to a landing anywhere) meets the torque limits"
                    " and Ω, so more jumps cannot help"
                )
            total_solve += time.perf_counter() - t0
            stats["message"] = (
                f"no plan with 1 to {cfg.max_jumps} jumps: " + "; ".join(messages)
                if len(counts) > 1
                else messages[0]
            )
        return Plan(
            result.status,
            result.solver,
            total_solve,
            total_build,
            result.objective,
            result.robot,
            result.terrain,
            result.jumps,
            result.final,
            stats,
        )

    def takes_off(self, start: TouchdownState) -> bool:
        """Whether some first stance from ``start`` takes off within the torque limits and Ω,
        to a landing anywhere: the take-off model (one jump, no row of the landing; the first
        jump of every plan from ``start`` is a point of it), with the relax-and-check and dense
        refinement of :meth:`plan`. Without one no number of jumps has a plan: fewest-jumps
        mode stops after one jump then (a hopeless touchdown on mixed-040 took 4.3 s to prove
        2 and 3 jumps infeasible), and :class:`planners.policy.PlannerPolicy` does not retry
        with one jump more."""
        self._validate_start(start)
        if self._start_problem(start):
            return False
        return self._plan_n(start, 1, to_goal=False)[0].feasible

    def _validate_start(self, start: TouchdownState) -> None:
        """Raise ValueError unless ``start``'s foothold lies on its segment."""
        if not 0 <= start.segment < len(self.terrain.segments):
            raise ValueError(f"start.segment: no segment {start.segment}")
        seg = self.terrain.segments[start.segment]
        x, z = start.foothold
        if not seg.contains(x, TOL_SURFACE) or abs(seg.height_at(x) - z) > TOL_SURFACE:
            raise ValueError(
                f"start.foothold: ({x}, {z}) m is not on segment {start.segment} "
                f"(x in [{seg.x0}, {seg.x1}], z = {seg.height_at(x)} m at that x)"
            )

    def _start_problem(self, start: TouchdownState) -> str | None:
        """Why no plan can start at ``start``, or None: its CoM offset must lie in Ω and
        carry the robot's weight within τ_max (the first GRF coefficient is m g up)."""
        p = np.subtract(start.com, start.foothold)
        slope = self.terrain.slope_angle(start.segment)
        margin = float(workspace_margin(self.robot, p, slope))
        where = f"start: CoM offset ({p[0]:.4f}, {p[1]:.4f}) m from the foothold"
        if margin < -TOL_CHECK:
            return f"{where} is outside the workspace Ω (by {-margin:.4f} m)"
        ratio = float(stance_torque_ratio(self.robot, p, np.array([0.0, self.robot.weight]), slope))
        if ratio > 1.0 + TOL_CHECK:
            return f"torque limits: {where} needs {ratio:.3f} τ_max to carry the weight"
        return None

    def _plan_n(
        self, start: TouchdownState, n: int, to_goal: bool = True
    ) -> tuple[Plan, Callable[[], str] | None]:
        """The optimal plan of ``n`` jumps, and, when there is none because every sequence is
        infeasible, the diagnosis saying why (to call only if that message is wanted).

        ``to_goal=False`` solves the take-off model instead (:meth:`takes_off`): its "plan"
        lands anywhere, is not checked by :func:`check_plan` (it has no goal) and is never
        returned; its first stance passed the dense refinement."""
        cfg = self.config
        g0 = self._group_of[round(self.terrain.slope_angle(start.segment), SLOPE_DECIMALS)]
        t_build = time.perf_counter()
        built = (n, g0, to_goal) in self._models
        mdl = self.model(n, g0, to_goal=to_goal)
        n_pts, n_seg = len(mdl.points), len(mdl.segment_ids)
        if n_seg ** (n - 1) > cfg.max_sequences:
            raise ProblemTooLarge(
                f"{n} jumps over {n_seg} standable segments open {n_seg} ** {n - 1} foothold "
                f"sequences, beyond the configured size: max_sequences is {cfg.max_sequences}"
            )
        theta, hull, exact = self._search_start(mdl, start)
        open_ = [
            _Sequence(seq, hull.copy(), exact.copy(), np.ones(n_pts), np.zeros(n_pts))
            for seq in itertools.product(range(n_seg), repeat=n - 1)
        ]
        workers = min(cfg.workers, len(open_))
        models = [self.model(n, g0, k, to_goal) for k in range(workers)]
        build = 0.0 if built else time.perf_counter() - t_build
        t0 = time.perf_counter()
        best: Plan | None = None
        bar = _Bar()
        closed: list[_Sequence] = []  # infeasible, or nothing below the cutoff
        # sequences bounded below by the incumbent; solves; repairs; sequences closed by a free
        # worker beside a batch
        pruned = rounds = repairs = beside = 0

        def stop(status: str, message: str) -> tuple[Plan, None]:
            return self._base(status, build, time.perf_counter() - t0, rounds, mdl, message), None

        with solver_pool(workers) as pool, stdout_to_stderr():
            while open_:
                if best is not None:  # bounded below by the incumbent (within the MIP gap)
                    kept = [q for q in open_ if self._below(q.bound, best.objective)]
                    pruned += len(open_) - len(kept)
                    open_ = kept
                # a batch of up to `workers` rounds, all started with the same cutoff and
                # taken in the order chosen: the plan does not depend on timing
                batch: list[_Sequence] = []
                while len(batch) < workers and (
                    seq := _next_sequence(open_, batch, cfg.sequence_window)
                ):
                    batch.append(seq)
                if any(q.rounds >= cfg.max_rounds for q in batch):
                    return stop("error", f"no torque-feasible plan after {cfg.max_rounds} rounds")
                cutoff = None if best is None else best.objective
                results, dominated = self._run_batch(
                    pool, models, batch, theta, start, cutoff, bar, open_
                )
                rounds += len(dominated)
                beside += len(dominated)
                for seq in dominated:
                    open_.remove(seq)
                    closed.append(seq)
                for seq, (status, plan, final, solves, fixed) in zip(batch, results, strict=True):
                    rounds += 1 + solves
                    repairs += fixed
                    if status == "infeasible":  # (or nothing better than the incumbent)
                        open_.remove(seq)
                        closed.append(seq)
                        continue
                    if status not in ("optimal", "feasible"):
                        return stop(status, f"{n} jump(s): solver returned {status}")
                    if plan is None:
                        continue  # pruned below, or the sequence's next round has more rows
                    worst = None
                    if to_goal:
                        chk = check_plan(plan, self.robot, self.terrain, self.bounds, start)
                        if not chk.ok:
                            msg = "plan failed check_plan: " + "; ".join(chk.violations)
                            return stop("error", msg)
                        worst = chk.worst_torque_ratio
                    if final:  # the sequence's optimum: it is done
                        open_.remove(seq)
                    if best is None or plan.objective < best.objective:
                        stats = dict(
                            plan.stats,
                            worst_torque_ratio=worst,
                            refinement_rows=sum(len(c.b) for c in seq.cuts),
                        )
                        best = Plan(**{**plan.__dict__, "stats": stats})
                        _log.info("%s: incumbent %.4f N s", self._what(mdl), best.objective)
        if best is None:
            plan, _ = stop("infeasible", f"{n} jump(s) infeasible")
            return plan, functools.partial(self._why_infeasible, mdl, theta, hull, exact, closed)
        stats = dict(best.stats, rounds=rounds, repairs=repairs, sequences=n_seg ** (n - 1))
        stats["pruned"] = pruned
        stats["closed_beside"] = beside
        stats["workers"] = workers
        solve_s = time.perf_counter() - t0
        return Plan(
            **{**best.__dict__, "solve_time_s": solve_s, "build_time_s": build, "stats": stats}
        ), None

    def _search_start(
        self, mdl: BuiltModel, start: TouchdownState
    ) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """θ of ``start`` on ``mdl`` and the sample levels every sequence starts from: the
        cell hull at the ``n_t`` samples, the exact cells at the final touchdown."""
        r = self.config.refinement(mdl.n_jumps)
        hull = np.array([1.0 if p.candidate % r == 0 else 0.0 for p in mdl.points])
        relaxed = mdl.n_jumps >= self.config.relax_cells_min_jumps
        exact = np.zeros(len(mdl.points)) if relaxed else hull.copy()
        # the final touchdown (F = m·g, so only its kinematic cells matter) was the sample
        # failing the first relax-and-check round on every bundled terrain: exact from the start
        exact[-1] = 1.0
        if not mdl.to_goal:  # the take-off model's landing has no rows
            hull[-1] = exact[-1] = 0.0
        hull[START_SAMPLE] = exact[START_SAMPLE] = 0.0  # the start's: checked by plan()
        theta = np.zeros(mdl.theta.shape)
        theta[:N_START] = [*start.com, *start.com_vel, *start.foothold]
        theta[mdl.theta_slices["start_segment"]] = np.eye(len(self.terrain.segments))[start.segment]
        return theta, hull, exact

    def _run_batch(
        self,
        pool: ThreadPoolExecutor,
        models: list[BuiltModel],
        batch: list[_Sequence],
        theta: np.ndarray,
        start: TouchdownState,
        cutoff: float | None,
        bar: _Bar,
        open_: list[_Sequence],
    ) -> tuple[list[tuple], list[_Sequence]]:
        """Solve a batch: :meth:`_round` of each sequence on its worker's model (the i-th
        sequence on the i-th model), returning their results in batch order, and the open
        sequences not in the batch and never solved that a free worker meanwhile showed to be
        no better than the ``bar`` (:meth:`_dominated`).

        A worker whose round ends first takes such a sequence while the others still run:
        on paper-2 the last sequence's first round then runs beside the flat sequence's
        proof instead of after it. Neither the models' states nor the sequences' change, and a
        sequence it does not close stays for the batches to come, so the plan found is the one
        without it."""
        spare = [q for q in open_ if q.rounds == 0 and all(q is not b for b in batch)]
        # a round whose repair found a plan goes on to its proof at once only while the other
        # workers can try every never-solved sequence beside it: otherwise those take turns
        # first (stairs, 3 jumps: 2.0 s against 1.5 s when every such round went on)
        shared = _Batch(bar, go_on=len(spare) < len(models), split=len(models) > 1)
        jobs = {
            pool.submit(self._round, mdl, theta.copy(), seq, start, cutoff, shared): mdl
            for seq, mdl in zip(batch, models, strict=False)
        }
        idle = models[len(batch) :]
        if models[0].highs is None:  # only HiGHS's solves can be stopped when the batch ends
            spare = []
        halt = threading.Event()
        tries: dict = {}  # future -> (sequence, model)
        helps: dict = {}  # future -> model, for the halves of proof rounds
        waiting, running = set(jobs), set(jobs)
        try:
            while waiting:
                poll = 0.005 if idle else None  # a half, or a lower bar, may come while all run
                done, _ = wait(running, timeout=poll, return_when=FIRST_COMPLETED)
                for fut in done:
                    running.discard(fut)
                    waiting.discard(fut)
                    idle.append(jobs.get(fut) or helps.get(fut) or tries[fut][1])
                # tries first (short, and what they close needs no batch of its own); a half no
                # free worker takes is solved by its own round's worker after its first half
                while waiting and idle and spare and bar.value < np.inf:
                    seq, mdl = spare.pop(0), idle.pop()
                    fut = pool.submit(
                        self._dominated, mdl, theta.copy(), seq, bar.value, halt.is_set
                    )
                    tries[fut] = seq, mdl
                    running.add(fut)
                while idle and (half := shared.claim()):
                    mdl = idle.pop()
                    fut = pool.submit(self._solve_half, mdl, half)
                    helps[fut] = mdl
                    running.add(fut)
        finally:  # a try still running when the batch ends (or fails) stops, leaving its sequence
            halt.set()
        wait([*tries, *helps])
        return [fut.result() for fut in jobs], [q for fut, (q, _) in tries.items() if fut.result()]

    def _dominated(
        self,
        mdl: BuiltModel,
        theta: np.ndarray,
        seq: _Sequence,
        bar: float,
        halt: Callable[[], bool] | None = None,
    ) -> bool:
        """Whether the first round of the never-solved ``seq`` has nothing below ``bar`` (an
        objective a worker's plan has reached): then the sequence cannot give the plan. False
        when ``halt`` stops it first. The model's last solution (the warm start of its next
        round) is kept as it was."""
        t0 = time.perf_counter()
        with _aside(mdl):
            self._set_theta(mdl, theta, seq)
            status = solve(mdl, self.config, bar, self._cut_rows(mdl, seq), halt)
            dominated = status == "infeasible" or (
                status in ("optimal", "feasible") and mdl.objective >= bar
            )
        _log.info(
            "%s, segments %s, beside the batch: %s (%.2f s)", self._what(mdl),
            self._label(mdl, seq), "nothing below the incumbent" if dominated else "left open",
            time.perf_counter() - t0,
        )  # fmt: skip
        return dominated

    def _round_plan(self, mdl: BuiltModel, seq: _Sequence, start: TouchdownState) -> Plan | None:
        """The plan of a solved round of ``seq``, or None when the check or the dense
        refinement switched on more of its rows (then it needs another round)."""
        values = mdl.values()
        if self._check_samples(mdl, values, seq):
            return None
        plan = self._extract(mdl, values, start, 0.0, 0.0, seq.rounds)
        return None if self._refine(mdl, plan, seq, values) else plan

    def _round(
        self,
        mdl: BuiltModel,
        theta: np.ndarray,
        seq: _Sequence,
        start: TouchdownState,
        cutoff: float | None,
        batch: _Batch,
    ) -> tuple[str, Plan | None, bool, int, int]:
        """Rounds of ``seq`` on a worker's model (a worker thread) while they stay below the
        ``cutoff`` and the ``bar``: a round and its repairs, and the next full round at once
        when a repair failed but left a feasible point of it (its warm start: HiGHS then needs
        no outside cutoff; paper-2's flat round 4 0.16 s from it against 0.59 s cold), or, with
        the batch's ``go_on``, found a plan above the round's bound (an incumbent: the full
        round follows with it as the cutoff, so "nothing below" proves it the sequence's
        optimum; paper-2 0.32 -> 0.28 s against waiting for the next batch, A/B 4 x 3 runs;
        solved in two halves where the batch has ``split`` on, and stopped (HiGHS) once the
        bar reaches the sequence's bound: then ``kept`` stays an incumbent that cannot win,
        and the model keeps it as its last solution). Returns the last
        round's status, the best plan of the call (None when no round was below the cutoff),
        whether it is the sequence's optimum, and the solver calls after the first and how many
        were repairs."""
        solves = repairs = 0
        kept: Plan | None = None  # a repair's plan above the bound: the cutoff from then on
        bar = batch.bar
        proof = False  # this round proves `kept` (or finds a better plan)
        while True:
            t0 = time.perf_counter()
            seq.rounds += 1
            self._set_theta(mdl, theta, seq)
            rows = self._cut_rows(mdl, seq)
            # another sequence's plan at or below this one's bound ends a proof (HiGHS)
            halt = functools.partial(_beaten, bar, seq.bound) if proof else None
            saved = mdl.objective, mdl.solution
            if proof and batch.split:
                status = self._split_solve(mdl, cutoff, rows, batch, halt)
            else:
                status = solve(mdl, self.config, cutoff, rows, halt)
            if status == "interrupted":
                mdl.objective, mdl.solution = saved
                return "feasible", kept, False, solves, repairs
            proof = False
            if status in ("optimal", "feasible"):
                outcome = f"{status} {mdl.objective:.4f} N s"
            else:
                cut = status == "infeasible" and cutoff is not None
                outcome = "nothing below the incumbent" if cut else status
            _log.info(
                "%s, segments %s, round %d: %s (%.2f s)", self._what(mdl),
                self._label(mdl, seq), seq.rounds, outcome, time.perf_counter() - t0,
            )  # fmt: skip
            if status not in ("optimal", "feasible"):
                if status == "infeasible" and kept is not None:  # nothing below its own plan
                    return "optimal", kept, True, solves, repairs
                return status, None, False, solves, repairs
            seq.bound = mdl.objective
            if not self._below(seq.bound, cutoff) or seq.bound >= bar.value:
                # no better than the incumbent; `kept`, when the cutoff, is within the gap
                final = kept is not None and not self._below(seq.bound, cutoff)
                return status, kept, final, solves, repairs
            plan, final, n, warm = self._advance(mdl, theta, seq, start, cutoff, bar)
            solves, repairs = solves + n, repairs + n
            if plan is not None:
                bar.lower(plan.objective)
                if final or not batch.go_on or seq.rounds >= self.config.max_rounds:
                    return status, plan, final, solves, repairs
                kept, cutoff, proof = plan, plan.objective, True
            elif not warm or seq.rounds >= self.config.max_rounds:
                return status, kept, False, solves, repairs
            solves += 1

    def _split_solve(
        self,
        mdl: BuiltModel,
        cutoff: float,
        cuts: tuple,
        batch: _Batch,
        halt: Callable[[], bool] | None = None,
    ) -> str:
        """The proof round of a kept plan (the model's last solution) in two halves: first
        flight times up to the plan's, from the plan, on this worker, and above it, cold, on
        the first worker free or else here after the first half. Each half's result depends on
        its θ, rows, cutoff and start only, so the round's (the better half, the lower one on a
        tie) does not depend on where they ran. paper-2's flat proof round 0.12 s whole, 0.07 s
        and 0.06 s in halves. Returns the status as :func:`solve` does (``interrupted`` when
        ``halt`` stopped either half)."""
        lam = mdl.cols["lambda"]
        k0 = int(np.argmax(mdl.values()[lam[0]]))
        n_k = lam.shape[1]
        if k0 == n_k - 1:  # nothing above it
            return solve(mdl, self.config, cutoff, cuts, halt)
        full = mdl.theta.value
        sl = mdl.theta_slices["flight_off"]
        low, high = full.copy(), full.copy()
        low[sl.start + k0 + 1 : sl.start + n_k] = 1.0  # λ[0, k] off above the plan's k0
        high[sl.start : sl.start + k0 + 1] = 1.0  # ... and up to it
        half = _Half(high, cuts, cutoff, halt)
        batch.offer(half)
        mdl.theta.value = low
        status = solve(mdl, self.config, cutoff, cuts, halt)
        if batch.take_back(half):
            self._solve_half(mdl, half)
        half.done.wait()
        mdl.theta.value = full
        if half.error is not None:
            raise half.error
        b_status, b_objective, b_solution = half.result
        if "interrupted" in (status, b_status):
            return "interrupted"
        found = ("optimal", "feasible")
        if b_status in found and (status not in found or b_objective < mdl.objective):
            mdl.objective, mdl.solution = b_objective, b_solution
            return b_status
        # a plan or a failure of the lower half's own, else (infeasible) the upper half's
        return b_status if status == "infeasible" else status

    def _solve_half(self, mdl: BuiltModel, half: _Half) -> None:
        """Solve ``half`` on ``mdl`` (cold), keeping the model's last solution and θ. Whatever
        happens, ``half.done`` is set: its round waits for it."""
        try:
            with _aside(mdl):
                mdl.theta.value = half.theta
                status = solve(mdl, self.config, half.cutoff, half.cuts, half.halt)
                half.result = status, mdl.objective, mdl.solution
        except BaseException as exc:  # handed to the round waiting for it
            half.error = exc
        finally:
            half.done.set()

    def _advance(
        self,
        mdl: BuiltModel,
        theta: np.ndarray,
        seq: _Sequence,
        start: TouchdownState,
        incumbent: float | None,
        bar: _Bar,
    ) -> tuple[Plan | None, bool, int, bool]:
        """After a solved round of ``seq``: its plan, or (where the checks add rows) the next
        rounds tried as repairs at the same flight times while they stay exact.

        Returns the plan (None: a full round is needed), whether it is the sequence's optimum
        (else a plan of a repair above the bound: an incumbent, the sequence stays open), the
        number of repair solves, and whether the model holds a feasible point of the next
        full round (a failed repair's) to start it from. No repair once the sequence's bound
        reaches the ``bar`` (another sequence's plan is as good). A repair above the bound
        whose plan the check rejects is tried again with the rows it added, up to
        ``repair_retries`` times (an LP or a few each, against a full round)."""
        plan = self._round_plan(mdl, seq, start)
        solves = retries = 0
        optimum = True  # the model's last solution is the optimum of seq's last round
        while plan is None and self.config.repair and seq.rounds < self.config.max_rounds:
            if seq.bound >= bar.value:
                return None, False, solves, False
            t0 = time.perf_counter()
            # the last solution, a round's optimum, is the next round's optimum when it meets
            # the rows the check added (it may switch on rows that do not cut it off, such as a
            # candidate's cell hull where Ω is left): no solve, the next level follows
            kept = optimum and self._meets_rows(mdl, theta, seq)
            outcome, how = ("kept", "") if kept else self._repair(mdl, theta, seq, incumbent)
            solves += not kept
            if outcome in ("none", "point"):
                return None, False, solves, outcome == "point"
            exact = outcome in ("exact", "kept")
            seq.rounds += exact
            _log.info(
                "%s, segments %s, %s: %.4f N s %s (%.2f s)", self._what(mdl),
                self._label(mdl, seq), f"round {seq.rounds}" if exact else "repair",
                mdl.objective,
                "kept (it meets the new rows)" if kept else f"at the same flight times ({how})",
                time.perf_counter() - t0,
            )  # fmt: skip
            plan = self._round_plan(mdl, seq, start)
            if not exact:
                if plan is not None or retries == self.config.repair_retries:
                    return plan, False, solves, False
                retries += 1
            optimum = exact
        return plan, plan is not None, solves, False

    def _repair(
        self, mdl: BuiltModel, theta: np.ndarray, seq: _Sequence, incumbent: float | None
    ) -> tuple[str, str]:
        """Solve the next round of ``seq`` with the flight times of its last solution fixed
        (only the cell binaries of the exact samples stay free: a small MILP). The rows added
        since only raise the optimum, so a repair within ``mip_gap`` of the last optimum (the
        sequence's bound) is that round's optimum: ``"exact"``; one above it, within
        ``repair_window`` of the bound and below the ``incumbent``, is a feasible point of that
        round: ``"feasible"`` (the window is the repair's cutoff: a repair that cannot reach
        it ends fast). Otherwise ``"point"`` when the solver still returned a feasible point
        (above the window; the model keeps it as the next full round's warm start), else
        ``"none"`` (the model keeps the last solution).

        The LPs of :meth:`_cell_fixings` come first (HiGHS): one within ``mip_gap`` of the
        bound is ``"exact"`` without the MILP (whose presolve and root take 0.04-0.06 s on
        paper-2's rounds, an LP 5-10 ms), and the best of them below the window and the
        incumbent is ``"feasible"`` without it too (the full round follows either way: on the
        benchmark terrains and 50 suite terrains, 16 such MILPs all ended at the LP's value).
        Otherwise the best LP starts the MILP, and is the ``"point"`` when the MILP finds
        nothing below its cutoff. Returns the outcome and how it was found ("LP" or
        "MILP")."""
        cfg = self.config
        flights = np.argmax(mdl.values()[mdl.cols["lambda"]], axis=1)
        saved = mdl.objective, mdl.solution
        self._set_theta(mdl, theta, seq, flights)
        window = seq.bound + max(cfg.repair_window, cfg.mip_gap) * abs(seq.bound)
        limit = window if incumbent is None else min(window, incumbent)
        exact = seq.bound + cfg.mip_gap * abs(seq.bound)
        rows = self._cut_rows(mdl, seq)
        best = None  # the LPs' best (objective, solution)
        if mdl.highs is not None and cfg.repair_lp_tries:
            for fixed in self._cell_fixings(mdl, seq, flights):
                status, value, x = mdl.highs.solve(
                    mdl.theta.value, solver_options(cfg), None, rows, fixed
                )
                if status == "optimal" and (best is None or value < best[0]):
                    best = value, x
                    if value <= exact:
                        mdl.objective, mdl.solution = best
                        return "exact", "LP"
            if best is not None:
                mdl.objective, mdl.solution = best  # the MILP's start, or a feasible point
                if best[0] < limit:
                    return "feasible", "LP"
        status = solve(mdl, cfg, limit, rows)
        value = mdl.objective
        if status == "optimal" and value < limit:
            return ("exact" if value <= exact else "feasible"), "MILP"
        if status in ("optimal", "feasible") and mdl.solution is not None:
            return "point", "MILP"
        if best is not None:  # above the cutoff: still a point of the next round
            mdl.objective, mdl.solution = best
            return "point", "LP"
        mdl.objective, mdl.solution = saved
        return "none", "MILP"

    def _cell_fixings(
        self, mdl: BuiltModel, seq: _Sequence, flights: np.ndarray
    ) -> list[np.ndarray]:
        """Values of every binary for a repair's LPs, near the model's last solution: the
        grid indices ``flights`` of the flight times, the segments of ``seq``, and for each
        exact sample one cell — the one it lies in and whose torque bound its F meets, else
        one of its ``repair_lp_cells`` nearest (by the depth outside the cell, m, plus the
        excess over the cell's torque polygon, normalised). At most ``repair_lp_tries``
        combinations, the nearest (least summed distance) first."""
        cfg = self.config
        values = mdl.values()
        base = np.zeros(mdl.data.n_binaries)
        base[mdl.cols["lambda"][np.arange(mdl.n_jumps), flights]] = 1.0
        if mdl.cols["xi"] is not None:
            base[mdl.cols["xi"][np.arange(mdl.n_jumps - 1), list(seq.segments)]] = 1.0
        p_all, f_all = values[mdl.cols["p"]], values[mdl.cols["F"]]
        choices = []
        for (idx, grp), columns in mdl.cells.items():
            if seq.exact[idx] == 0 or grp != self._point_group(mdl, values, idx):
                continue
            g = mdl.groups[grp]
            ranked = []
            for d, cell in enumerate(g.workspace.cells):
                outside = np.max(cell.a @ p_all[idx] - cell.b + seq.shrink[idx])
                c_mat, c0 = g.polygons[d]
                excess = np.max(c_mat @ f_all[idx] - c0 * seq.kappa[idx])
                ranked.append((max(float(outside), 0.0) + max(float(excess), 0.0), columns[d]))
            ranked.sort()
            choices.append(ranked[: 1 if ranked[0][0] <= TOL_CHECK else cfg.repair_lp_cells])
        fixings = []
        for combo in cheapest_combinations(choices, cfg.repair_lp_tries):
            fixed = base.copy()
            fixed[[col for _, col in combo]] = 1.0
            fixings.append(fixed)
        return fixings

    def _meets_rows(self, mdl: BuiltModel, theta: np.ndarray, seq: _Sequence) -> bool:
        """Whether the model's last solution meets every row of ``seq``'s next round."""
        self._set_theta(mdl, theta, seq)
        rows = self._cut_rows(mdl, seq)
        return mdl.data.satisfies(mdl.values(), mdl.theta.value, rows, TOL_SOLVER)

    def _below(self, bound: float, incumbent: float | None) -> bool:
        """Whether a sequence with this lower ``bound`` can still beat the ``incumbent`` (by
        more than the MIP gap); always with no incumbent."""
        return incumbent is None or bound < incumbent * (1 - self.config.mip_gap)

    @staticmethod
    def _what(mdl: BuiltModel) -> str:
        """The model, for the log: "2 jump(s)", or "take-off" (:meth:`takes_off`)."""
        return f"{mdl.n_jumps} jump(s)" if mdl.to_goal else "take-off"

    @staticmethod
    def _label(mdl: BuiltModel, seq: _Sequence) -> list[int]:
        """The segment indices of ``seq``'s intermediate footholds, for the log."""
        return [mdl.segment_ids[i] for i in seq.segments]

    def _set_theta(
        self, mdl: BuiltModel, theta: np.ndarray, seq: _Sequence, flights: np.ndarray | None = None
    ) -> None:
        """θ of one round of ``seq``: its sample levels, torque scales, shrinks and segments,
        and, for a repair, the flight-time grid index of each jump."""
        sl = mdl.theta_slices
        theta[sl["hull_off"]] = 1.0 - seq.hull
        theta[sl["exact_off"]] = 1.0 - seq.exact
        polygon = self.config.torque_model == "polygon"
        theta[sl["kappa"]] = seq.kappa if polygon else seq.kappa**2
        theta[sl["shrink"]] = seq.shrink
        off = np.ones((mdl.n_jumps - 1, len(mdl.segment_ids)))
        off[np.arange(mdl.n_jumps - 1), list(seq.segments)] = 0.0
        theta[sl["segment_off"]] = off.ravel()
        lam_off = np.zeros((mdl.n_jumps, len(mdl.flight_times)))
        if flights is not None:
            lam_off[:] = 1.0
            lam_off[np.arange(mdl.n_jumps), flights] = 0.0
        theta[sl["flight_off"]] = lam_off.ravel()
        mdl.theta.value = theta.copy()  # cvxpy keeps the array: no sharing between workers

    def _why_infeasible(self, mdl: BuiltModel, theta, hull, exact, closed: list[_Sequence]) -> str:
        """Diagnosis when every foothold-segment sequence came out infeasible, by re-solving
        relaxed versions of the model with every sequence allowed (``hull`` and ``exact``: the
        sample levels each sequence started with): with every cell disjunction but the final
        touchdown's relaxed to the hull and without the refinement's rows
        (feasible: the cells with their torque rows, or the rows of the true torque and Ω, are
        the reason), then also with the torque bound lifted (κ = 10⁶; feasible: the torque
        limit, not the kinematics, is the reason)."""
        kappa = min(float(q.kappa.min()) for q in closed)
        if kappa < 1.0:
            return (
                "torque limits (the true-torque refinement tightened the bound to "
                f"{kappa:.2f} τ_max at some samples)"
            )
        relaxed = theta.copy()
        relaxed[mdl.theta_slices["kappa"]] = 1.0
        relaxed[mdl.theta_slices["segment_off"]] = 0.0
        relaxed[mdl.theta_slices["shrink"]] = 0.0
        relaxed[mdl.theta_slices["hull_off"]] = 1.0 - hull
        sl = mdl.theta_slices["exact_off"]
        relaxed[sl.start : sl.stop - 1] = 1.0
        cells = any((q.exact > exact).any() for q in closed)  # exact cells the search added
        added = {c.column for q in closed for c in q.cuts}
        reasons = [
            name
            for name, found in (("torque limits", "F" in added), ("the workspace Ω", "p" in added))
            if found or cells
        ]
        if reasons and self._feasible(mdl, relaxed):
            return " or ".join(reasons)
        relaxed[mdl.theta_slices["kappa"]] = 1e6
        if self._feasible(mdl, relaxed):
            return "torque limits (even standing at the landing needs more than τ_max)"
        return "goal out of reach (kinematics, friction)"

    def _feasible(self, mdl: BuiltModel, theta: np.ndarray) -> bool:
        """Diagnosis only: is the model feasible with this θ?"""
        mdl.theta.value = theta
        status = solve(mdl, self.config)
        return status in ("optimal", "feasible")

    def _point_slope(self, mdl: BuiltModel, values: np.ndarray, idx: int) -> float:
        return mdl.groups[self._point_group(mdl, values, idx)].slope_rad

    def _point_group(self, mdl: BuiltModel, values: np.ndarray, idx: int) -> int:
        pt = mdl.points[idx]
        if len(pt.groups) == 1:
            return pt.groups[0]
        xi = values[mdl.cols["xi"]][pt.jump - 1]
        seg = mdl.segment_ids[int(np.argmax(xi))]
        return self._group_of[round(self.terrain.slope_angle(seg), SLOPE_DECIMALS)]

    def _check_samples(self, mdl: BuiltModel, values, seq: _Sequence) -> bool:
        """Relax-and-check of a solved round. Each used sample of the paper's (the ``n_t``)
        outside its cells' model (in no cell whose X_d bound it meets) gets its exact cells;
        each used refinement candidate outside Ω gets rows of Ω's boundary, and one whose true
        torque exceeds κ true-torque rows, both at its configuration. Returns whether anything
        was added."""
        hull, exact, kappa = seq.hull, seq.exact, seq.kappa
        p_all = values[mdl.cols["p"]]
        f_all = values[mdl.cols["F"]]
        r = self.config.refinement(mdl.n_jumps)
        changed = False
        for idx, pt in enumerate(mdl.points):
            if hull[idx] == 0:
                continue
            grp = mdl.groups[self._point_group(mdl, values, idx)]
            p, force = p_all[idx], f_all[idx]
            if pt.jump < mdl.n_jumps and pt.candidate % r:  # a refinement candidate
                slope = grp.slope_rad
                if workspace_margin(self.robot, p, slope) < TOL_REFINE:
                    changed |= self._add_workspace_cut(seq, idx, p, slope, self.config.cell_shrink)
                elif stance_torque_ratio(self.robot, p, force, slope) > kappa[idx] - TOL_REFINE:
                    changed |= self._add_torque_cut(seq, idx, p, slope)
            elif exact[idx] == 0 and not any(
                self._torque_ok(grp, d, force, kappa[idx])
                for d in grp.workspace.cell_of(p, TOL_CHECK)
            ):
                exact[idx] = 1.0
                changed = True
        return changed

    def _add_torque_cut(self, seq: _Sequence, idx: int, p: np.ndarray, slope: float) -> bool:
        """True-torque rows ±G F ≤ κ for sample ``idx`` at CoM offset ``p`` (m), G = Jᵀ/τ_max
        there (IK), unless it has them at that configuration; none outside Ω (the workspace
        check adds its rows first). Returns whether rows were added."""
        if workspace_margin(self.robot, p, slope) < TOL_REFINE:
            return False
        g = com_jacobian(self.robot, p, slope).T / self.robot.tau_max[:, None]
        a = np.vstack([g, -g])
        if any(c.sample == idx and c.column == "F" and np.allclose(c.a, a) for c in seq.cuts):
            return False
        seq.cuts.append(_Cut(idx, "F", a, np.ones(len(a))))
        return True

    def _add_workspace_cut(
        self, seq: _Sequence, idx: int, p: np.ndarray, slope: float, inset: float
    ) -> bool:
        """Rows keeping sample ``idx``'s CoM offset ``inset`` (m) inside each row of Ω that
        ``p`` (m) violates (:func:`planners.miqcp.workspace.boundary_rows`). Returns whether
        rows were added."""
        a, b = boundary_rows(self.robot, slope, p, inset)
        if not len(b):
            return False
        seq.cuts.append(_Cut(idx, "p", a, b))
        return True

    def _cut_rows(self, mdl: BuiltModel, seq: _Sequence) -> tuple[sp.csr_matrix, np.ndarray]:
        """(A, u) of ``seq``'s cuts over the stacked x (torque rows scaled by κ)."""
        n_x = mdl.data.n_binaries + len(mdl.data.lb)
        if not seq.cuts:
            return sp.csr_matrix((0, n_x)), np.zeros(0)
        a = np.concatenate([c.a for c in seq.cuts])
        cols = np.concatenate(
            [np.tile(mdl.cols[c.column][c.sample], (len(c.b), 1)) for c in seq.cuts]
        )
        upper = np.concatenate(
            [seq.kappa[c.sample] * c.b - CUT_SLACK if c.column == "F" else c.b for c in seq.cuts]
        )
        matrix = sp.csr_matrix(
            (a.ravel(), (np.repeat(np.arange(len(a)), 2), cols.ravel())), shape=(len(a), n_x)
        )
        return matrix, upper

    def _torque_ok(self, grp: SlopeGroup, d: int, force: np.ndarray, kappa: float) -> bool:
        """Whether ``force`` meets cell ``d``'s torque bound (polygon or ellipse) scaled by κ."""
        if self.config.torque_model == "polygon":
            c_mat, c0 = grp.polygons[d]
            return bool(np.all(c_mat @ force <= c0 * kappa + TOL_CHECK))
        return float(force @ grp.x[d] @ force) <= kappa**2 + TOL_CHECK

    def _refine(self, mdl: BuiltModel, plan: Plan, seq: _Sequence, values) -> bool:
        """Dense true-torque and Ω check of ``plan`` (the round's solution ``values``); enforce
        or tighten the samples next to violations.

        Returns whether anything changed (then the model is re-solved)."""
        cfg = self.config
        nc = cfg.n_candidates(mdl.n_jumps)
        index = {(pt.jump, pt.candidate): i for i, pt in enumerate(mdl.points)}
        changed = False
        hull0, exact0 = seq.hull.copy(), seq.exact.copy()
        r = cfg.refinement(mdl.n_jumps)
        candidate = [pt.jump < mdl.n_jumps and pt.candidate % r != 0 for pt in mdl.points]
        excess: dict[int, float] = {}
        depth: dict[int, tuple[float, np.ndarray, float]] = {}  # worst (depth, p there, slope)
        for j, jump in enumerate(plan.jumps):
            times = np.linspace(0, jump.stance_time, cfg.dense_check)
            p, _, f = stance_profile(self.robot, jump, times)
            rel = p - np.array(jump.foothold)
            slope = self.terrain.slope_angle(jump.segment)
            margin = workspace_margin(self.robot, rel, slope)
            outside = margin < TOL_REFINE
            ratio = np.zeros(len(times))
            if (~outside).any():
                ratio[~outside] = stance_torque_ratio(self.robot, rel[~outside], f[~outside], slope)
            over = ratio > 1.0 - TOL_REFINE
            for k in np.flatnonzero(outside | over):
                phase = times[k] / jump.stance_time * (nc - 1)
                near = sorted({int(np.floor(phase)), int(np.ceil(phase))})
                near = [index[(j, c)] for c in near if 0 <= c < nc]
                near = [i for i in near if i != START_SAMPLE]  # fixed by the start
                # one level up per round (levels as they were when the round started): unused
                # candidates get their workspace rows; around a torque excess, used samples get
                # true-torque rows; outside Ω, their exact cells
                new_hull = [i for i in near if hull0[i] == 0]
                new_exact = [i for i in near if exact0[i] == 0 and not candidate[i]]
                if new_hull:
                    seq.hull[new_hull] = 1.0
                    changed = True
                elif over[k]:
                    for i in near:
                        excess[i] = max(excess.get(i, 0.0), float(ratio[k]))
                elif new_exact:
                    seq.exact[new_exact] = 1.0
                    changed = True
                else:
                    for i in near:
                        d = TOL_REFINE - float(margin[k])
                        if d > depth.get(i, (0.0,))[0]:
                            depth[i] = (d, rel[k], slope)
        # used samples next to a torque excess: true-torque rows at each one's configuration
        # (unless it has them there), with its bound lowered by the worst excess and a margin
        # (the rows hold at the samples, the excess is between them); used samples still next
        # to a point outside Ω, where the path bulges out between them: candidates get rows of
        # the boundary crossed there, that far inside; the paper's samples' cells shrink
        p_all = values[mdl.cols["p"]]
        for i, worst in excess.items():
            self._add_torque_cut(seq, i, p_all[i], self._point_slope(mdl, values, i))
            seq.kappa[i] *= cfg.torque_tighten / max(worst, 1.0)
        for i, (worst, at, slope) in depth.items():
            if candidate[i]:  # rows of the boundary crossed there, that far inside
                changed |= self._add_workspace_cut(seq, i, at, slope, worst + cfg.cell_shrink)
            else:
                seq.shrink[i] += worst + cfg.cell_shrink
                changed = True
        return changed or bool(excess)

    # -- results ------------------------------------------------------------------------------

    def _base(self, status, build, solve_s, rounds, mdl, message="", objective=None, **kw):
        stats = {
            **mdl.stats,
            "mip_gap_tol": self.config.mip_gap,
            "rounds": rounds,
            "message": message,
            "n_jumps": mdl.n_jumps,
        }
        return Plan(
            status,
            self.config.solver,
            solve_s,
            build,
            objective,
            to_dict(self.robot),
            self.terrain.to_dict(),
            stats=stats,
            **kw,
        )

    def _extract(self, mdl: BuiltModel, values, start: TouchdownState, build, solve_s, rounds):
        """Rebuild the plan by forward integration of the solved GRF and flight times."""
        robot, terrain = self.robot, self.terrain
        ax = values[mdl.cols["grf_x"]]
        az = np.maximum(values[mdl.cols["grf_z"]], 0.0)
        feet = values[mdl.cols["feet"]]
        t_flt = mdl.flight_times[np.argmax(values[mdl.cols["lambda"]], axis=1)]
        segs = [start.segment]
        for j in range(1, mdl.n_jumps):
            segs.append(mdl.segment_ids[int(np.argmax(values[mdl.cols["xi"]][j - 1]))])
        segs.append(terrain.goal_segment)
        footholds = [np.array(start.foothold)]
        for j in range(mdl.n_jumps):
            if not mdl.to_goal:  # a take-off model lands anywhere (its plan is never returned)
                footholds.append(feet[j])
                continue
            seg = terrain.segments[segs[j + 1]]
            lo, hi = seg.x0, seg.x1
            if j == mdl.n_jumps - 1:  # the goal's part the builder's rows allow
                goal_lo, goal_hi = goal_footholds(terrain, self.config)
                lo, hi = max(lo, goal_lo), min(hi, goal_hi)
            # the rows hold the foothold there; this takes off the solver's tolerance (a final
            # foothold 2e-16 m short of the goal's start was not "in the goal")
            x = float(np.clip(feet[j, 0], lo, hi))
            footholds.append(np.array([x, seg.height_at(x)]))
        com, vel = np.array(start.com), np.array(start.com_vel)
        jumps = []
        ts = robot.stance_time
        for j in range(mdl.n_jumps):
            gx = (0.0, *map(float, ax[j]), 0.0)
            gz = (robot.weight, *map(float, az[j]), 0.0)
            proto = PlanJump(
                segs[j], tuple(footholds[j]), ts, tuple(com), tuple(vel), gx, gz,
                (0.0, 0.0), (0.0, 0.0), 0.0, (0.0, 0.0),
            )  # fmt: skip
            p, v, _ = stance_profile(robot, proto, np.array([ts]))
            tf = float(t_flt[j])
            land = p[0] + v[0] * tf - np.array([0.0, GRAVITY * tf**2 / 2])
            jumps.append(
                PlanJump(
                    segs[j],
                    tuple(map(float, footholds[j])),
                    ts,
                    tuple(map(float, com)),
                    tuple(map(float, vel)),
                    gx,
                    gz,
                    tuple(map(float, p[0])),
                    tuple(map(float, v[0])),
                    tf,
                    tuple(map(float, land)),
                )
            )
            com, vel = land, v[0] - np.array([0.0, GRAVITY * tf])
        final = {"segment": segs[-1], "foothold": [float(v) for v in footholds[-1]]}
        status = "optimal"
        objective = mdl.objective
        return self._base(
            status, build, solve_s, rounds, mdl, objective=objective, jumps=tuple(jumps),
            final=final,
        )  # fmt: skip


def planner_for(robot: RobotParams, terrain: Terrain, **overrides) -> MiqcpPlanner:
    """Shortcut: a planner with the default config and ``overrides`` applied."""
    return MiqcpPlanner(robot, terrain, load_planner_config(overrides=overrides or None))


__all__ = ["MiqcpPlanner", "planner_for"]
