import math

import mujoco
import numpy as np
import pytest
import yaml

from leg_env.config import ConfigError, config_dir
from leg_env.robot import (
    com_jacobian,
    foot_jacobian,
    forward_kinematics,
    in_workspace,
    inverse_kinematics,
    joint_torques,
    knee_position,
    load_robot,
)
from leg_env.sim import MujocoIO


def workspace_points(robot, slope, n=400, seed=0):
    rng = np.random.default_rng(seed)
    ws = robot.workspace
    r = rng.uniform(ws.r_min, ws.r_max, n)
    a = rng.uniform(0, math.pi, n) + slope
    p = np.stack([r * np.cos(a), r * np.sin(a)], -1)
    return p[in_workspace(robot, p, slope)]


def test_defaults_match_design(robot):
    assert robot.mass == 0.91
    assert (robot.links.thigh, robot.links.shank) == (0.2, 0.2)
    assert robot.tau_max.tolist() == [10.0, 10.0]
    assert robot.link_masses.total < 0.1 * robot.mass


@pytest.mark.parametrize("slope_deg", [0.0, 20.0, -30.0])
def test_fk_of_ik_is_identity_over_workspace(robot, slope_deg):
    p = workspace_points(robot, math.radians(slope_deg))
    assert len(p) > 100
    foot = -p  # foot relative to hip
    q = inverse_kinematics(robot, foot)
    np.testing.assert_allclose(forward_kinematics(robot, q), foot, atol=1e-12)
    assert np.all(q[:, 1] > 0), "backward knee is the q_knee > 0 branch"
    # the knee lies behind (-x of) the foot-hip line
    knee = knee_position(robot, q)
    cross = foot[:, 0] * knee[:, 1] - foot[:, 1] * knee[:, 0]
    assert np.all(cross < 0)


def test_ik_out_of_reach_names_point(robot):
    with pytest.raises(ValueError, match=r"out of reach: distance 0\.5"):
        inverse_kinematics(robot, np.array([0.3, -0.4]))


def test_jacobian_matches_finite_differences(robot, rng):
    q = np.stack([rng.uniform(-1, 1, 50), rng.uniform(0.3, 2.5, 50)], -1)
    j = foot_jacobian(robot, q)
    h = 1e-6
    for col in range(2):
        dq = np.zeros(2)
        dq[col] = h
        fd = (forward_kinematics(robot, q + dq) - forward_kinematics(robot, q - dq)) / (2 * h)
        np.testing.assert_allclose(j[:, :, col], fd, atol=1e-8)


def test_com_jacobian_is_minus_foot_jacobian(robot):
    p = np.array([0.05, 0.28])
    q = inverse_kinematics(robot, -p)
    np.testing.assert_allclose(com_jacobian(robot, p), -foot_jacobian(robot, q))


def test_torques_match_mujoco_jac_site(robot, flat, rng):
    io = MujocoIO(robot, flat, 0.001)
    m, d = io.model, io.data
    site = m.site("foot").id
    jacp = np.zeros((3, m.nv))
    for _ in range(20):
        q = np.array([rng.uniform(-1, 1), rng.uniform(0.3, 2.5)])
        d.qpos[:] = [0.0, 0.5, *q]
        mujoco.mj_forward(m, d)
        mujoco.mj_jacSite(m, d, jacp, None, site)
        j_mj = jacp[[0, 2]][:, 2:4]  # world x, z rows; hip, knee columns
        np.testing.assert_allclose(foot_jacobian(robot, q), j_mj, atol=1e-10)
        grf = rng.normal(0, 20, 2)
        # the ground pushes the foot with grf; the motors balance it: tau = -J_foot^T grf
        np.testing.assert_allclose(joint_torques(robot, q, grf), -(j_mj.T @ grf), atol=1e-9)


def test_workspace_checks(robot):
    assert in_workspace(robot, np.array([0.0, 0.25]), 0.0)
    assert not in_workspace(robot, np.array([0.0, 0.1]), 0.0)  # below r_min
    assert not in_workspace(robot, np.array([0.0, 0.38]), 0.0)  # beyond r_max
    assert not in_workspace(robot, np.array([0.3, 0.05]), 0.0)  # beyond theta_offset
    assert not in_workspace(robot, np.array([0.0, -0.25]), 0.0)  # below the ground
    # on a 30 deg slope the vertical pose is 60 deg from the surface: still inside
    assert in_workspace(robot, np.array([0.0, 0.25]), math.radians(30))


