"""``MiqcpPlanner``: the paper's MIQCP (Sec. II) with relax-and-check and torque refinement.

One call of :meth:`MiqcpPlanner.plan` for N jumps:

1. **search** (McCormick model): the cell disjunction is relaxed to the hull of the cells at the
   ``n_t`` samples; after each solve every sample is checked to lie in a cell whose torque
   constraint it meets, and the exact disjunction is switched on for those that fail — exact,
   since the reduced model relaxes the full one (issue 3, lesson a). An infeasible relaxation
   proves the N-jump problem infeasible.
2. **polish** (T_flt fixed at the search optimum): the same loop, so the flight is exact; then
   true torques and Ω are checked at ``dense_check`` instants per stance, and a violation
   switches on the nearest candidate sample (or, with none left, lowers the torque bound by
   ``torque_tighten``) until the plan passes. So a returned plan never exceeds τ_max.
3. the plan is rebuilt by forward integration and must pass :func:`planners.plan.check_plan`.

Models are built once per (N, start slope, kind) and re-solved with new Parameters.
"""

from __future__ import annotations

import math
import time

import cvxpy as cp
import numpy as np

from leg_env.action import ActionBounds, load_action_bounds
from leg_env.config import to_dict
from leg_env.robot import (
    GRAVITY,
    RobotParams,
    inverse_kinematics,
    joint_torques,
    torque_ratio,
    workspace_margin,
)
from leg_env.terrain import Terrain
from planners.miqcp.builder import (
    SLOPE_DECIMALS,
    BuiltModel,
    build_model,
    make_groups,
    slope_groups,
)
from planners.miqcp.config import PlannerConfig, load_planner_config
from planners.miqcp.solvers import check_solver, n_rows, solve
from planners.miqcp.torque import polygon_rows
from planners.plan import Plan, PlanJump, TouchdownState, check_plan, stance_profile

_STATUS = {
    cp.OPTIMAL: "optimal",
    cp.OPTIMAL_INACCURATE: "feasible",
    cp.INFEASIBLE: "infeasible",
    cp.INFEASIBLE_INACCURATE: "infeasible",
    cp.USER_LIMIT: "time_limit",
}
POLISH_SCALES = (1.0, 1.1, 0.9, 1.2, 0.8, 1.35, 0.7)
"""Factors on the search's flight times tried by the exact-flight polish, in order."""
TOL_CHECK = 1e-7
"""Slack (m, or normalised torque) accepted when testing a sample against a cell."""


