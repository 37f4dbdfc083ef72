"""Physics sanity of the jump controller on MuJoCo, against hand-computed numbers."""

import math

import numpy as np
import pytest

from leg_env import bezier
from leg_env.action import JumpAction
from leg_env.control import Failure, JumpController
from leg_env.env_config import load_env_config
from leg_env.robot import (
    GRAVITY,
    com_state,
    foot_jacobian,
    foot_state_scalar,
    joint_torques,
    load_robot,
)
from leg_env.sim import MujocoIO, standing_qpos
from leg_env.swing import (
    retraction_sweep,
    swing_target,
)
from leg_env.terrain import Segment, Terrain, load_terrain
from leg_env.torques import clamp_torques, feedback_share, scale_torques, stance_torques

CFG = load_env_config()


def standing(terrain_name, controller=None):
    """The robot settled on ``terrain_name``'s start, with ``controller`` overrides."""
    cfg = CFG if controller is None else load_env_config(controller=controller)
    robot = load_robot()
    terrain = load_terrain(terrain_name)
    io = MujocoIO(robot, terrain, cfg.timestep)
    ctrl = JumpController(robot, terrain, cfg.controller, cfg.timestep)
    io.reset(standing_qpos(robot, terrain, cfg.stand_height))
    foothold = (terrain.start, terrain.start_height)
    failure, _, _, _ = ctrl.stand(io, foothold, cfg.stand_height, cfg.reset_settle_time)
    assert failure is None
    return robot, io, ctrl, foothold


def vertical(level, target_z=-0.28):
    return JumpAction((0.0,) * 4, (level,) * 4, (0.0, target_z))


def test_scale_keeps_direction():
    assert scale_torques(3.0, -4.0, 10.0, 10.0) == (3.0, -4.0)
    th, tk = scale_torques(30.0, -15.0, 10.0, 10.0)
    assert (th, tk) == pytest.approx((10.0, -5.0))


def test_clamp_is_pure_and_reports():
    assert clamp_torques(3.0, -4.0, 10.0, 10.0) == (3.0, -4.0, False)
    assert clamp_torques(12.0, -4.0, 10.0, 10.0) == (10.0, -4.0, True)
    assert clamp_torques(1.0, -14.0, 10.0, 10.0) == (1.0, -10.0, True)


def test_stance_torques_match_vectorised_kinematics(robot, rng):
    for _ in range(10):
        q = np.array([rng.uniform(-1, 1), rng.uniform(0.3, 2.5)])
        f = rng.normal(0, 20, 2)
        np.testing.assert_allclose(
            stance_torques((0.0, 0.0, *foot_jacobian(robot, q).ravel()), f[0], f[1]),
            joint_torques(robot, q, f),
        )
        assert foot_jacobian(robot, q).shape == (2, 2)


def test_vertical_impulse_sets_takeoff_velocity_and_flight_time():
    robot, io, ctrl, foothold = standing("flat")
    level = 20.0
    s0 = io.sense()
    # mean of a Bezier curve = mean of its coefficients: (m g + 4 level + 0) / 6
    impulse = (robot.weight + 4 * level) / 6 * robot.stance_time - robot.weight * robot.stance_time
    v_expected = s0.vz + impulse / robot.mass
    first = ctrl.jump(io, vertical(level), foothold)
    assert first.failure is None
    to = first.takeoff
    _, vel = com_state(
        robot,
        np.array([to.q_hip, to.q_knee]),
        np.array([to.x, to.z]),
        np.array([to.dq_hip, to.dq_knee]),
        np.array([to.vx, to.vz]),
    )
    # the whole-robot CoM gets the impulse over the mass; the GRF the feedforward torques
    # deliver differs from the command by the leg's own inertia: allow 3 %
    assert vel[1] == pytest.approx(v_expected, rel=0.03)
    assert abs(vel[0]) < 0.05 and abs(first.foothold[0]) < 0.01

    # land with the leg as long as at take-off: flight time is then 2 v / g
    robot, io, ctrl, foothold = standing("flat")
    to = first.takeoff
    leg_z = ctrl.foot_position(to)[1] - to.z  # foot z relative to the base at take-off
    again = ctrl.jump(io, vertical(level, leg_z), foothold)
    assert again.failure is None
    assert again.flight_time == pytest.approx(2 * again.takeoff.vz / GRAVITY, abs=0.006)


