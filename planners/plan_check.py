"""``check_plan``: a plan re-verified without the optimizer.

It integrates the point-mass dynamics from the GRF (:func:`planners.plan.stance_profile`, the
env's integrator), the flights in closed form (:func:`planners.plan.flight_arc`), and computes
true joint torques by inverse kinematics at dense instants of every stance. Each check names
the approximation of the planner it re-verifies.
"""

from __future__ import annotations

import functools
import math
from dataclasses import dataclass

import numpy as np

from leg_env.action import ActionBounds, load_action_bounds
from leg_env.bezier import GRF_ORDER
from leg_env.robot import RobotParams, stance_torque_ratio, workspace_margin
from leg_env.terrain import Terrain
from planners.plan import N_COEFFS, Plan, PlanJump, TouchdownState, stance_profile

TOL_STATE = 1e-6
"""m, m/s: integrated and planned states must agree to this (rounding only)."""
TOL_SURFACE = 1e-6
"""m: footholds on their segment line."""
TOL_WORKSPACE = 1e-7
"""m: workspace margin accepted as inside Ω."""
TOL_TORQUE = 1e-6
"""Accepted excess of the true torque ratio over 1."""
TOL_FORCE = 1e-6
"""N: friction-cone and unilateral slack."""


@dataclass(frozen=True)
class PlanCheck:
    """Result of :func:`check_plan`.

    Attributes:
        ok: no violation.
        violations: one line per violated check, naming the jump and the quantity.
        worst_torque_ratio: max over dense stance instants of max_i |τ_i|/τ_max,i.
        torque_ratio: per jump, the (times s, ratios) at the dense instants.
    """

    ok: bool
    violations: tuple[str, ...]
    worst_torque_ratio: float
    torque_ratio: tuple[tuple[np.ndarray, np.ndarray], ...] = ()


@functools.cache
def _dense_check() -> int:
    from planners.miqcp.config import load_planner_config  # the planner imports this module

    return load_planner_config().dense_check


def check_plan(
    plan: Plan,
    robot: RobotParams,
    terrain: Terrain,
    bounds: ActionBounds | None = None,
    start: TouchdownState | None = None,
    instants: int | None = None,
) -> PlanCheck:
    """Re-verify ``plan`` with exact kinematics and dynamics.

    ``instants`` per stance, evenly spaced from touchdown to take-off, are where torques, Ω and
    friction are evaluated; None: the planner config's ``dense_check``
    (``configs/planner/miqcp.yaml``), the instants at which the planner guarantees them.

    Checks (and the planner approximation each one re-verifies): take-off states from the GRF
    (none: exact linear maps); landing from the flight, ballistic plus ``flight_shift``
    (McCormick envelope, piecewise T²); continuity flight → stance; footholds on their segments
    and the last one in the goal (big-M of Ξ); p in Ω at dense instants and at the last
    touchdown (cells at samples only); true torque ratio ≤ 1 at dense instants (X_d bound at
    samples only, 2-norm bound); friction cone and F_n ≥ 0 at dense instants; actions inside
    the env's action box; the first touchdown equals ``start`` when given.
    """
    bounds = bounds or load_action_bounds()
    instants = _dense_check() if instants is None else instants
    if not plan.feasible:
        return PlanCheck(False, (f"plan status is {plan.status.value!r}",), math.nan)
    if not plan.jumps or plan.final is None:
        return PlanCheck(False, ("plan has no jumps or no final foothold",), math.nan)
    bad = _start_violations(plan, start)
    worst, ratios = 0.0, []
    for i, j in enumerate(plan.jumps):
        where = f"jump {i}"
        bad += _segment_violations(terrain, where, j.segment, j.foothold)
        coefficients = _coefficient_violations(robot, bounds, where, j)
        bad += coefficients
        if len(j.grf_x) != N_COEFFS or len(j.grf_z) != N_COEFFS:
            continue
        times = np.linspace(0, j.stance_time, instants)
        p, v, f = stance_profile(robot, j, times)
        nxt = plan.jumps[i + 1] if i + 1 < len(plan.jumps) else None
        bad += _state_violations(i, j, nxt, p[-1], v[-1])
        slope = terrain.slope_angle(j.segment) if 0 <= j.segment < len(terrain.segments) else 0
        stance, ratio = _stance_violations(robot, where, j, times, p, f, slope)
        bad += stance
        if not np.isnan(ratio).all():
            worst = max(worst, float(np.max(ratio)))
        ratios.append((times, ratio))
    bad += _final_violations(robot, terrain, plan)
    bad += _foot_target_violations(bounds, plan)
    return PlanCheck(not bad, tuple(bad), worst, tuple(ratios))