class MiqcpPlanner:
    """Plans N jumps to the goal of ``terrain`` (see the module docstring for the method).

    Args:
        robot: the leg.
        terrain: the ground, goal and start.
        config: resolutions and solver; default ``configs/planner/miqcp.yaml``.
        bounds: the env's action box; default ``configs/env/action.yaml``.
    """

    def __init__(
        self,
        robot: RobotParams,
        terrain: Terrain,
        config: PlannerConfig | None = None,
        bounds: ActionBounds | None = None,
    ) -> None:
        self.robot = robot
        self.terrain = terrain
        self.config = config or load_planner_config()
        self.bounds = bounds or load_action_bounds()
        check_solver(self.config.solver)
        t0 = time.perf_counter()
        self.groups = make_groups(robot, terrain, self.config)
        self._setup_time_s = time.perf_counter() - t0
        self._models: dict[tuple[int, int, str], BuiltModel] = {}
        self._group_of = slope_groups(robot, terrain, self.config)

    # -- models -------------------------------------------------------------------------------

    def model(self, n_jumps: int, start_group: int, kind: str) -> BuiltModel:
        """The built (and compiled) model of this structure, built on first use."""
        key = (n_jumps, start_group, kind)
        if key not in self._models:
            t0 = time.perf_counter()
            mdl = build_model(
                self.robot,
                self.terrain,
                self.config,
                self.bounds,
                self.groups,
                n_jumps,
                start_group,
                kind,
            )
            self._defaults(mdl)
            mdl.problem.get_problem_data(self.config.solver, enforce_dpp=True)
            mdl.build_time_s = time.perf_counter() - t0
            prob = mdl.problem
            mdl.stats = {
                "n_variables": int(sum(v.size for v in prob.variables())),
                "n_binaries": mdl.n_binaries,
                "n_constraints": n_rows(prob),
            }
            self._models[key] = mdl
        return self._models[key]

    def _defaults(self, mdl: BuiltModel) -> None:
        for p in mdl.params.values():
            p.value = np.zeros(p.shape) if p.shape else 1.0
        mdl.params["flight_time"].value if "flight_time" in mdl.params else None
        if "flight_time" in mdl.params:
            t = np.full(mdl.n_jumps, self.config.flight_time[0])
            mdl.params["flight_time"].value = t
            mdl.params["flight_time_sq"].value = t**2

    # -- planning -----------------------------------------------------------------------------

    def plan(self, start: TouchdownState | None = None, n_jumps: int | None = None) -> Plan:
        """Optimal plan from ``start`` (default: at rest on ``terrain.start``).

        Args:
            start: touchdown state of the first stance.
            n_jumps: number of jumps; None tries 1, 2, … ``max_jumps`` (fewest-jumps mode) and
                returns the first feasible plan.

        Returns:
            A :class:`Plan`; ``status == "infeasible"`` (no jumps, ``stats["message"]`` saying
            why) when no plan exists. A feasible plan has passed :func:`check_plan`.
        """
        cfg = self.config
        start = start or TouchdownState.at_rest(self.terrain, cfg.standing_height)
        if not 0 <= start.segment < len(self.terrain.segments):
            raise ValueError(f"start.segment: no segment {start.segment}")
        if n_jumps is not None and n_jumps < 1:
            raise ValueError(f"n_jumps must be >= 1, found {n_jumps}")
        counts = [n_jumps] if n_jumps is not None else list(range(1, cfg.max_jumps + 1))
        total_build = total_solve = 0.0
        messages = []
        result: Plan | None = None
        for n in counts:
            result = self._plan_n(start, n)
            total_build += result.build_time_s
            total_solve += result.solve_time_s
            if result.feasible:
                break
            messages.append(result.message)
        assert result is not None
        stats = dict(result.stats)
        if not result.feasible and len(counts) > 1:
            stats["message"] = f"no plan with 1 to {cfg.max_jumps} jumps: " + "; ".join(messages)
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

    def _plan_n(self, start: TouchdownState, n: int) -> Plan:
        cfg = self.config
        g0 = self._group_of[round(self.terrain.slope_angle(start.segment), SLOPE_DECIMALS)]
        build0 = sum(m.build_time_s for m in self._models.values())
        search = self.model(n, g0, "search")
        polish = self.model(n, g0, "polish")
        build = sum(m.build_time_s for m in self._models.values()) - build0
        solve_s = 0.0
        rounds = 0
        hull, exact = self._initial_switches(search)
        kappa = 1.0

        def run(mdl: BuiltModel) -> str:
            nonlocal solve_s, rounds
            mdl.params["start_com"].value = np.array(start.com)
            mdl.params["start_vel"].value = np.array(start.com_vel)
            mdl.params["start_foot"].value = np.array(start.foothold)
            mdl.params["hull_on"].value = hull
            mdl.params["exact_on"].value = exact
            mdl.params["kappa"].value = kappa
            mdl.params["kappa_sq"].value = kappa**2
            t0 = time.perf_counter()
            status = solve(mdl.problem, cfg)
            solve_s += time.perf_counter() - t0
            rounds += 1
            return _STATUS.get(status, "error")

        def stop(status: str, message: str) -> Plan:
            return self._empty(status, build, solve_s, rounds, search, message)

        # 1. search with McCormick flight, relax-and-check of the cells
        status, message = self._relax_check(search, run, hull, exact, kappa)
        if status != "ok":
            return stop(status, message.format(n=n))
        t_search = np.asarray(search.vars["flight_time"].value, dtype=float)
        # 2. polish with exact flight; relax-and-check, then dense refinement. The McCormick
        # error can make T_search itself infeasible; nearby flight times are tried in turn.
        scales = iter(POLISH_SCALES)
        scale = next(scales)
        while rounds < cfg.max_rounds:
            t_flt = np.clip(t_search * scale, *cfg.flight_time)
            polish.params["flight_time"].value = t_flt
            polish.params["flight_time_sq"].value = t_flt**2
            status, message = self._relax_check(polish, run, hull, exact, kappa)
            if status == "infeasible" and (scale := next(scales, None)) is not None:
                continue
            if status != "ok":
                return stop(
                    status,
                    f"{n} jump(s): the flight-time polish near T_flt="
                    f"{np.round(t_search, 3).tolist()} s failed ({message.format(n=n)})",
                )
            plan = self._extract(polish, start, build, solve_s, rounds)
            changed, kappa = self._refine(polish, plan, hull, exact, kappa)
            if not changed:
                chk = check_plan(plan, self.robot, self.terrain, self.bounds, start)
                if not chk.ok:
                    return stop("error", "plan failed check_plan: " + "; ".join(chk.violations))
                stats = dict(plan.stats, worst_torque_ratio=chk.worst_torque_ratio)
                return Plan(**{**plan.__dict__, "stats": stats})
        return stop("error", f"no torque-feasible plan after {cfg.max_rounds} rounds")

    def _initial_switches(self, mdl: BuiltModel) -> tuple[np.ndarray, np.ndarray]:
        r = self.config.refine_factor
        hull = np.array([1.0 if p.candidate % r == 0 else 0.0 for p in mdl.points])
        exact = np.zeros_like(hull) if self.config.relax_cells else hull.copy()
        return hull, exact

    def _relax_check(self, mdl, run, hull, exact, kappa) -> tuple[str, str]:
        """Solve; switch the exact disjunction on where a sample fails; repeat until none."""
        torque_on = exact.any()
        while True:
            status = run(mdl)
            if status == "infeasible":
                why = "torque limits" if torque_on else "goal out of reach (kinematics, friction)"
                return "infeasible", "{n} jump(s) infeasible: " + why
            if status not in ("optimal", "feasible"):
                return status, "{n} jump(s): solver returned " + status
            fails = self._failing_points(mdl, hull, exact, kappa)
            if not fails:
                return "ok", ""
            exact[fails] = 1.0
            torque_on = True
            if mdl.params["exact_on"].value is None:
                break
        return "ok", ""

    def _point_group(self, mdl: BuiltModel, idx: int) -> int:
        pt = mdl.points[idx]
        if len(pt.groups) == 1:
            return pt.groups[0]
        xi = np.asarray(mdl.vars["xi"].value)[pt.jump - 1]
        seg = mdl.segment_ids[int(np.argmax(xi))]
        return self._group_of[round(self.terrain.slope_angle(seg), SLOPE_DECIMALS)]

    def _failing_points(self, mdl, hull, exact, kappa) -> list[int]:
        p_all = np.asarray(mdl.vars["p"].value)
        f_all = np.asarray(mdl.vars["F"].value)
        fails = []
        for idx in range(len(mdl.points)):
            if hull[idx] == 0 or exact[idx] == 1:
                continue
            grp = mdl.groups[self._point_group(mdl, idx)]
            ok = False
            for d in grp.workspace.cell_of(p_all[idx], TOL_CHECK):
                ok = self._torque_ok(grp.x[d], f_all[idx], kappa)
                if ok:
                    break
            if not ok:
                fails.append(idx)
        return fails

    def _torque_ok(self, x: np.ndarray, force: np.ndarray, kappa: float) -> bool:
        if self.config.torque_model == "polygon":
            c_mat, c0 = polygon_rows(x, self.config.polygon_sides)
            return bool(np.all(c_mat @ force <= c0 * kappa + TOL_CHECK))
        return float(force @ x @ force) <= kappa**2 + TOL_CHECK

    def _refine(self, mdl, plan: Plan, hull, exact, kappa) -> tuple[bool, float]:
        """Dense true-torque and Ω check; switch on samples near violations."""
        cfg = self.config
        nc = cfg.n_candidates
        changed = False
        tighten = False
        for j, jump in enumerate(plan.jumps):
            times = np.linspace(0, jump.stance_time, cfg.dense_check)
            p, _, f = stance_profile(self.robot, jump, times)
            rel = p - np.array(jump.foothold)
            slope = self.terrain.slope_angle(jump.segment)
            margin = workspace_margin(self.robot, rel, slope)
            bad = margin < 0
            good = ~bad
            ratio = np.zeros(len(times))
            if good.any():
                q = inverse_kinematics(self.robot, -rel[good])
                ratio[good] = torque_ratio(self.robot, joint_torques(self.robot, q, f[good]))
            bad |= ratio > 1.0
            for k in np.flatnonzero(bad):
                cand = int(round(times[k] / jump.stance_time * (nc - 1)))
                idx = next(
                    i for i, pt in enumerate(mdl.points) if pt.jump == j and pt.candidate == cand
                )
                if hull[idx] == 0:
                    hull[idx] = 1.0
                    changed = True
                elif exact[idx] == 0:
                    exact[idx] = 1.0
                    changed = True
                else:
                    tighten = True
        if tighten and not changed:
            return True, kappa * cfg.torque_tighten
        return changed, kappa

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

    def _empty(self, status, build, solve_s, rounds, mdl, message) -> Plan:
        return self._base(status, build, solve_s, rounds, mdl, message)

    def _extract(self, mdl: BuiltModel, start: TouchdownState, build, solve_s, rounds) -> Plan:
        """Rebuild the plan by forward integration of the solved GRF and flight times."""
        robot, terrain = self.robot, self.terrain
        ax = np.asarray(mdl.vars["grf_x"].value)
        az = np.asarray(mdl.vars["grf_z"].value)
        az = np.maximum(az, 0.0)
        feet = np.asarray(mdl.vars["feet"].value)
        t_flt = np.asarray(mdl.params["flight_time"].value)
        xi = mdl.vars["xi"]
        segs = [start.segment]
        for j in range(1, mdl.n_jumps):
            segs.append(mdl.segment_ids[int(np.argmax(np.asarray(xi.value)[j - 1]))])
        segs.append(terrain.goal_segment)
        footholds = [np.array(start.foothold)]
        for j in range(mdl.n_jumps):
            seg = terrain.segments[segs[j + 1]]
            x = float(np.clip(feet[j, 0], seg.x0, seg.x1))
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
                )  # fmt: skip
            )
            com, vel = land, v[0] - np.array([0.0, GRAVITY * tf])
        final = {"segment": segs[-1], "foothold": [float(v) for v in footholds[-1]]}
        status = "optimal"
        objective = float(mdl.problem.value)
        return self._base(
            status, build, solve_s, rounds, mdl, objective=objective, jumps=tuple(jumps),
            final=final,
        )  # fmt: skip


def planner_for(robot: RobotParams, terrain: Terrain, **overrides) -> MiqcpPlanner:
    """Shortcut: a planner with the default config and ``overrides`` applied."""
    return MiqcpPlanner(robot, terrain, load_planner_config(overrides=overrides or None))


__all__ = ["MiqcpPlanner", "math", "planner_for"]
