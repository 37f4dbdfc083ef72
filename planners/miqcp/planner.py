"""``MiqcpPlanner``: the paper's MIQCP (Sec. II) with relax-and-check and torque refinement.

One call of :meth:`MiqcpPlanner.plan` for N jumps solves ONE model (:mod:`.builder`, its
constraint groups in :mod:`.groups`) again and again with a new θ (:mod:`.theta`), one
foothold-segment sequence at a time (:mod:`.search`). Each sequence's rounds (:mod:`.rounds`)
relax the cell disjunction and switch it on where the solution fails the check, refine the
true torque and Ω densely (:mod:`.refinement`), and try repairs first (:mod:`.repair`);
``workers`` threads solve sequences at once (:mod:`.parallel`). A plan is rebuilt by forward
integration (:mod:`.extract`) and must pass :func:`planners.plan_check.check_plan`; without one,
:mod:`.diagnose` says why. The method: ``docs/planner.md``.

Models are built once per (N, start slope) and solved again with a new θ (touchdown state,
switches, torque scales, sequence): replanning from a moving state does not rebuild. With a
``flight`` model (a robot whose flight is not ballistic) each jump count is solved again with
the flights' shifts until they agree with the model (:mod:`.flight_model`).
"""

from __future__ import annotations

import dataclasses
import math
import time
from collections.abc import Callable

import numpy as np

from leg_env.action import ActionBounds, load_action_bounds
from leg_env.config import to_dict
from leg_env.robot import RobotParams
from leg_env.terrain import Terrain
from planners.miqcp.builder import build_model
from planners.miqcp.config import PlannerConfig, load_planner_config
from planners.miqcp.diagnose import start_problem
from planners.miqcp.flight_model import FlightModel, next_shift, plan_shift
from planners.miqcp.model import BuiltModel, make_slope_groups, slope_index
from planners.miqcp.problem import PlanningProblem
from planners.miqcp.search import Search
from planners.miqcp.session import SolverSession
from planners.miqcp.solvers import check_highs_options, check_solver
from planners.plan import Plan, PlanStats, TouchdownState
from planners.plan_check import TOL_SURFACE
from planners.status import PlanStatus


class ProblemTooLarge(ValueError):
    """The problem is beyond the configured size (``jump_limit``, ``max_sequences``)."""


