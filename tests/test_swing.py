"""The swing's foot path and the touchdown prediction that times it (:mod:`leg_env.swing`),
against hand-computed paths: no simulation."""

import dataclasses
import math

import numpy as np
import pytest

from leg_env.backend import Sensors
from leg_env.env_config import load_env_config
from leg_env.ground import Ground
from leg_env.robot import (
    GRAVITY,
    com_offset,
    com_state,
    foot_jacobian,
    inverse_kinematics,
    load_robot,
)
from leg_env.swing import (
    FLIGHT_PREDICTION_STEP,
    landing_origin,
    plan_swing,
    predict_touchdown,
    swing_target,
)
from leg_env.terrain import Segment, Terrain

CFG = load_env_config()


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
