"""The NLP of the paper's Sec. IV-C as a CasADi ``Opti`` program, solved by IPOPT.

Decision variables, per jump j of N: the four free Bézier coefficients of each GRF axis (the
horizontal one split as a⁺ − a⁻, a± ≥ 0, so that |a_x| = a⁺ + a⁻ at the optimum and the cost
stays smooth), the flight time T_j and the x of the foothold it lands on, u_j (on the smooth
ground of :mod:`planners.nlp.terrain`: (u_j, h(u_j)), its surface's slope h'(u_j)).

The stance is the MIQCP's (:mod:`planners.miqcp.stance`, exact); the flight the exact ballistic
one in continuous T (no grid, no McCormick). Constraints:

* the free coefficients in the action box, T in the MIQCP's flight-time range, the take-off
  velocity in its ranges, every swing-foot target in the action box, the last foothold in the
  goal;
* friction: every GRF coefficient in the cone of its foothold's slope (the convex-hull property
  holds the whole profile there, as in the MIQCP);
* at ``n_t`` samples per stance and at the final touchdown, the CoM in Ω (the six rows of
  :func:`leg_env.robot.workspace_rows`);
* at the same samples the true torque limit |J(q)ᵀF| ≤ τ_max, q by the leg's inverse kinematics
  (:func:`leg_env.robot.ik_scalar`) and J from :func:`leg_env.robot.foot_state_scalar` with
  the round foot's rolling (:func:`leg_env.robot.rolling_offset`): the paper's (6).

Cost: the GRF impulse of the MIQCP, Σ_j (T_st/6) Σ_i (|a_x,i| + a_z,i) (N s), plus
``edge_weight`` · E(u_j) for each landing (the penalty replacing the foothold constraints).
"""

from __future__ import annotations

import time
from dataclasses import dataclass

import casadi as ca
import numpy as np

from leg_env.action import ActionBounds
from leg_env.robot import GRAVITY, RobotParams, foot_state_scalar, ik_scalar, workspace_rows
from planners.miqcp.config import PlannerConfig
from planners.miqcp.stance import stance_matrices
from planners.nlp.config import NlpConfig
from planners.nlp.terrain import SmoothTerrain
from planners.plan import TouchdownState

ACOS_GUARD = 1e-9
"""The knee's cosine is clamped to [−1 + g, 1 − g] in the symbolic IK, so that IPOPT's iterates
outside reach (which Ω's r_max row rejects) evaluate to numbers, not NaN."""


@dataclass(frozen=True)
class Guess:
    """A point of the program: per jump the free GRF coefficients ``grf_x``, ``grf_z`` (N,
    shape (N, 4)), ``flight_times`` (s, (N,)) and landing foothold x ``footholds_x`` (m, (N,))."""

    grf_x: np.ndarray
    grf_z: np.ndarray
    flight_times: np.ndarray
    footholds_x: np.ndarray

    @property
    def n_jumps(self) -> int:
        return len(self.flight_times)


@dataclass(frozen=True)
class NlpSolution:
    """What IPOPT returned.

    Attributes:
        point: the last iterate (the solution when ``converged``).
        return_status: IPOPT's return status (``Solve_Succeeded``, ``Infeasible_Problem_Detected``,
            ...) or the CasADi error that stopped it.
        converged: IPOPT reports a (locally) optimal point.
        iterations: IPOPT iterations.
        build_s: s building the program.
        solve_s: s in IPOPT (wall).
        cost: N s, the cost at ``point`` (impulse plus edge penalty).
        edge_penalty: N s, the edge-penalty part of ``cost``.
    """

    point: Guess
    return_status: str
    converged: bool
    iterations: int
    build_s: float
    solve_s: float
    cost: float
    edge_penalty: float


CONVERGED = ("Solve_Succeeded", "Solved_To_Acceptable_Level")
"""IPOPT return statuses of a (locally) optimal point."""


