import numpy as np

from leg_env import bezier
from leg_env.action import JumpAction
from planners.miqcp.stance import stance_matrices


def test_sample_matrices_match_bezier_integration(robot):
    st = stance_matrices(0.15, np.linspace(0, 1, 7))
    action = JumpAction((3, 10, -4, 2), (20, 30, 25, 5), (0.0, -0.25))
    fx, fz = np.array(action.grf_x_coeffs()), np.array(action.grf_z_coeffs(robot.weight))
    p0, v0, m, g = np.array([0.1, 0.25]), np.array([0.5, -0.3]), robot.mass, 9.81
    acc = np.stack([fx, fz]) / m
    acc[1] -= g
    vel = bezier.integrate(acc, 0.15, v0)
    pos = bezier.integrate(vel, 0.15, p0)
    t = st.phases * 0.15
    ref = np.stack([bezier.evaluate(c, t, 0.15) for c in pos], -1)
    px = p0[0] + v0[0] * t + st.position @ fx / m
    pz = p0[1] + v0[1] * t + st.position @ fz / m - g * t**2 / 2
    np.testing.assert_allclose(np.stack([px, pz], -1), ref, atol=1e-12)
    np.testing.assert_allclose(v0[0] + st.velocity_end @ fx / m, vel[0, -1], atol=1e-12)
