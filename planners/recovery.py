"""The planner policy's action where it has no plan to follow: a braking hop in place.

The hop brakes the touchdown's CoM velocity to a small speed straight up, so the next touchdown
comes near rest over the same foothold and is planned afresh. A GRF of the weight alone would
let a landing's descent fold the leg until the knee or the base hits the ground.
"""

from __future__ import annotations

import numpy as np

from leg_env.robot import RobotParams


def recovery_action(
    robot: RobotParams,
    low: np.ndarray,
    high: np.ndarray,
    com_vel: tuple[float, float],
    hop_speed: float,
    friction_share: float,
) -> np.ndarray:
    """The flat action (float32, within ``low`` .. ``high``) that brakes the CoM velocity
    ``com_vel`` (m/s) to ``hop_speed`` (m/s) straight up over one stance: the stance's GRF
    impulse, a Bézier curve's mean being its coefficients' mean. The horizontal force stays
    within ``friction_share`` of the friction cone (where braking would leave it, it brakes
    less); the foot target is straight below the base, mid-height of the action box."""
    vx, vz = com_vel
    mass, stance, weight = robot.mass, robot.stance_time, robot.weight
    # grf_z = [m g, c, c, c, c, 0]: mean (m g + 4 c) / 6; grf_x = [0, c, c, c, c, 0]: 4 c / 6
    up = hop_speed - vz
    cz = (6.0 * (mass * up / stance + weight) - weight) / 4.0
    cx = -1.5 * mass * vx / stance
    mu = friction_share * robot.friction
    cx = max(-mu * cz, min(cx, mu * cz))
    a = np.zeros(10, np.float32)
    a[0:4], a[4:8] = cx, cz
    a[9] = 0.5 * (low[9] + high[9])
    return np.clip(a, low, high)