def _start_violations(plan: Plan, start: TouchdownState | None) -> list[str]:
    """The first touchdown must be ``start`` (when given)."""
    if start is None:
        return []
    j0, bad = plan.jumps[0], []
    for name, a, b in (
        ("foothold", j0.foothold, start.foothold),
        ("com_touchdown", j0.com_touchdown, start.com),
        ("vel_touchdown", j0.vel_touchdown, start.com_vel),
    ):
        if np.max(np.abs(np.subtract(a, b))) > TOL_STATE:
            bad.append(f"jump 0: {name} {list(a)} differs from the start state {list(b)}")
    return bad


def _segment_violations(terrain: Terrain, where: str, seg: int, foot) -> list[str]:
    """A foothold must lie on its segment."""
    if not 0 <= seg < len(terrain.segments):
        return [f"{where}: segment {seg} does not exist"]
    s, bad = terrain.segments[seg], []
    if not s.contains(foot[0], TOL_SURFACE):
        bad.append(f"{where}: foothold x={foot[0]:.4f} off segment {seg} [{s.x0}, {s.x1}]")
    if abs(s.height_at(foot[0]) - foot[1]) > TOL_SURFACE:
        bad.append(
            f"{where}: foothold z={foot[1]:.5f} not on segment {seg} (z={s.height_at(foot[0]):.5f})"
        )
    return bad


def _coefficient_violations(robot, bounds: ActionBounds, where: str, j: PlanJump) -> list[str]:
    """The GRF Bézier: its length, fixed coefficients and the action box."""
    if len(j.grf_x) != N_COEFFS or len(j.grf_z) != N_COEFFS:
        return [f"{where}: expected {N_COEFFS} GRF coefficients per axis"]
    bad = []
    if j.grf_x[0] != 0 or j.grf_x[-1] != 0 or j.grf_z[-1] != 0:
        bad.append(
            f"{where}: fixed coefficients grf_x[0], grf_x[{GRF_ORDER}], grf_z[{GRF_ORDER}] "
            "must be 0"
        )
    if abs(j.grf_z[0] - robot.weight) > 1e-9:
        bad.append(f"{where}: grf_z[0]={j.grf_z[0]} must be m·g = {robot.weight}")
    free = np.array([*j.grf_x[1:5], *j.grf_z[1:5]])
    lo, hi = bounds.low[:8], bounds.high[:8]
    if np.any(free < lo - 1e-6) or np.any(free > hi + 1e-6):
        bad.append(f"{where}: GRF coefficients outside the action box ±{bounds.f_max} N")
    return bad


