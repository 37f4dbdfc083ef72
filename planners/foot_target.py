"""The planner policy's foot targets: the box the planner may put them in, and the planned
landing turned into a target relative to the base.

The planner's point mass is the whole robot, so a landing it plans is a whole-robot CoM over a
foothold; the action's foot target is relative to the base, which sits off that CoM by the
leg's share of the mass (:func:`leg_env.robot.com_offset`). Without the compensation the ~6 %
of the mass in the leg shifts each landing by a centimetre or more.
"""

from __future__ import annotations

import dataclasses

import numpy as np

from leg_env.action import ActionBounds
from leg_env.robot import RobotParams, com_offset, inverse_kinematics


def compensated_foot_target(
    robot: RobotParams, com_landing: np.ndarray, foothold: np.ndarray, iterations: int
) -> np.ndarray:
    """Foot target relative to the base that puts the foot on ``foothold`` when the whole-robot
    CoM is at ``com_landing``: solves f = foothold - com + com_offset(IK(f)) by fixed point."""
    f = foothold - com_landing
    for _ in range(iterations):
        f = foothold - com_landing + com_offset(robot, inverse_kinematics(robot, f))
    return f


def planning_bounds(bounds: ActionBounds, margin: float, reach: float | None) -> ActionBounds:
    """The action box the planner plans in: ``bounds`` with the foot target ``margin`` (m)
    inside on every side, and its x within [-reach, reach] (m; None: no reach limit)."""
    (xl, xh), (zl, zh) = bounds.foot_target_x, bounds.foot_target_z
    xl, xh, zl, zh = xl + margin, xh - margin, zl + margin, zh - margin
    if reach is not None:
        xl, xh = max(xl, -reach), min(xh, reach)
    return dataclasses.replace(bounds, foot_target_x=(xl, xh), foot_target_z=(zl, zh))