def solve_nlp(
    robot: RobotParams,
    ground: SmoothTerrain,
    config: NlpConfig,
    miqcp: PlannerConfig,
    bounds: ActionBounds,
    start: TouchdownState,
    guess: Guess,
) -> NlpSolution:
    """Build the program for ``guess.n_jumps`` jumps from ``start`` and solve it from
    ``guess`` (its flight-time and take-off velocity ranges from the MIQCP config ``miqcp``)."""
    t0 = time.perf_counter()
    opti = ca.Opti()
    n, f_max, m = guess.n_jumps, bounds.f_max, robot.mass
    ax_pos, ax_neg, az = opti.variable(n, 4), opti.variable(n, 4), opti.variable(n, 4)
    t_flight, u = opti.variable(n), opti.variable(n)
    for v in (ax_pos, ax_neg, az):
        opti.subject_to(opti.bounded(0.0, ca.vec(v), f_max))
    opti.subject_to(opti.bounded(miqcp.flight_time[0], t_flight, miqcp.flight_time[1]))
    x_lo, x_hi = ground.terrain.x_range
    if n > 1:
        opti.subject_to(opti.bounded(x_lo, u[: n - 1], x_hi))
    opti.subject_to(opti.bounded(ground.terrain.goal[0], u[n - 1], ground.terrain.goal[1]))

    ts = robot.stance_time
    mats = stance_matrices(ts, np.linspace(0.0, 1.0, config.n_t))
    force, position = ca.DM(mats.force), ca.DM(mats.position)
    v_end = ca.DM(mats.velocity_end).T
    phases = ca.DM(mats.phases)
    com, vel = ca.DM(start.com), ca.DM(start.com_vel)
    foot = ca.DM(start.foothold)
    slope = ground.terrain.slope_angle(start.segment)
    tangent = (float(np.cos(slope)), float(np.sin(slope)))
    penalty = 0.0
    for j in range(n):
        cx = ca.vertcat(0.0, (ax_pos[j, :] - ax_neg[j, :]).T, 0.0)
        cz = ca.vertcat(robot.weight, az[j, :].T, 0.0)
        pos_x = com[0] + vel[0] * ts * phases + position @ cx / m
        pos_z = com[1] + vel[1] * ts * phases + position @ cz / m - GRAVITY * (ts * phases) ** 2 / 2
        fx, fz = force @ cx, force @ cz
        _friction(opti, robot, cx, cz, tangent, first=j == 0)
        for k in range(config.n_t):
            if j == 0 and k == 0:
                continue  # the start state itself: checked by the planner, nothing to choose
            px, pz = pos_x[k] - foot[0], pos_z[k] - foot[1]
            _in_workspace(opti, robot, px, pz, tangent)
            _torque_limit(opti, robot, px, pz, fx[k], fz[k], tangent)
        v_to = ca.vertcat(vel[0] + v_end @ cx / m, vel[1] + v_end @ cz / m - GRAVITY * ts)
        opti.subject_to(opti.bounded(miqcp.takeoff_vx[0], v_to[0], miqcp.takeoff_vx[1]))
        opti.subject_to(opti.bounded(miqcp.takeoff_vz[0], v_to[1], miqcp.takeoff_vz[1]))
        tf = t_flight[j]
        com = ca.vertcat(pos_x[-1] + v_to[0] * tf, pos_z[-1] + v_to[1] * tf - GRAVITY * tf**2 / 2)
        vel = ca.vertcat(v_to[0], v_to[1] - GRAVITY * tf)
        h, dh, edge = ground.evaluate(u[j])
        foot = ca.vertcat(u[j], h)
        norm = ca.sqrt(1.0 + dh**2)
        tangent = (1.0 / norm, dh / norm)
        penalty += config.edge_weight * edge
        target = foot - com  # the swing foot's target relative to the landing CoM
        opti.subject_to(opti.bounded(bounds.foot_target_x[0], target[0], bounds.foot_target_x[1]))
        opti.subject_to(opti.bounded(bounds.foot_target_z[0], target[1], bounds.foot_target_z[1]))
    _in_workspace(opti, robot, com[0] - foot[0], com[1] - foot[1], tangent)  # final touchdown
    impulse = ts / 6 * (ca.sum1(ca.vec(ax_pos)) + ca.sum1(ca.vec(ax_neg)) + ca.sum1(ca.vec(az)))
    opti.minimize(impulse + penalty)

    opti.set_initial(ax_pos, np.maximum(guess.grf_x, 0.0))
    opti.set_initial(ax_neg, np.maximum(-guess.grf_x, 0.0))
    opti.set_initial(az, guess.grf_z)
    opti.set_initial(t_flight, guess.flight_times)
    opti.set_initial(u, guess.footholds_x)
    options = {f"ipopt.{k}": v for k, v in config.ipopt_options.items()}
    opti.solver("ipopt", {"print_time": False, "error_on_fail": False, **options})
    build_s = time.perf_counter() - t0
    t1 = time.perf_counter()
    error = ""
    try:
        opti.solve()
    except RuntimeError as exc:  # a failed solve raises; IPOPT's own status is in the stats
        error = str(exc).strip().splitlines()[-1]
    stats = opti.stats()
    status = str(stats.get("return_status") or f"CasADi error: {error}")
    iterations = int(stats.get("iter_count", 0))
    solve_s = time.perf_counter() - t1

    def value(expr) -> np.ndarray:
        return np.array(opti.debug.value(expr), dtype=float)

    point = Guess(
        value(ax_pos - ax_neg).reshape(n, 4),
        value(az).reshape(n, 4),
        value(t_flight).reshape(n),
        value(u).reshape(n),
    )
    return NlpSolution(
        point,
        status,
        status in CONVERGED,
        iterations,
        build_s,
        solve_s,
        float(value(impulse + penalty)),
        float(value(penalty)),
    )


