"""``NlpPlanner``: the paper's canonical NLP (Sec. IV-C) from one of three initial guesses,
its point turned into a :class:`planners.plan.Plan` and judged by
:func:`planners.plan_check.check_plan` like every MIQCP plan.

A plan's ``stats.nlp_status`` is a :class:`planners.status.NlpStatus`:

* ``local_optimum`` — IPOPT converged and the plan passes ``check_plan``: status ``feasible``
  (a local optimum, no proof of a global one);
* ``check_failed`` — IPOPT converged, but the plan breaks a true limit between the samples or a
  foothold is off the real terrain (the smooth ground differs near edges and over gaps): status
  ``error``, the jumps kept (to draw), ``stats.check_violations`` saying which;
* ``infeasible`` — IPOPT converged to a point of local infeasibility (not a proof that no plan
  exists): status ``infeasible``;
* ``ipopt_failed`` — IPOPT stopped otherwise (iteration or time limit: status ``time_limit``;
  restoration failure, an evaluation error, ...: status ``error``), its reason in the message;
* ``no_warm_start`` — init ``miqcp`` and the MIQCP has no plan to start from: status
  ``infeasible`` with the MIQCP's message.
"""

from __future__ import annotations

import dataclasses
import math

from leg_env.action import ActionBounds, load_action_bounds
from leg_env.config import to_dict
from leg_env.robot import RobotParams
from leg_env.terrain import Terrain
from planners.miqcp import MiqcpPlanner
from planners.nlp.config import NlpConfig, load_nlp_config
from planners.nlp.initial import INITS, heuristic_guess, plan_guess, zeros_guess
from planners.nlp.program import NlpSolution, solve_nlp
from planners.nlp.terrain import SmoothTerrain
from planners.plan import Plan, PlanStats, TouchdownState, integrate_jumps
from planners.plan_check import check_plan
from planners.status import NlpStatus, PlanStatus

SOLVER = "IPOPT"
TIME_LIMITS = (
    "Maximum_Iterations_Exceeded",
    "Maximum_CpuTime_Exceeded",
    "Maximum_WallTime_Exceeded",
)
"""IPOPT return statuses of a run stopped by a limit (plan status ``time_limit``)."""


def impulse(plan: Plan) -> float:
    """The MIQCP's objective of a plan's coefficients (N s): the sum of its jumps'
    :attr:`planners.plan.PlanJump.impulse`."""
    return float(sum(j.impulse for j in plan.jumps))