def test_flight_time_to_lower_touchdown_is_ballistic():
    _robot, io, ctrl, foothold = standing("flat")
    res = ctrl.jump(io, vertical(20.0, -0.28), foothold)
    z0, v = res.takeoff.z, res.takeoff.vz
    # z0 + v t - g t^2 / 2 = 0.28 (the base when the foot at -0.28 touches z = 0)
    t = (v + math.sqrt(v * v + 2 * GRAVITY * (z0 - 0.28))) / GRAVITY
    assert res.flight_time == pytest.approx(t, abs=0.008)


def test_forward_profile_lands_forward():
    _, io, ctrl, foothold = standing("flat")
    res = ctrl.jump(io, JumpAction((4.0,) * 4, (20.0,) * 4, (0.08, -0.27)), foothold)
    assert res.failure is None
    assert res.takeoff.vx > 0.3
    assert res.foothold[0] > 0.15
    assert abs(res.foothold[1]) < 0.005  # the foot centre lands on the surface


def test_jump_into_gap_fails_with_gap_reason():
    _, io, ctrl, foothold = standing("gap")
    res = ctrl.jump(io, JumpAction((8.0,) * 4, (20.0,) * 4, (0.1, -0.27)), foothold)
    assert res.failure is Failure.FELL_IN_GAP
    assert 0.25 < res.foothold[0] < 0.45


def test_profile_beyond_limits_is_clamped_and_reported():
    robot, io, ctrl, foothold = standing("flat")
    res = ctrl.jump(io, JumpAction((60.0,) * 4, (80.0,) * 4, (0.1, -0.3)), foothold, record=True)
    assert res.max_torque_ratio > 1.0
    assert 0.0 < res.clamped_fraction <= 1.0
    tau = res.trajectory.tau
    assert np.all(np.abs(tau) <= robot.tau_max + 1e-12)
    assert np.any(np.isclose(np.abs(tau), robot.tau_max))


def test_no_touchdown_bound():
    cfg = load_env_config(controller={**vars(CFG.controller), "max_flight_time": 0.05})
    robot = load_robot()
    terrain = load_terrain("flat")
    io = MujocoIO(robot, terrain, cfg.timestep)
    ctrl = JumpController(robot, terrain, cfg.controller, cfg.timestep)
    io.reset(standing_qpos(robot, terrain, cfg.stand_height))
    res = ctrl.jump(io, vertical(20.0), (0.0, 0.0))
    assert res.failure is Failure.NO_TOUCHDOWN


def test_recorded_grf_matches_command_in_stance():
    _robot, io, ctrl, foothold = standing("flat")
    res = ctrl.jump(io, vertical(20.0), foothold, record=True)
    tr = res.trajectory
    stance = tr.phase == 0
    # measured contact force follows the feedforward command (the leg's own inertia aside)
    assert np.mean(tr.grf[stance, 1]) == pytest.approx(np.mean(tr.grf_cmd[stance, 1]), rel=0.05)


def _landing_then_jump(controller: dict):
    """Hop forward, then jump again from that landing (a touchdown state the action was not
    made for: the CoM still moving down and forward); the second jump's take-off CoM velocity
    and the one its GRF implies from the measured touchdown state (m/s)."""
    robot, io, ctrl, foothold = standing("flat", controller)
    action = JumpAction((4.0,) * 4, (20.0,) * 4, (0.08, -0.27))
    first = ctrl.jump(io, action, foothold, record=True)
    assert first.failure is None
    s = io.sense()
    _, vel = _com(robot, s)
    grf = np.array([action.grf_x_coeffs(), action.grf_z_coeffs(robot.weight)])
    _, v = bezier.com_curves(grf, robot.mass, _com(robot, s)[0], vel, robot.stance_time, GRAVITY)
    second = ctrl.jump(io, action, first.foothold, record=True)
    assert second.failure is None
    return first, second, _com(robot, second.takeoff)[1], v[:, -1], ctrl, action