def _state_violations(i: int, j: PlanJump, nxt: PlanJump | None, com_to, vel_to) -> list[str]:
    """Take-off from the integrated GRF (``com_to``, ``vel_to``), the landing of the flight
    (ballistic plus ``flight_shift``), and continuity into the next touchdown."""
    where, bad = f"jump {i}", []
    if np.max(np.abs(com_to - j.com_takeoff)) > TOL_STATE:
        bad.append(f"{where}: integrated take-off CoM {com_to.tolist()} != {j.com_takeoff}")
    if np.max(np.abs(vel_to - j.vel_takeoff)) > TOL_STATE:
        bad.append(f"{where}: integrated take-off velocity {vel_to.tolist()} != {j.vel_takeoff}")
    land, v_land = j.landing_state()
    if j.flight_time < 0 or np.max(np.abs(land - j.com_landing)) > TOL_STATE:
        bad.append(f"{where}: flight's landing {land.tolist()} != planned {j.com_landing}")
    if nxt is not None:
        if np.max(np.abs(np.array(nxt.com_touchdown) - j.com_landing)) > TOL_STATE:
            bad.append(f"jump {i + 1}: com_touchdown != landing of jump {i}")
        if np.max(np.abs(np.array(nxt.vel_touchdown) - v_land)) > TOL_STATE:
            bad.append(f"jump {i + 1}: vel_touchdown != landing velocity of jump {i}")
    return bad


def _stance_violations(
    robot, where, j: PlanJump, times, p, f, slope
) -> tuple[list[str], np.ndarray]:
    """Ω, the true torque ratio and the friction cone at the stance's instants; the ratios
    (NaN where the CoM leaves Ω)."""
    bad = []
    rel = p - np.array(j.foothold)
    margin = workspace_margin(robot, rel, slope)
    if margin.min() < -TOL_WORKSPACE:
        k = int(np.argmin(margin))
        bad.append(
            f"{where}: CoM leaves the workspace at t={times[k]:.3f} s (margin {margin[k]:.4f} m)"
        )
        ratio = np.full(len(times), np.nan)
    else:
        ratio = stance_torque_ratio(robot, rel, f, slope)
        w = float(np.max(ratio))
        if w > 1 + TOL_TORQUE:
            k = int(np.argmax(ratio))
            bad.append(f"{where}: torque ratio {w:.3f} > 1 at t={times[k]:.3f} s")
    c, s = math.cos(slope), math.sin(slope)
    ft, fn = f @ np.array([c, s]), f @ np.array([-s, c])
    if np.min(fn) < -TOL_FORCE:
        bad.append(f"{where}: normal force {np.min(fn):.3f} N < 0")
    if np.max(np.abs(ft) - robot.friction * fn) > TOL_FORCE:
        bad.append(f"{where}: GRF outside the friction cone (μ={robot.friction})")
    return bad, ratio


def _final_violations(robot, terrain: Terrain, plan: Plan) -> list[str]:
    """The final foothold on its segment and in the goal, and the touchdown CoM in Ω."""
    foot = plan.final["foothold"]
    seg = int(plan.final["segment"])
    bad = _segment_violations(terrain, "final", seg, foot)
    lo, hi = terrain.goal
    if not lo - TOL_SURFACE <= foot[0] <= hi + TOL_SURFACE:  # solvers meet bounds to ~1e-9
        bad.append(f"final: foothold x={foot[0]:.4f} not in the goal {list(terrain.goal)}")
    rel = np.array(plan.jumps[-1].com_landing) - np.array(foot)
    slope = terrain.slope_angle(seg) if 0 <= seg < len(terrain.segments) else 0
    if float(workspace_margin(robot, rel, slope)) < -TOL_WORKSPACE:
        bad.append(f"final: touchdown CoM-foot {rel.tolist()} outside the workspace")
    return bad


def _foot_target_violations(bounds: ActionBounds, plan: Plan) -> list[str]:
    """Every action's swing-foot target inside the action box."""
    lo = np.array([bounds.foot_target_x[0], bounds.foot_target_z[0]])
    hi = np.array([bounds.foot_target_x[1], bounds.foot_target_z[1]])
    bad = []
    for i, a in enumerate(plan.actions()):
        ft = np.array(a.foot_target)
        if np.any(ft < lo - 1e-6) or np.any(ft > hi + 1e-6):
            bad.append(f"jump {i}: foot_target {ft.tolist()} outside the action box")
    return bad