def _friction(opti: ca.Opti, robot: RobotParams, cx, cz, tangent, first: bool) -> None:
    """Every GRF coefficient in the friction cone of the surface (the last, (0, 0), always is;
    the first, (0, m·g), is a constant on the start's known surface)."""
    c, s = tangent
    for i in range(1 if first else 0, cx.shape[0] - 1):
        along = c * cx[i] + s * cz[i]
        normal = -s * cx[i] + c * cz[i]
        opti.subject_to(normal >= 0)
        opti.subject_to(along - robot.friction * normal <= 0)
        opti.subject_to(-along - robot.friction * normal <= 0)


def _in_workspace(opti: ca.Opti, robot: RobotParams, px, pz, tangent) -> None:
    """The CoM offset (px, pz) from the foot in Ω of the surface ``tangent`` (cos, sin)."""
    for row in workspace_rows(robot, px, pz, *tangent, ca.sqrt, ca.atan2):
        opti.subject_to(row >= 0)


def _torque_limit(opti: ca.Opti, robot: RobotParams, px, pz, fx, fz, tangent) -> None:
    """|τ| ≤ τ_max per joint for the GRF (fx, fz) with the CoM at (px, pz) from the foot: τ =
    Jᵀ F, J = −(∂foot/∂q + r·t) at q = IK(−p) (:func:`leg_env.robot.joint_torques`)."""
    l1, l2 = robot.links.thigh, robot.links.shank
    q1, q2 = ik_scalar(
        l1,
        l2,
        robot.knee_sign,
        -px,
        -pz,
        ca.acos,
        ca.atan2,
        ca.sin,
        ca.cos,
        lambda v: ca.fmin(ca.fmax(v, -1.0 + ACOS_GUARD), 1.0 - ACOS_GUARD),
    )
    j11, j12, j21, j22 = foot_state_scalar(l1, l2, q1, q2, ca.sin, ca.cos)[2:]
    rx, rz = robot.foot_radius * tangent[0], robot.foot_radius * tangent[1]
    tau_hip = -((j11 + rx) * fx + (j21 + rz) * fz)
    tau_knee = -((j12 + rx) * fx + (j22 + rz) * fz)
    opti.subject_to(opti.bounded(-robot.torque_limit.hip, tau_hip, robot.torque_limit.hip))
    opti.subject_to(opti.bounded(-robot.torque_limit.knee, tau_knee, robot.torque_limit.knee))