def _com(robot, s):
    return com_state(
        robot,
        np.array([s.q_hip, s.q_knee]),
        np.array([s.x, s.z]),
        np.array([s.dq_hip, s.dq_knee]),
        np.array([s.vx, s.vz]),
    )


def test_stance_without_feedback_commands_the_feedforward_grf_exactly():
    off, _, _, _, ctrl, action = _landing_then_jump({"stance_kp": 0.0, "stance_kd": 0.0})
    on = _landing_then_jump({"stance_kp": 300.0, "stance_kd": 30.0})[0]
    stance = off.trajectory.phase == 0
    ff = np.column_stack(ctrl.stance_profile(action))
    assert np.array_equal(off.trajectory.grf_cmd[stance], ff)  # bit for bit
    assert not np.array_equal(on.trajectory.grf_cmd[on.trajectory.phase == 0], ff)


def test_stance_feedback_takes_off_closer_to_the_implied_velocity():
    # the model error to correct: the leg's inertia left to the feedback (test_leg_dynamics)
    off = {"stance_inverse_dynamics": False, "stance_kp": 0.0, "stance_kd": 0.0}
    on = {"stance_inverse_dynamics": False, "stance_kp": 300.0, "stance_kd": 30.0}
    *_, v_off, implied, _, _ = _landing_then_jump(off)
    *_, v_on, implied_on, _, _ = _landing_then_jump(on)
    err_off = np.linalg.norm(v_off - implied)
    err_on = np.linalg.norm(v_on - implied_on)
    assert err_off > 0.05  # the landing's transient and the leg's inertia: ~0.1 m/s
    assert err_on < 0.4 * err_off


def test_stance_feedback_stays_in_the_friction_cone_and_torque_limits():
    first, second, *_ = _landing_then_jump(
        {"stance_kp": 3000.0, "stance_kd": 300.0, "stance_max_correction": 50.0}
    )
    robot = load_robot()
    mu = CFG.controller.stand_friction * robot.friction
    for jump in (first, second):
        tr = jump.trajectory
        cmd = tr.grf_cmd[tr.phase == 0]
        ff_ok = np.abs(cmd[:, 0]) <= mu * cmd[:, 1] + 1e-9
        assert ff_ok.all()
        assert np.all(np.abs(tr.tau[tr.phase == 0]) <= robot.tau_max + 1e-9)


def test_feedback_share():
    assert feedback_share(((1.0, 1.0), (2.0, -1.0))) == 1.0
    assert feedback_share(((1.0, -4.0), (2.0, -1.0))) == 0.25
    assert feedback_share(((-0.1, 5.0),)) == 0.0


@pytest.mark.parametrize(("key", "unit"), [("stance_kp", "N/m"), ("stance_kd", "N s/m")])
def test_negative_stance_gain_is_refused(key, unit):
    with pytest.raises(ValueError, match=f"controller.{key} must be >= 0 {unit}, found -1.0"):
        load_env_config(controller={key: -1.0})


def test_swing_foot_is_at_its_target_at_touchdown_after_a_late_extension():
    """Onto the stairs' first step the leg stays tucked and extends late and fast; damping
    relative to the moving set-point keeps the foot up with it (damping against the foot's
    speed alone left it 7 mm short, touching down late). Without the retraction, whose sweep
    puts the foot on its arc rather than at the target when the touchdown is off the
    prediction."""
    _, io, ctrl, foothold = standing("stairs", {"touchdown_retraction": False})
    action = JumpAction((4.0,) * 4, (22.0,) * 4, (0.1, -0.25))
    res = ctrl.jump(io, action, foothold)
    assert res.failure is None
    s = res.sensors
    rel = ctrl.foot_position(s)
    err = np.subtract((rel[0] - s.x, rel[1] - s.z), action.foot_target)
    assert np.all(np.abs(err) < 0.003), err