def write_robot(tmp_path, **changes):
    data = yaml.safe_load((config_dir() / "robot" / "leg.yaml").read_text())
    for key, value in changes.items():
        if value is None:
            del data[key]
        else:
            data[key] = value
    path = tmp_path / "robot.yaml"
    path.write_text(yaml.safe_dump(data))
    return path


def test_robot_yaml_reads_exponent_numbers(tmp_path):
    """YAML 1.2 floats: ``1e9`` is a number (PyYAML alone reads it as a string)."""
    path = tmp_path / "robot.yaml"
    text = (config_dir() / "robot" / "leg.yaml").read_text()
    path.write_text(text.replace("mass: 0.91", "mass: 91e-2"))
    assert load_robot(path).mass == 0.91


@pytest.mark.parametrize(
    ("changes", "message"),
    [
        ({"mass": None}, r"missing key 'mass'"),
        ({"links": {"thigh": -0.2, "shank": 0.2}}, r"links\.thigh must be > 0 m, found -0\.2"),
        (
            {"workspace": {"r_min": 0.12, "r_max": 0.4, "theta_offset_deg": 30}},
            r"r_max must be < thigh \+ shank = 0\.4 m",
        ),
        ({"wheels": 2}, r"unknown key\(s\) \['wheels'\]; valid keys are \["),
        ({"knee": "sideways"}, r"expected one of \['backward', 'forward'\], found 'sideways'"),
        ({"mass": "heavy"}, r"mass: expected a number, found 'heavy'"),
        ({"torque_limit": {"hip": 10.0, "knee": 0.0}}, r"torque_limit\.knee must be > 0 N m"),
        ({"link_masses": {"thigh": 0.2, "shank": 0.2, "foot": 0.0}}, r"not under 10 % of mass"),
    ],
)
def test_malformed_robot_yaml(tmp_path, changes, message):
    path = write_robot(tmp_path, **changes)
    with pytest.raises(ConfigError, match=message) as err:
        load_robot(path)
    assert str(path) in str(err.value)


def test_com_offset_matches_mujoco_subtree_com(robot, flat, rng):
    from leg_env.robot import com_offset

    io = MujocoIO(robot, flat, 0.001)
    m, d = io.model, io.data
    base = m.body("base").id
    for _ in range(10):
        q = np.array([rng.uniform(-1, 1), rng.uniform(0.3, 2.5)])
        d.qpos[:] = [0.1, 0.5, *q]
        mujoco.mj_forward(m, d)
        com = d.subtree_com[base][[0, 2]]
        np.testing.assert_allclose(com - [0.1, 0.5], com_offset(robot, q), atol=1e-12)


def test_rolling_foot_torques_match_mujoco_contact_point_jacobian(robot, flat, rng):
    import math

    from leg_env.robot import rolling_offset

    io = MujocoIO(robot, flat, 0.001)
    m, d = io.model, io.data
    shank = m.body("shank").id
    jacp = np.zeros((3, m.nv))
    for slope in (0.0, math.radians(25)):
        normal = np.array([-math.sin(slope), 0.0, math.cos(slope)])
        q = np.array([rng.uniform(-1, 1), rng.uniform(0.3, 2.5)])
        d.qpos[:] = [0.0, 0.5, *q]
        mujoco.mj_forward(m, d)
        contact = d.site_xpos[m.site("foot").id] - robot.foot_radius * normal
        mujoco.mj_jac(m, d, jacp, None, contact, shank)
        j_contact = jacp[[0, 2]][:, 2:4]
        np.testing.assert_allclose(
            foot_jacobian(robot, q) + rolling_offset(robot, slope)[:, None], j_contact, atol=1e-10
        )
        grf = np.array([5.0, 20.0])
        np.testing.assert_allclose(
            joint_torques(robot, q, grf, slope), -(j_contact.T @ grf), atol=1e-9
        )