class NlpPlanner:
    """Plans N jumps to the goal of ``terrain`` with the NLP from one initialization.

    Args:
        robot: the leg.
        terrain: the ground, goal and start.
        init: ``zeros``, ``heuristic`` or ``miqcp`` (:data:`planners.nlp.initial.INITS`).
        config: default ``configs/planner/nlp.yaml``.
        bounds: the env's action box; default ``configs/env/action.yaml``.
        stand_height: CoM height (m) above the foot of the at-rest start; needed only by
            :meth:`plan` without a ``start``.
    """

    def __init__(
        self,
        robot: RobotParams,
        terrain: Terrain,
        init: str = "heuristic",
        config: NlpConfig | None = None,
        bounds: ActionBounds | None = None,
        stand_height: float | None = None,
    ) -> None:
        if init not in INITS:
            raise ValueError(f"init: expected one of {list(INITS)}, found {init!r}")
        self.robot, self.terrain, self.init = robot, terrain, init
        self.config = config or load_nlp_config()
        self.miqcp_config = self.config.miqcp()
        self.bounds = bounds or load_action_bounds()
        self.stand_height = stand_height
        self.ground = SmoothTerrain(terrain, self.config)
        self._miqcp: MiqcpPlanner | None = None

    def miqcp(self) -> MiqcpPlanner:
        """The MIQCP planner of the warm start (``miqcp_config`` with ``miqcp_overrides``)."""
        if self._miqcp is None:
            self._miqcp = MiqcpPlanner(
                self.robot, self.terrain, self.miqcp_config, self.bounds, self.stand_height
            )
        return self._miqcp

    def plan(
        self, start: TouchdownState | None = None, n_jumps: int | None = None, explain: bool = True
    ) -> Plan:
        """A plan from ``start`` (default: at rest on ``terrain.start``) with ``n_jumps``
        jumps; None: fewest jumps, 1..``max_jumps`` (init ``miqcp``: the MIQCP's count), the
        first whose plan passes ``check_plan``, else the last count's plan. ``explain`` is
        accepted for :class:`planners.policy.PlannerPolicy` (the messages are always made)."""
        if start is None:
            if self.stand_height is None:
                raise ValueError("start: None needs the planner's stand_height (m), which is None")
            start = TouchdownState.at_rest(self.terrain, self.stand_height)
        if n_jumps is not None and not 1 <= n_jumps <= self.miqcp_config.jump_limit:
            raise ValueError(
                f"n_jumps must be in [1, {self.miqcp_config.jump_limit}], found {n_jumps}"
            )
        if self.init == "miqcp":
            return self._warm(start, n_jumps)
        counts = [n_jumps] if n_jumps is not None else range(1, self.config.max_jumps + 1)
        tried: list[Plan] = []
        for n in counts:
            guess = zeros_guess(n) if self.init == "zeros" else self._heuristic(start, n)
            tried.append(self._solve(start, guess))
            if tried[-1].feasible:
                break
        return self._summary(tried)

    def takes_off(self, start: TouchdownState) -> bool:
        """Always True: a local method proves no absence of a take-off, so
        :class:`planners.policy.PlannerPolicy` may always try one jump more."""
        return True

    def _heuristic(self, start: TouchdownState, n: int):
        return heuristic_guess(self.robot, self.ground, self.config, self.bounds, start, n)

    def _warm(self, start: TouchdownState, n_jumps: int | None) -> Plan:
        """The NLP from the MIQCP's plan (its time in ``stats.init_time_s``)."""
        warm = self.miqcp().plan(start, n_jumps, explain=False)
        init_s = warm.solve_time_s + warm.build_time_s
        if not warm.feasible:
            stats = PlanStats(
                nlp_status=NlpStatus.NO_WARM_START, init=self.init, init_time_s=init_s
            )
            why = f"no MIQCP plan to start from ({warm.status}: {warm.message})"
            return self._no_plan(stats, why)
        plan = self._solve(start, plan_guess(warm))
        stats = dataclasses.replace(plan.stats, init_time_s=init_s, init_objective=warm.objective)
        return dataclasses.replace(plan, stats=stats)

    def _no_plan(
        self, stats: PlanStats, message: str, status: PlanStatus = PlanStatus.INFEASIBLE
    ) -> Plan:
        """A plan without jumps: ``status`` and why (``message``)."""
        return Plan.without_jumps(
            solver=SOLVER,
            robot=to_dict(self.robot),
            terrain=self.terrain.to_dict(),
            message=message,
            status=status,
            stats=stats,
        )

    def _solve(self, start: TouchdownState, guess) -> Plan:
        sol = solve_nlp(
            self.robot, self.ground, self.config, self.miqcp_config, self.bounds, start, guess
        )
        infeasible = sol.return_status == "Infeasible_Problem_Detected"
        failed = NlpStatus.INFEASIBLE if infeasible else NlpStatus.IPOPT_FAILED
        stats = PlanStats(
            init=self.init,
            n_jumps=guess.n_jumps,
            nlp_status=None if sol.converged else failed,  # a converged one's: check_plan's
            ipopt_status=sol.return_status,
            iterations=sol.iterations,
            cost=sol.cost,
            edge_penalty=sol.edge_penalty,
        )
        if not sol.converged:
            what = "converged to a point of local infeasibility" if infeasible else "failed"
            why = f"{guess.n_jumps} jump(s): IPOPT {what} ({sol.return_status})"
            if infeasible:
                status = PlanStatus.INFEASIBLE
            elif sol.return_status in TIME_LIMITS:
                status = PlanStatus.TIME_LIMIT
            else:
                status = PlanStatus.ERROR
            return dataclasses.replace(
                self._no_plan(stats, why, status),
                solve_time_s=sol.solve_s,
                build_time_s=sol.build_s,
            )
        plan = self._plan_of(start, sol, stats)
        chk = check_plan(
            dataclasses.replace(plan, status=PlanStatus.FEASIBLE),
            self.robot,
            self.terrain,
            self.bounds,
            start,
        )
        stats = dataclasses.replace(plan.stats, worst_torque_ratio=chk.worst_torque_ratio)
        if chk.ok:
            stats = dataclasses.replace(stats, nlp_status=NlpStatus.LOCAL_OPTIMUM)
            return dataclasses.replace(plan, status=PlanStatus.FEASIBLE, stats=stats)
        stats = dataclasses.replace(
            stats, nlp_status=NlpStatus.CHECK_FAILED, check_violations=chk.violations
        )
        message = (
            f"{guess.n_jumps} jump(s): IPOPT converged ({sol.return_status}) but the plan fails "
            f"check_plan: {chk.violations[0]}"
            + (f" (and {len(chk.violations) - 1} more)" if len(chk.violations) > 1 else "")
        )
        return dataclasses.replace(plan, message=message, stats=stats)

    def _plan_of(self, start: TouchdownState, sol: NlpSolution, stats: PlanStats) -> Plan:
        """The ``error``-status plan of IPOPT's point, integrated forward from ``start``;
        footholds on the smooth ground, each on the segment under it (-1 over a gap)."""
        pt, robot = sol.point, self.robot
        xs = [float(x) for x in pt.footholds_x]
        feet = [start.foothold] + [(x, float(self.ground.at(x)[0])) for x in xs]
        segs = [start.segment] + [self._segment(x) for x in xs]
        jumps = integrate_jumps(
            robot,
            start,
            segs[:-1],
            feet[:-1],
            [(0.0, *map(float, g), 0.0) for g in pt.grf_x],
            [(robot.weight, *map(float, g), 0.0) for g in pt.grf_z],
            [float(t) for t in pt.flight_times],
        )
        final = {"segment": segs[-1], "foothold": list(feet[-1])}
        plan = Plan(
            status=PlanStatus.ERROR,
            solver=SOLVER,
            solve_time_s=sol.solve_s,
            build_time_s=sol.build_s,
            objective=None,
            robot=to_dict(robot),
            terrain=self.terrain.to_dict(),
            jumps=jumps,
            final=final,
            stats=stats,
        )
        return dataclasses.replace(plan, objective=impulse(plan))

    def _segment(self, x: float) -> int:
        i = self.terrain.segment_at(x)
        return -1 if i is None else i

    def _summary(self, tried: list[Plan]) -> Plan:
        """The last plan tried, its times the sum over the counts tried, and the message
        naming each failed count's outcome."""
        last = tried[-1]
        solve = math.fsum(p.solve_time_s for p in tried)
        build = math.fsum(p.build_time_s for p in tried)
        message = last.message
        if len(tried) > 1 and not last.feasible:
            message = "; ".join(p.message for p in tried)
        return dataclasses.replace(last, solve_time_s=solve, build_time_s=build, message=message)


__all__ = ["NlpPlanner", "impulse"]
