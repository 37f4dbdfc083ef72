"""Where the planner policy starts a plan: a touchdown's CoM moved onto Ω where it landed just
outside.

The planner starts only inside Ω, whose knee clearance is a margin the leg may use at a
touchdown, so a touchdown a little outside would otherwise have no plan. How far a start may
be moved is :func:`start_allowance`: the configured ``start_into_workspace``, or, where the
touchdown ends a jump of a plan whose next jump would be played instead, how far that jump's
planned touchdown lies from the measured one (the moved start is then the better guess of the
robot's state).
"""

from __future__ import annotations

import dataclasses
import math

import numpy as np

from leg_env.robot import RobotParams, workspace_margin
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
