"""The leg's own inertia in stance: the joint torques it takes for the GRF to be the commanded one.

τ = −Jᵀ F makes the ground push with F only on a massless leg. The real leg's links and rotors
accelerate as the base rises over the planted foot, and the torque that accelerates them does
not reach the ground: at the end of a push-off, where the knee extends fastest, the rotors
alone take about a newton of the vertical force, and the take-off falls short of the point-mass
plan. Given the commanded F, the foot fixed and the whole-robot CoM accelerating at F/m − g
(the planner's model), this module solves the planar leg's equations of motion for the joint
accelerations and returns the torques to add to −Jᵀ F. Scalar ``math``: called every tick.

Model: point masses of thigh and shank at their midpoints and of the foot at its centre, each
link a thin rod about its midpoint (m L²/12), and the rotor inertia (``armature``) on each
joint: the simulation's leg (:mod:`leg_env.sim`), the foot's rolling left out.
"""

from __future__ import annotations

import math

from leg_env.robot import GRAVITY, RobotParams


def leg_inertia(robot: RobotParams) -> tuple[float, ...]:
    """(l1, l2, m_thigh, m_shank, m_foot, m_total, I_thigh, I_shank, armature) of ``robot``
    (m, kg, kg m²): the ``leg`` of :func:`inertial_torques`, link inertias as thin rods."""
    l1, l2 = robot.links.thigh, robot.links.shank
    lm = robot.link_masses
    return (
        l1,
        l2,
        lm.thigh,
        lm.shank,
        lm.foot,
        robot.mass,
        lm.thigh * l1 * l1 / 12.0,
        lm.shank * l2 * l2 / 12.0,
        robot.armature,
    )


def inertial_torques(
    leg: tuple[float, ...],
    q1: float,
    q2: float,
    dq1: float,
    dq2: float,
    ax: float,
    az: float,
    sin=math.sin,
    cos=math.cos,
) -> tuple[float, float]:
    """Hip and knee torques (N m) that the leg's links and rotors take, on top of −Jᵀ F, while
    the foot stays put and the whole-robot CoM accelerates at (ax, az) (m/s², gravity
    included: F/m − g for a GRF F).

    ``leg`` is :func:`leg_inertia`'s tuple; q (rad) and dq (rad/s) the joint state. The CoM's
    acceleration relative to the fixed foot fixes the joint accelerations (a 2×2 solve, regular
    inside the knee's joint limits); from them follow each link's acceleration and the torques
    that its mass (with its weight), its rotation and the rotors take.
    """
    l1, l2, mt, ms, mf, m, it, is_, arm = leg
    q12 = q1 + q2
    w12 = dq1 + dq2
    s1, c1 = l1 * sin(q1), l1 * cos(q1)
    s12, c12 = l2 * sin(q12), l2 * cos(q12)
    # knee k = (s1, -c1), foot f = k + (s12, -c12): Jacobian columns and velocity-product terms
    kx1, kz1 = c1, s1
    fx1, fz1, fx2, fz2 = c1 + c12, s1 + s12, c12, s12
    kkx, kkz = -s1 * dq1 * dq1, c1 * dq1 * dq1
    kfx, kfz = kkx - s12 * w12 * w12, kkz + c12 * w12 * w12
    # CoM − foot = a·k + (b − 1)·f, the CoM offset of leg_env.robot.com_offset_scalar
    a = (mt + ms) / (2.0 * m)
    b = (ms / 2.0 + mf) / m - 1.0
    a11, a12 = a * kx1 + b * fx1, b * fx2
    a21, a22 = a * kz1 + b * fz1, b * fz2
    rx = ax - a * kkx - b * kfx
    rz = az - a * kkz - b * kfz
    det = a11 * a22 - a12 * a21
    qdd1 = (a22 * rx - a12 * rz) / det
    qdd2 = (a11 * rz - a21 * rx) / det
    # accelerations of knee and foot relative to the base; the base's is minus the foot's
    kax, kaz = kx1 * qdd1 + kkx, kz1 * qdd1 + kkz
    fax, faz = fx1 * qdd1 + fx2 * qdd2 + kfx, fz1 * qdd1 + fz2 * qdd2 + kfz
    # each mass's acceleration in the world plus g: thigh at k/2, shank at (k + f)/2, foot at f
    tx, tz = kax / 2.0 - fax, kaz / 2.0 - faz + GRAVITY
    hx, hz = (kax - fax) / 2.0, (kaz - faz) / 2.0 + GRAVITY
    g = GRAVITY
    spin = is_ * (qdd1 + qdd2)
    tau_hip = (
        mt * (kx1 / 2.0 * tx + kz1 / 2.0 * tz)
        + ms * ((kx1 + fx1) / 2.0 * hx + (kz1 + fz1) / 2.0 * hz)
        + mf * fz1 * g
        + it * qdd1
        + spin
        + arm * qdd1
    )
    tau_knee = ms * (fx2 / 2.0 * hx + fz2 / 2.0 * hz) + mf * fz2 * g + spin + arm * qdd2
    return tau_hip, tau_knee
