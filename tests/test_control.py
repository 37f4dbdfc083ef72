"""Physics sanity of the jump controller on MuJoCo, against hand-computed numbers."""

import dataclasses
import math

import numpy as np
import pytest

from leg_env import bezier
from leg_env.action import JumpAction
from leg_env.backend import Sensors
from leg_env.control import Failure, JumpController
from leg_env.env_config import load_env_config
from leg_env.ground import Ground
from leg_env.robot import (
    GRAVITY,
    com_offset,
    com_state,
    foot_jacobian,
    foot_state_scalar,
    inverse_kinematics,
    joint_torques,
    load_robot,
)
from leg_env.sim import MujocoIO, standing_qpos
from leg_env.swing import (
    FLIGHT_PREDICTION_STEP,
    landing_origin,
    plan_swing,
    predict_touchdown,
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


def test_swing_target_path():
    """Straight up in the world first (back at the base's 1 m/s), then to the tuck, held, then
    out to the target."""
    start, tuck, target = (-0.1, -0.3), (0.0, -0.14), (0.2, -0.25)
    times = (0.03, 0.05, 0.09)

    def at(t):
        return swing_target(start, tuck, target, t, times, 1.0)

    assert at(0.0) == pytest.approx(start)
    assert at(0.0075) == pytest.approx((-0.1075, -0.22))
    assert at(0.015) == pytest.approx((-0.115, -0.14))
    assert at(0.04) == tuck
    assert at(0.07) == pytest.approx((0.1, -0.195))
    assert at(0.2) == target


def test_swing_is_timed_by_the_landing_on_a_step_not_its_wall():
    """A hop onto a 13.3 cm step (steps-018's first jump): the target point, carried by the
    ballistic CoM, runs into the step's wall at t = 0.016 s, below its top, and comes down on
    the top at t = 0.10 s. The swing ends ``swing_end`` of the way to the latter; timed by
    the wall, it ended at 0.017 s and the foot hit the wall."""
    robot = load_robot()
    terrain = Terrain(
        "step-up",
        (Segment(-0.5, 0.0, 0.243, 0.0), Segment(0.243, 0.133, 1.0, 0.133)),
        (0.5, 0.9),
        0.0,
    )
    start, target = (-0.115, -0.345), (0.106, -0.230)
    q = inverse_kinematics(robot, np.array(start))
    s = Sensors(q[0], q[1], 0.0, 0.0, 0.117, 0.345, 1.26, 0.674, False, 0.0)
    swing = plan_swing(Ground(terrain, 0.0), robot, CFG.controller, s, start, target)
    assert swing.via == (0.0, -CFG.controller.swing_tuck_depth)  # a step: the tuck
    assert swing.drift == s.vx and swing.target == target
    # z of the point: z0 + 0.674 t - g t²/2 = 0.133 on the way down
    _, z0, _, vz = landing_origin(robot, s, target)
    t_land = (vz + math.sqrt(vz**2 + 2 * GRAVITY * (z0 - 0.133))) / GRAVITY
    assert t_land == pytest.approx(0.10, abs=3e-3)
    t_end = swing.times[2]
    assert t_end == pytest.approx(CFG.controller.swing_end * t_land, abs=FLIGHT_PREDICTION_STEP)


@pytest.mark.parametrize(("vx", "binds"), [(2.8, True), (1.0, False)])
def test_the_lift_keeps_the_trailing_foot_within_reach(vx, binds):
    """A fast take-off over an edge (long-025's third jump: the leg trailing 0.26 m behind the
    base, a drop ahead): lifted straight up in the world at 2.8 m/s the foot would end
    0.38 m from the hip, beyond r_max (the leg straightened, it swung forward low and landed
    on the take-off platform); the drift stops where the lifted foot is at r_max. At 1 m/s
    it stays within reach and the lift is straight up."""
    robot, cfg = load_robot(), CFG.controller
    terrain = Terrain(
        "drop-ahead",
        (Segment(2.475, 0.039, 3.165, 0.039), Segment(3.365, -0.003, 3.973, -0.003),
         Segment(3.973, -0.17, 4.495, -0.17)),
        (4.2, 4.4),
        2.8,
    )  # fmt: skip
    start, target = (-0.261, -0.193), (0.14, -0.33)
    q = inverse_kinematics(robot, np.array(start))
    s = Sensors(q[0], q[1], 0.0, 0.0, 3.058, 0.232, vx, 1.66, False, 0.0)
    swing = plan_swing(Ground(terrain, 0.0), robot, cfg, s, start, target)
    assert swing.via == (0.0, -cfg.swing_tuck_depth)  # over the edge: the tuck
    half = 0.5 * swing.times[0]
    lifted = swing_target(start, swing.via, target, half, swing.times, swing.drift)
    r = math.hypot(*lifted)
    if binds:
        vertical = (start[0] - vx * half, swing.via[1])  # straight up in the world: too far
        assert math.hypot(*vertical) > robot.workspace.r_max
        assert r == pytest.approx(robot.workspace.r_max, abs=1e-9)
        assert 0.0 < swing.drift < vx
    else:
        assert r < robot.workspace.r_max
        assert swing.drift == vx


def test_held_foot_rides_on_the_ballistic_com():
    """In flight the whole-robot CoM is ballistic, not the base: the foot held at the target
    sits at the CoM minus the landing pose's CoM offset, and moves with the CoM's velocity
    (the base's plus the legs' share of their joint motion)."""
    robot = load_robot()
    # at take-off: the foot, planted until now, moves down from the rising base at its speed
    q = np.array([0.3, 0.5])
    dq = np.linalg.solve(foot_jacobian(robot, q), [-1.0, -2.0])
    s = Sensors(*q, *dq, 0.1, 0.35, 1.0, 2.0, False, 0.0)
    com, com_vel = com_state(robot, q, np.array([s.x, s.z]), dq, np.array([s.vx, s.vz]))
    target = np.array([0.15, -0.25])
    foot = com - com_offset(robot, inverse_kinematics(robot, target)) + target
    x0, z0, vx, vz = landing_origin(robot, s, tuple(target))
    np.testing.assert_allclose([x0, z0], foot, atol=1e-9)
    np.testing.assert_allclose([vx, vz], com_vel, atol=1e-6)
    assert s.vz - vz > 0.015  # the extending leg's momentum: the CoM rises slower than the base


def flat_to(x: float) -> Segment:
    """Flat ground at z = 0 from x = -0.5 to ``x`` (m)."""
    return Segment(-0.5, 0.0, x, 0.0)


def _apex_case(depth: float):
    """A flight whose held foot peaks ``depth`` (m) under the top of a platform it entered
    through its wall; the platform ends at x = 0.5 m, above flat ground."""
    robot = load_robot()
    target = (0.2, -0.25)
    q = inverse_kinematics(robot, np.array(target))
    s = Sensors(q[0], q[1], 0.0, 0.0, 0.0, 0.3, 1.0, 1.5, False, 0.0)  # at rest: CoM = base
    t_apex = s.vz / GRAVITY
    z_apex = s.z + target[1] + s.vz**2 / (2 * GRAVITY)
    top = z_apex + depth
    terrain = Terrain(
        "platform",
        (Segment(-0.5, 0.0, 0.25, 0.0), Segment(0.25, top, 0.5, top), Segment(0.5, 0.0, 1.5, 0.0)),
        (1.0, 1.4),
        0.0,
    )
    swing = plan_swing(Ground(terrain, 0.0), robot, CFG.controller, s, (-0.05, -0.3), target)
    return swing, target, t_apex, s


def test_a_foot_peaking_just_under_a_top_lands_there_at_its_apex():
    """A jump planned to land at its apex that flies 1 cm low: the held foot never comes down
    onto the platform, it peaks 1 cm inside it. Within ``landing_reach`` it lands there: the
    target is lifted onto the top and reached at the apex (not early, where it would touch down
    short; hard-052, a 32 cm step, hit the platform's wall)."""
    swing, target, t_apex, _ = _apex_case(0.01)
    assert swing.target[0] == target[0]
    assert swing.target[1] - target[1] == pytest.approx(0.01, abs=2e-4)
    assert swing.times[2] == pytest.approx(t_apex, abs=FLIGHT_PREDICTION_STEP)


def test_a_foot_peaking_on_a_top_between_ticks_lands_there_at_its_apex():
    """A plan that lands at its apex exactly on a platform's top (the optimum rides the
    constraint): the held foot peaks 0.01 mm above the top, every 5 ms tick of the prediction
    just inside it. It lands there at its apex, the target as given (long-029: the prediction
    found no touchdown, the swing was timed for ``max_flight_time`` and the tucked foot hit
    the step's wall)."""
    swing, target, t_apex, _ = _apex_case(-1e-5)
    assert swing.target == target
    assert swing.t_land == pytest.approx(t_apex, abs=1e-9)
    assert swing.times[2] == pytest.approx(t_apex, abs=FLIGHT_PREDICTION_STEP)


def test_a_foot_meeting_an_up_slope_at_its_apex_lands_there():
    """A short hop planned to land at its apex on an up-slope (long-030's tenth jump): the
    held foot is above the slope, then meets it within the tick that holds the apex, the
    tick after it still a hair higher than the tick before. It lands there, at its apex (it
    had been taken for a path rising into the slope, which then never came out of it: no
    touchdown, the swing timed for ``max_flight_time``)."""
    vx, vz, k, t_meet = 1.0, GRAVITY * 0.0497, 0.3, 0.0495
    x0, z0 = 0.2, 0.05

    def path(t):
        return x0 + vx * t, z0 + vz * t - 0.5 * GRAVITY * t * t

    xm, zm = path(t_meet)  # the slope passes through the path here, just before the apex
    slope = Segment(-0.5, zm + k * (-0.5 - xm), 1.5, zm + k * (1.5 - xm))
    ground = Ground(Terrain("up-slope", (slope,), (1.0, 1.4), 0.0), 0.0)
    assert path(0.0)[1] > ground.height(x0)  # the held foot starts above the slope
    touchdown = predict_touchdown(ground, CFG.controller, (x0, z0, vx, vz))
    assert touchdown.apex
    assert touchdown.time == pytest.approx(vz / GRAVITY)
    assert touchdown.x == pytest.approx(path(vz / GRAVITY)[0])
    assert 0.0 <= touchdown.lift <= CFG.controller.landing_reach


def test_a_foot_peaking_deep_under_a_top_lands_beyond_it():
    """Deeper than ``landing_reach`` under the top, the foot flies on and lands on the ground
    past the platform, with the target as given."""
    assert CFG.controller.landing_reach < 0.03
    swing, target, _, s = _apex_case(0.03)
    assert swing.target == target
    # z of the point: s.z + target_z + vz t - g t²/2 = 0 past the platform
    z0 = s.z + target[1]
    t_land = (s.vz + math.sqrt(s.vz**2 + 2 * GRAVITY * z0)) / GRAVITY
    assert s.x + target[0] + s.vx * t_land > 0.5
    assert swing.times[2] == pytest.approx(
        CFG.controller.swing_end * t_land, abs=FLIGHT_PREDICTION_STEP
    )


def test_a_foot_rising_through_a_slope_does_not_land_on_it():
    """hard-003: the held foot starts on an up-slope and rises more steeply than it, then
    less: it goes back under the surface while still rising, 65 ms after take-off, and leaves
    the slope's end inside it. A touchdown comes down (the planner's ``landing_descent``), so
    it lands on the ground below, past the slope (timed by the slope, the swing ended at 0.05 s
    and the foot landed 38 cm short)."""
    robot = load_robot()
    target = (0.2, -0.3)
    q = inverse_kinematics(robot, np.array(target))
    s = Sensors(q[0], q[1], 0.0, 0.0, 0.0, 0.33, 1.47, 0.76, False, 0.0)  # CoM = base
    terrain = Terrain(
        "slope-then-drop",
        (
            Segment(-0.5, 0.0, 0.1, 0.0),
            Segment(0.1, 0.0, 0.31, 0.063),
            Segment(0.31, -0.15, 1.2, -0.15),
        ),
        (0.9, 1.1),
        0.0,
    )
    swing = plan_swing(Ground(terrain, 0.0), robot, CFG.controller, s, (-0.1, -0.33), target)
    z0 = s.z + target[1]
    t_land = (s.vz + math.sqrt(s.vz**2 + 2 * GRAVITY * (z0 + 0.15))) / GRAVITY
    assert swing.target == target
    assert swing.times[2] == pytest.approx(
        CFG.controller.swing_end * t_land, abs=FLIGHT_PREDICTION_STEP
    )


def test_a_foot_coming_down_at_a_corner_skims_over_it():
    """slopes-038's first hop, 7 mm high, is planned onto a slope down, 3.5 cm past where it
    begins. The held foot comes down onto the flat 6 mm before that corner: within
    ``corner_skim`` it skims over it and lands on the slope (timed by the flat, the foot
    landed 4.5 cm short and the next jump hit the slope)."""
    robot = load_robot()
    target = (-0.06, -0.343)
    q = inverse_kinematics(robot, np.array(target))
    s = Sensors(q[0], q[1], 0.0, 0.0, 0.1252, 0.3429, 1.185, 0.368, False, 0.0)  # CoM = base
    slope = Segment(0.16, 0.0, 0.432, -0.153)
    terrain = Terrain(
        "corner", (flat_to(0.16), slope, Segment(0.432, -0.153, 1.0, -0.153)), (0.6, 0.9), 0.0
    )
    x0, z0 = s.x + target[0], s.z + target[1]
    t_flat = 2 * s.vz / GRAVITY + 2 * z0 / s.vz  # back at z = 0 (z0 ~ 0)
    assert 0.15 < x0 + s.vx * t_flat < 0.16  # onto the flat, within corner_skim of its end
    cfg = CFG.controller
    swing = plan_swing(Ground(terrain, 0.0), robot, cfg, s, (-0.1, -0.34), target)
    x_land = x0 + s.vx * swing.times[2] / cfg.swing_end
    assert slope.x0 + cfg.corner_skim <= x_land <= slope.x1
    no_skim = dataclasses.replace(cfg, corner_skim=1e-6)
    early = plan_swing(Ground(terrain, 0.0), robot, no_skim, s, (-0.1, -0.34), target)
    assert early.times[2] / cfg.swing_end < t_flat + FLIGHT_PREDICTION_STEP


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
