"""The leg's inertia in stance (leg_env.leg_dynamics) against MuJoCo's own dynamics, and what it
changes in closed loop: the ground pushes with the commanded GRF."""

import mujoco
import numpy as np
import pytest
from test_control import _landing_then_jump, standing, vertical

from leg_env.leg_dynamics import inertial_torques, leg_inertia
from leg_env.robot import GRAVITY, foot_state_scalar
from leg_env.sim import build_spec
from leg_env.terrain import load_terrain
from leg_env.torques import stance_torques


def _model_of_leg_inertia(robot):
    """The simulated leg with its bodies' inertia made the module's model exactly (thin-rod
    links, the foot a point mass on the shank), no joint damping, high above the ground."""
    model = build_spec(robot, load_terrain("flat"), 0.001).compile()
    l1, l2, mt, ms, mf, _, i_thigh, i_shank, _ = leg_inertia(robot)
    thigh, shank = model.body("thigh").id, model.body("shank").id
    com = (ms * l2 / 2 + mf * l2) / (ms + mf)
    inertia = i_shank + ms * (l2 / 2 - com) ** 2 + mf * (l2 - com) ** 2
    for body, mass, depth, i in ((thigh, mt, l1 / 2, i_thigh), (shank, ms + mf, com, inertia)):
        model.body_mass[body] = mass
        model.body_ipos[body] = [0.0, 0.0, -depth]
        model.body_iquat[body] = [1.0, 0.0, 0.0, 0.0]
        model.body_inertia[body] = [i, i, i]
    model.dof_damping[:] = 0.0
    return model, shank


def _foot_acceleration(model, data, shank, q, dq, force, with_inertia, robot):
    """World acceleration (m/s²) of the foot centre when the ground pushes it with ``force``
    and the joints get −Jᵀ F (plus the inertial torques), the foot at rest."""
    leg = leg_inertia(robot)
    kin = foot_state_scalar(leg[0], leg[1], *q)
    jac = np.array([[kin[2], kin[3]], [kin[4], kin[5]]])
    mujoco.mj_resetData(model, data)
    data.qpos[:] = [0.0, 1.0, *q]
    data.qvel[:] = [*(-jac @ dq), *dq]  # the base moves so that the foot stays put
    tau = np.array(stance_torques(kin, *force))
    if with_inertia:
        ax, az = force[0] / robot.mass, force[1] / robot.mass - GRAVITY
        tau += inertial_torques(leg, *q, *dq, ax, az)
    mujoco.mj_forward(model, data)
    data.qfrc_applied[2:] = tau
    foot = data.site("foot").xpos.copy()
    mujoco.mj_applyFT(
        model,
        data,
        np.array([force[0], 0.0, force[1]]),
        np.zeros(3),
        foot,
        shank,
        data.qfrc_applied,
    )
    mujoco.mj_forward(model, data)
    j = np.zeros((3, model.nv))
    mujoco.mj_jacSite(model, data, j, None, model.site("foot").id)
    jd = np.zeros((3, model.nv))
    mujoco.mj_jacDot(model, data, jd, None, foot, shank)
    return (j @ data.qacc + jd @ data.qvel)[[0, 2]]


def test_inertial_torques_keep_the_pushed_foot_at_rest_in_mujoco(robot, rng):
    model, shank = _model_of_leg_inertia(robot)
    data = mujoco.MjData(model)
    for _ in range(20):
        q = np.array([rng.uniform(-0.8, 0.8), rng.uniform(0.3, 2.6)])
        dq = rng.normal(0.0, 10.0, 2)
        force = np.array([rng.normal(0.0, 5.0), rng.uniform(2.0, 40.0)])
        exact = _foot_acceleration(model, data, shank, q, dq, force, True, robot)
        massless = _foot_acceleration(model, data, shank, q, dq, force, False, robot)
        assert np.abs(exact).max() < 1e-8
        assert np.abs(massless).max() > 0.1  # the check can fail: −Jᵀ F alone moves the foot


def test_inertial_torques_of_a_massless_leg_are_zero(robot):
    leg = (robot.links.thigh, robot.links.shank, 0.0, 0.0, 0.0, robot.mass, 0.0, 0.0, 0.0)
    assert inertial_torques(leg, 0.3, 1.2, 4.0, -7.0, 3.0, 15.0) == (0.0, 0.0)


def test_inverse_dynamics_takes_off_at_the_velocity_the_grf_implies():
    """Without stance feedback, after a landing (the joints moving fast): the leg's inertia was
    most of the take-off's error from the point-mass model."""
    off = {"stance_kp": 0.0, "stance_kd": 0.0}
    *_, v_plain, implied_plain, _, _ = _landing_then_jump({**off, "stance_inverse_dynamics": False})
    *_, v_id, implied_id, _, _ = _landing_then_jump({**off, "stance_inverse_dynamics": True})
    err_plain = np.linalg.norm(v_plain - implied_plain)
    err_id = np.linalg.norm(v_id - implied_id)
    assert err_plain > 0.06
    assert err_id < 0.3 * err_plain


@pytest.mark.parametrize("inverse_dynamics", [False, True])
def test_measured_grf_follows_the_command_from_standing(inverse_dynamics):
    off = {"stance_kp": 0.0, "stance_kd": 0.0, "stance_inverse_dynamics": inverse_dynamics}
    _, io, ctrl, foothold = standing("flat", off)
    tr = ctrl.jump(io, vertical(20.0), foothold, record=True).trajectory
    stance = tr.phase == 0
    mean_error = np.mean(tr.grf[stance, 1] - tr.grf_cmd[stance, 1])  # N
    # torques that ignore the rotors and links miss the commanded push by ~0.2 N on average
    assert (abs(mean_error) < 0.08) if inverse_dynamics else (mean_error > 0.15)
