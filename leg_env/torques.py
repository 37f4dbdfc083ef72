"""Joint torques of the jump controller: τ = Jᵀ F at the foot, the limits, and how much of a
feedback correction fits within them. Scalar ``math``: called every control tick."""

from __future__ import annotations


def clamp_torques(
    tau_hip: float, tau_knee: float, limit_hip: float, limit_knee: float
) -> tuple[float, float, bool]:
    """Clamp each torque to ±limit (N m); also say whether anything was clamped."""
    th = limit_hip if tau_hip > limit_hip else (-limit_hip if tau_hip < -limit_hip else tau_hip)
    tk = (
        limit_knee
        if tau_knee > limit_knee
        else (-limit_knee if tau_knee < -limit_knee else tau_knee)
    )
    return th, tk, (th != tau_hip or tk != tau_knee)


def scale_torques(
    tau_hip: float, tau_knee: float, limit_hip: float, limit_knee: float
) -> tuple[float, float]:
    """Scale both torques by one factor so neither exceeds its limit (N m).

    Unlike :func:`clamp_torques` this keeps the direction of the force at the foot, which the
    swing PD needs: clamping the joints apart turns a pull upwards into a kick forwards.
    """
    r = max(abs(tau_hip) / limit_hip, abs(tau_knee) / limit_knee)
    if r <= 1.0:
        return tau_hip, tau_knee
    return tau_hip / r, tau_knee / r


def stance_torques(
    foot_state: tuple[float, ...],
    fx: float,
    fz: float,
    roll: tuple[float, float] = (0.0, 0.0),
) -> tuple[float, float]:
    """τ = J_cᵀ F (N m) making the ground push on the robot with (fx, fz) (N).

    ``foot_state`` is :func:`leg_env.robot.foot_state_scalar`'s (x, z, j11, j12, j21, j22),
    the Jacobian ∂foot/∂q of the foot centre in its last four entries. The ground pushes at
    the contact point, one foot radius r below the centre along the surface normal; as the
    shank turns, that point rolls, which adds r·t (t the surface tangent) to both columns of
    the Jacobian. ``roll`` is r·t (m); (0, 0) gives the point-foot torques of the paper.
    """
    _, _, j11, j12, j21, j22 = foot_state
    rf = roll[0] * fx + roll[1] * fz
    return -(j11 * fx + j21 * fz) - rf, -(j12 * fx + j22 * fz) - rf


def feedback_share(rows: tuple[tuple[float, float], ...]) -> float:
    """The largest share a in [0, 1] of a correction with c0 + a·c1 >= 0 for every row
    (c0, c1); 0 if a row is violated without it (the correction is not to make it worse)."""
    share = 1.0
    for c0, c1 in rows:
        if c0 < 0.0:
            return 0.0
        if c0 + share * c1 < 0.0:
            share = -c0 / c1
    return share
