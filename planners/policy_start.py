"""Where the planner policy starts a plan: a touchdown's CoM moved onto Ω where it landed just
outside.

The planner starts only inside Ω, whose knee clearance is a margin the leg may use at a
touchdown, so a touchdown a little outside would otherwise have no plan. How far a start may
be moved is :func:`start_allowance`: the configured ``start_into_workspace``, or, where the
touchdown ends a jump of a plan whose next jump would be played instead, how far that jump's
planned touchdown lies from the measured one (the moved start is then the better guess of the
robot's state).

A touchdown whose CoM moves into Ω's knee disc faster than the stance can stop it within the
clearance it has (:func:`outruns_knee_clearance`) has no plan that keeps the CoM out of that
disc; the policy asks its rescue planner, whose disc is narrower, first.
"""

from __future__ import annotations

import dataclasses
import math

import numpy as np

from leg_env.robot import GRAVITY, RobotParams, com_jacobian, knee_disc, workspace_margin
from planners.miqcp.workspace import boundary_rows
from planners.plan import PlanJump, TouchdownState

START_INSET = 1e-4
"""m inside Ω that :func:`moved_onto_workspace` puts a start it moves."""


def moved_onto_workspace(
    robot: RobotParams, slope: float, start: TouchdownState, allowance: float
) -> TouchdownState:
    """``start`` with its CoM moved onto Ω (``START_INSET`` inside it) on a foothold of slope
    ``slope`` (rad), where the touchdown left it outside by at most ``allowance`` (m); farther
    out, inside, or where the move along each violated row's normal does not reach Ω,
    ``start`` itself."""
    p = np.subtract(start.com, start.foothold)
    depth = -float(workspace_margin(robot, p, slope))
    if depth <= 0 or depth > allowance:
        return start
    a, b = boundary_rows(robot, slope, p, START_INSET)
    for a_i, b_i in zip(a, b, strict=True):  # onto each violated row's line (unit normals)
        p = p - max(float(a_i @ p - b_i), 0.0) * a_i
    if workspace_margin(robot, p, slope) < 0:
        return start
    com = np.add(start.foothold, p)
    return dataclasses.replace(start, com=(float(com[0]), float(com[1])))


def start_allowance(
    allowed: float, stance_time: float, start: TouchdownState, stale: PlanJump | None
) -> float:
    """m a touchdown's CoM may be moved onto Ω: ``allowed`` (``start_into_workspace``), or,
    where ``stale`` is the followed plan's next jump (played if no replan is found), that
    jump's planned touchdown's distance from ``start``: the CoM's distance plus the
    velocity's over one stance of ``stance_time`` (s), whichever is larger."""
    if stale is None:
        return allowed
    off = math.dist(start.com, stale.com_touchdown) + stance_time * math.dist(
        start.com_vel, stale.vel_touchdown
    )
    return max(allowed, off)


def outruns_knee_clearance(robot: RobotParams, slope: float, start: TouchdownState) -> bool:
    """Whether ``start``'s CoM moves into Ω's knee disc (on a foothold of slope ``slope``,
    rad) faster than any stance keeps it out: stopping the speed v into the disc within the
    clearance d the CoM has from it takes v² / 2d of acceleration away from the disc, more
    than the largest GRF the torque limits allow at the start's configuration gives. The
    friction cone, which limits the GRF further, is left out, so the bound only errs high:
    a start flagged here has no plan. A CoM not moving into the disc, or not outside it, is
    not flagged."""
    p = np.subtract(start.com, start.foothold)
    centre, radius = knee_disc(robot, slope)
    away = p - centre
    distance = float(np.linalg.norm(away))
    depth = distance - radius  # m outside the disc
    normal = away / distance
    speed = -float(normal @ start.com_vel)  # m/s into the disc
    if speed <= 0 or depth < 0:
        return False
    g = com_jacobian(robot, p, slope).T / robot.tau_max[:, None]  # torque ratios per newton
    # the largest normal·F with every |torque ratio| <= 1: F = g⁻¹ s over the box's corners
    force = float(np.abs(np.linalg.solve(g.T, normal)).sum())
    accel = force / robot.mass - GRAVITY * normal[1]
    return accel <= 0 or speed**2 > 2 * accel * depth