class MiqcpPlanner:
    """Plans N jumps to the goal of ``terrain``.

    Args:
        robot: the leg.
        terrain: the ground, goal and start.
        config: resolutions, constraint groups and solver; default the bundled ``miqcp``.
        bounds: the env's action box; default ``configs/env/action.yaml``.
        stand_height: CoM height (m) above the foot of the at-rest start (the env's robot
            stands so); needed only by :meth:`plan` without a ``start``.
        flight: the robot's flight where it is not ballistic in the planar coordinates (the
            boom rig's, :meth:`leg_env.hardware.rig_io.RigIO.flight`); None: ballistic.
        refine: False plans on the program of the samples alone, without the dense
            refinement, so plans are not held to ``check_plan`` (its violations are in
            ``stats.check_violations``): the program whose optimum
            :func:`planners.miqcp.oracle.solve_oracle` proves in one MILP.
    """

    def __init__(
        self,
        robot: RobotParams,
        terrain: Terrain,
        config: PlannerConfig | None = None,
        bounds: ActionBounds | None = None,
        stand_height: float | None = None,
        flight: FlightModel | None = None,
        refine: bool = True,
    ) -> None:
        self.robot = robot
        self.flight = flight
        self.terrain = terrain
        self.config = config or load_planner_config()
        self.stand_height = stand_height
        self.bounds = bounds or load_action_bounds()
        check_solver(self.config.solver)
        check_highs_options(self.config)
        t0 = time.perf_counter()
        self.slope_groups = make_slope_groups(robot, terrain, self.config)
        self._setup_time_s = time.perf_counter() - t0
        self.problem = PlanningProblem(
            robot=robot,
            terrain=terrain,
            config=self.config,
            bounds=self.bounds,
            slope_groups=self.slope_groups,
            slope_index=slope_index(terrain),
            refine=refine,
        )
        self._models: dict[tuple[int, int, bool], BuiltModel] = {}
        self._sessions: dict[tuple[int, int, bool], list[SolverSession]] = {}

    def model(self, n_jumps: int, start_group: int, to_goal: bool = True) -> BuiltModel:
        """The built model of this structure, built on first use; ``to_goal=False``: the
        take-off model (see :func:`planners.miqcp.builder.build_model`)."""
        key = (n_jumps, start_group, to_goal)
        if key not in self._models:
            self._models[key] = build_model(
                self.robot,
                self.terrain,
                self.config,
                self.bounds,
                self.slope_groups,
                n_jumps,
                start_group,
                to_goal,
            )
        return self._models[key]

    def sessions(
        self, n_jumps: int, start_group: int, count: int, to_goal: bool = True
    ) -> list[SolverSession]:
        """``count`` solver sessions of the structure's model (one per worker; a session
        holds one solution), made on first use and kept, so each worker's first solve of a
        call starts from its last solution of the previous call."""
        key = (n_jumps, start_group, to_goal)
        sessions = self._sessions.setdefault(key, [])
        while len(sessions) < count:
            sessions.append(SolverSession(self.model(*key), self.config))
        return sessions[:count]

    def plan(
        self, start: TouchdownState | None = None, n_jumps: int | None = None, explain: bool = True
    ) -> Plan:
        """Optimal plan from ``start`` (default: at rest on ``terrain.start``, standing at
        ``stand_height``).

        Args:
            start: touchdown state of the first stance.
            n_jumps: number of jumps; None tries 1, 2, … ``max_jumps`` (fewest-jumps mode) and
                returns the first feasible plan. When 1 jump fails, the take-off model
                (:meth:`takes_off`) is solved first: without a take-off no count has a plan.
            explain: when there is no plan, say why in the message (relaxed models are solved
                again for it). The closed-loop policy, which only needs to know, turns it
                off; the message then says which jump counts failed, not why.

        Returns:
            A :class:`Plan`; status ``infeasible`` (no jumps, its ``message`` saying
            so, and why with ``explain``) when no plan exists. A feasible plan has passed
            :func:`check_plan`.

        Each worker's first solve starts from its last solution of the previous call. The
        optimum does not depend on it, but where several plans share it, which one is
        returned can depend on the calls before; the same calls in the same order give the
        same plans.
        """
        cfg = self.config
        if start is None:
            if self.stand_height is None:
                raise ValueError("start: None needs the planner's stand_height (m), which is None")
            start = TouchdownState.at_rest(self.terrain, self.stand_height)
        self._validate_start(start)
        if n_jumps is not None and n_jumps < 1:
            raise ValueError(f"n_jumps must be >= 1, found {n_jumps}")
        if n_jumps is not None and n_jumps > cfg.jump_limit:
            raise ProblemTooLarge(
                f"n_jumps {n_jumps} is beyond the configured size: jump_limit is {cfg.jump_limit}"
            )
        counts = [n_jumps] if n_jumps is not None else list(range(1, cfg.max_jumps + 1))
        if problem := start_problem(self.problem, start):
            return self._no_start(problem)
        return self._fewest(start, counts, explain)

    def _no_start(self, problem: str) -> Plan:
        """The plan of a start state that has none: ``infeasible``, ``problem`` saying why."""
        return Plan.without_jumps(
            solver=self.config.solver,
            robot=to_dict(self.robot),
            terrain=self.terrain.to_dict(),
            message=problem,
            stats=PlanStats(mip_gap_tol=self.config.mip_gap),
        )

    def _fewest(self, start: TouchdownState, counts: list[int], explain: bool) -> Plan:
        """The first of the jump ``counts`` with a plan, or the reasons none has one."""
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
                if no_takeoff := takeoff.status is PlanStatus.INFEASIBLE:  # proved, not timed out
                    break
        if result is None:  # counts is never empty
            raise RuntimeError("no jump count to try")
        message = result.message
        if not result.feasible:
            # diagnosed only now: fewest-jumps mode skips the diagnosis of the counts that a
            # larger one beats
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
            message = (
                f"no plan with 1 to {self.config.max_jumps} jumps: " + "; ".join(messages)
                if len(counts) > 1
                else messages[0]
            )
        return dataclasses.replace(
            result, solve_time_s=total_solve, build_time_s=total_build, message=message
        )

    def takes_off(self, start: TouchdownState) -> bool:
        """Whether some first stance from ``start`` takes off within the torque limits and Ω,
        to a landing anywhere: the take-off model (one jump, no row of the landing; the first
        jump of every plan from ``start`` is a point of it), with the relax-and-check and dense
        refinement of :meth:`plan`. Without one no number of jumps has a plan: fewest-jumps
        mode stops after one jump then, and :class:`planners.policy.PlannerPolicy` does not
        retry with one jump more."""
        self._validate_start(start)
        if start_problem(self.problem, start):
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

    def plan_sequence(
        self, start: TouchdownState, segments: tuple[int, ...], explain: bool = False
    ) -> Plan:
        """The optimal plan of ``len(segments) + 1`` jumps whose intermediate footholds lie
        on the terrain segments ``segments``, in order (one foothold sequence of the search, with
        its relax-and-check and dense refinement): :mod:`.whole_course` refines with it the sequence
        the one-MILP oracle chose. Not with a ``flight`` model."""
        if self.flight is not None:
            raise ValueError("flight: plan_sequence plans ballistic flights only")
        self._validate_start(start)
        n = len(segments) + 1
        if problem := start_problem(self.problem, start):
            return self._no_start(problem)
        g0 = self.problem.group_of_segment(start.segment)
        t_build = time.perf_counter()
        built = (n, g0, True) in self._models
        ids = self.model(n, g0).segment_ids
        build = 0.0 if built else time.perf_counter() - t_build
        missing = [s for s in segments if s not in ids]
        if missing:
            raise ValueError(f"segments: {missing} open no foothold (candidates are {ids})")
        only = (tuple(ids.index(s) for s in segments),)
        plan, why = Search(self.problem, self.sessions(n, g0, 1), start, build, only=only).run()
        if not plan.feasible and explain and why is not None:
            plan = dataclasses.replace(plan, message=why())
        return plan

    def _plan_n(
        self, start: TouchdownState, n: int, to_goal: bool = True
    ) -> tuple[Plan, Callable[[], str] | None]:
        """The optimal plan of ``n`` jumps, and, when there is none because every sequence is
        infeasible, the diagnosis saying why (to call only if that message is wanted).

        ``to_goal=False`` solves the take-off model instead (:meth:`takes_off`): its "plan"
        lands anywhere, is not checked by :func:`check_plan` (it has no goal) and is never
        returned; its first stance passed the dense refinement."""
        cfg = self.config
        g0 = self.problem.group_of_segment(start.segment)
        t_build = time.perf_counter()
        built = (n, g0, to_goal) in self._models
        mdl = self.model(n, g0, to_goal)
        n_seg = len(mdl.segment_ids)
        if n_seg ** (n - 1) > cfg.max_sequences:
            raise ProblemTooLarge(
                f"{n} jumps over {n_seg} standable segments open {n_seg} ** {n - 1} foothold "
                f"sequences, beyond the configured size: max_sequences is {cfg.max_sequences}"
            )
        sessions = self.sessions(n, g0, min(cfg.workers, n_seg ** (n - 1)), to_goal)
        build = 0.0 if built else time.perf_counter() - t_build
        if self.flight is None or not to_goal:  # a take-off model has no landing
            return Search(self.problem, sessions, start, build).run()
        return self._plan_agreeing_with_flight(start, sessions, build)

    def _plan_agreeing_with_flight(
        self, start: TouchdownState, sessions: list[SolverSession], build: float
    ) -> tuple[Plan, Callable[[], str] | None]:
        """The plan whose flights' shifts agree with the flight model: solved with no shift,
        then at its flight times with :func:`next_shift`'s shifts, until the model's shifts at
        a plan differ from those it was solved with by at most ``flight_model_tolerance``.
        ``stats`` get ``flight_model_iterations`` and ``flight_model_residual`` (that
        difference, m). Without such a plan in ``flight_model_iterations`` the jump count has
        none.

        The flight times stay the first plan's: a free flight time lets the shifted plans swap
        between take-offs of near-equal cost whose shifts differ, and a slower, higher take-off
        is one the model has not been measured on (``benchmarks/boom_flight.py``)."""
        cfg = self.config
        mdl = sessions[0].model
        layout = mdl.layout
        tried = [np.zeros((layout.n_jumps, layout.shift_width))]
        flown: list[np.ndarray] = []
        flights = None
        closest = math.inf
        solve_s = 0.0
        for k in range(1, cfg.flight_model_iterations + 1):
            plan, why = Search(self.problem, sessions, start, build, tried[-1], flights).run()
            solve_s += plan.solve_time_s
            if not plan.feasible:
                if k > 1:
                    note = "with the flight model's shifts at the first plan's flight times"
                    plan = dataclasses.replace(plan, message=f"{plan.message} ({note})")
                return dataclasses.replace(plan, solve_time_s=solve_s), why
            flown.append(plan_shift(plan, self.flight, cfg.clearance_fractions))
            residual = float(np.max(np.abs(flown[-1] - tried[-1])))
            if residual <= cfg.flight_model_tolerance:
                stats = dataclasses.replace(
                    plan.stats, flight_model_iterations=k, flight_model_residual=residual
                )
                return dataclasses.replace(plan, solve_time_s=solve_s, stats=stats), why
            closest = min(closest, residual)
            if flights is None:
                grid = mdl.flight_times
                flights = np.array(
                    [int(np.argmin(np.abs(grid - j.flight_time))) for j in plan.jumps]
                )
            tried.append(next_shift(tried, flown))
        message = (
            f"{layout.n_jumps} jump(s): no plan's flights agree with the flight model within "
            f"{cfg.flight_model_tolerance} m after {k} plan(s) (the closest is off by "
            f"{closest:.4f} m)"
        )
        stats = dataclasses.replace(
            plan.stats, flight_model_iterations=k, flight_model_residual=closest
        )
        no_plan = dataclasses.replace(
            plan,
            status=PlanStatus.INFEASIBLE,
            solve_time_s=solve_s,
            objective=None,
            jumps=(),
            final=None,
            message=message,
            stats=stats,
        )
        return no_plan, None


__all__ = ["MiqcpPlanner", "ProblemTooLarge"]