def test_retraction_brings_a_glancing_touchdown_onto_the_friction_cone():
    """A foot meeting flat ground at 1.8 m/s forward and 0.05 m/s down (a landing near the
    apex) is swept back about the hip just enough that, at the predicted touchdown, its world
    velocity lies on the friction cone: it passes through its target then, moving back and
    down relative to the base, and is ahead of it on the same circle before."""
    target, v, mu, t_land = (0.12, -0.28), (1.8, -0.05), 0.8, 0.3
    times = (0.05, 0.1, 0.25)
    sweep = retraction_sweep(target, v, (0.0, 1.0), mu)
    assert sweep < 0.0

    def at(t):
        return np.array(
            swing_target((0.0, -0.3), (0.0, -0.14), target, t, times, 0.0, sweep, t_land)
        )

    assert at(t_land) == pytest.approx(target)
    h = 1e-6
    rel = (at(t_land + h) - at(t_land - h)) / (2 * h)
    foot = np.add(v, rel)
    assert rel[0] < 0.0 and rel[1] < 0.0
    assert abs(foot[0]) == pytest.approx(-mu * foot[1], rel=1e-4)
    early = at(times[2])
    assert early[0] > target[0] and early[1] > target[1]
    assert math.hypot(*early) == pytest.approx(math.hypot(*target))


def test_retraction_follows_the_slope_and_leaves_a_steep_touchdown_alone():
    """Inside the cone (a landing coming down steeply) there is no sweep; on a slope the
    cone is about its normal, so the same velocity needs a sweep landing on a 30° downhill
    (where it runs along the surface) and none uphill (where it runs into it)."""
    target, v, mu = (0.12, -0.28), (1.0, -1.5), 0.8
    assert retraction_sweep(target, v, (0.0, 1.0), mu) == 0.0
    c, s = math.cos(math.radians(30)), math.sin(math.radians(30))
    assert retraction_sweep(target, v, (s, c), mu) < 0.0  # downhill ahead: normal leans forward
    assert retraction_sweep(target, v, (-s, c), mu) == 0.0


def test_a_late_touchdown_retracts_no_further_than_under_the_hip():
    target, times = (0.05, -0.3), (0.05, 0.1, 0.25)
    sweep = retraction_sweep(target, (3.0, 0.0), (0.0, 1.0), 0.8)
    late = swing_target((0.0, -0.3), (0.0, -0.14), target, 2.0, times, 0.0, sweep, 0.3)
    assert late == pytest.approx((0.0, -math.hypot(*target)))


@pytest.mark.parametrize("retract", [False, True])
def test_retraction_stops_the_slide_of_a_landing_at_the_apex(retract):
    """A fast hop onto a 0.2 m ledge that lands near its apex (vertical speed under 0.3 m/s): the
    foot carried at the base's 1.3 m/s slides about 4 mm at the impact, whose normal impulse
    is small; swept back into the friction cone it stays where it touched down."""
    cfg = load_env_config(controller={"touchdown_retraction": retract})
    robot = load_robot()
    ledge = Terrain(
        "ledge", (Segment(-0.5, 0.0, 0.35, 0.0), Segment(0.35, 0.2, 2.5, 0.2)), (2.0, 2.2), 0.0
    )
    io = MujocoIO(robot, ledge, cfg.timestep)
    ctrl = JumpController(robot, ledge, cfg.controller, cfg.timestep)
    io.reset(standing_qpos(robot, ledge, cfg.stand_height))
    foothold = (ledge.start, ledge.start_height)
    ctrl.stand(io, foothold, cfg.stand_height, cfg.reset_settle_time)
    hop = ctrl.jump(io, JumpAction((12.0,) * 4, (24.0,) * 4, (0.14, -0.27)), foothold)
    assert hop.failure is None and abs(io.sense().vz) < 0.3  # near its apex
    stay = ctrl.jump(io, vertical(9.0), hop.foothold, record=True)
    l1, l2 = robot.links.thigh, robot.links.shank
    tr = stay.trajectory
    feet = [tr.base[k][0] + foot_state_scalar(l1, l2, *tr.q[k])[0] for k in range(25)]
    slide = max(feet) - hop.foothold[0]
    assert (abs(slide) < 0.0005) if retract else (slide > 0.002), slide
