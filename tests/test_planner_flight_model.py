"""Plans with a non-ballistic flight model: the shifts agree with the model, the plan and its
JSON carry them, check_plan verifies them, and the boom rig's model keeps the yaw momentum."""

import dataclasses
import math

import numpy as np
import pytest
from scipy.integrate import quad

from leg_env.env_config import load_env_config
from leg_env.hardware.boom import BoomFlight, BoomGeometry
from leg_env.robot import GRAVITY
from leg_env.terrain import load_terrain
from planners import MiqcpPlanner, Plan, check_plan
from planners.miqcp.config import load_planner_config
from planners.miqcp.flight_model import next_shift, plan_shift
from planners.plan import flight_arc

STAND_HEIGHT = load_env_config().stand_height
PUSH = 3.0
"""m/s², the forward acceleration of :func:`pushed_flight`."""


def pushed_flight(com, vel, times):
    """A flight pushed forward at PUSH m/s² all along (z ballistic)."""
    t = np.asarray(times, float)
    pos = np.asarray(com) + np.outer(t, vel)
    pos[:, 0] += PUSH * t**2 / 2
    pos[:, 1] -= GRAVITY * t**2 / 2
    v = np.stack([vel[0] + PUSH * t, vel[1] - GRAVITY * t], axis=-1)
    return pos, v


@pytest.fixture(scope="module")
def plans(robot):
    """flat's 1-jump plan, ballistic and with the pushed flight."""
    terrain = load_terrain("flat")
    ballistic = MiqcpPlanner(robot, terrain, stand_height=STAND_HEIGHT).plan(n_jumps=1)
    pushed = MiqcpPlanner(robot, terrain, stand_height=STAND_HEIGHT, flight=pushed_flight).plan(
        n_jumps=1
    )
    return terrain, ballistic, pushed


def test_a_plan_lands_where_the_flight_model_flies_from_its_take_off(robot, plans):
    terrain, ballistic, pushed = plans
    cfg = load_planner_config()
    assert pushed.feasible and check_plan(pushed, robot, terrain).ok
    assert pushed.stats.flight_model_residual <= cfg.flight_model_tolerance
    j = pushed.jumps[0]
    pos, _ = pushed_flight(j.com_takeoff, j.vel_takeoff, [j.flight_time])
    np.testing.assert_allclose(j.com_landing, pos[0], atol=cfg.flight_model_tolerance)
    assert j.flight_shift[0] == pytest.approx(PUSH * j.flight_time**2 / 2, abs=1e-3)
    # the push carries the CoM forward, so the planner takes off slower than without it
    assert j.vel_takeoff[0] < ballistic.jumps[0].vel_takeoff[0] - 0.05
    assert ballistic.jumps[0].flight_shift == (0.0, 0.0, 0.0, 0.0)
    assert ballistic.stats.flight_model_iterations is None


def test_the_shift_is_in_the_plans_json_only_where_there_is_one(plans):
    _, ballistic, pushed = plans
    assert "flight_shift" not in ballistic.to_dict()["jumps"][0]  # docs/design.md's plan, as it is
    assert pushed.to_dict()["jumps"][0]["flight_shift"] == list(pushed.jumps[0].flight_shift)
    assert Plan.from_json(pushed.to_json()).jumps == pushed.jumps


def test_check_plan_flags_a_landing_without_its_shift(robot, plans):
    terrain, _, pushed = plans
    j = dataclasses.replace(pushed.jumps[0], flight_shift=(0.0, 0.0, 0.0, 0.0))
    chk = check_plan(dataclasses.replace(pushed, jumps=(j,)), robot, terrain)
    assert not chk.ok
    assert any(v.startswith("jump 0: flight's landing") for v in chk.violations), chk.violations


def test_the_planned_arc_runs_from_take_off_to_the_shifted_landing(plans):
    _, _, pushed = plans
    j = pushed.jumps[0]
    ends = flight_arc(j, np.array([0.0, j.flight_time]))
    np.testing.assert_allclose(ends, [j.com_takeoff, j.com_landing], atol=1e-12)


def test_without_an_agreeing_plan_in_the_iterations_the_count_has_none(robot):
    terrain = load_terrain("flat")
    cfg = load_planner_config(overrides={"flight_model_iterations": 1})
    planner = MiqcpPlanner(robot, terrain, cfg, stand_height=STAND_HEIGHT, flight=pushed_flight)
    plan = planner.plan(n_jumps=1)
    assert plan.status == "infeasible" and not plan.jumps
    assert plan.message.startswith(
        "1 jump(s): no plan's flights agree with the flight model within 0.005 m after 1 plan(s)"
    )
    assert plan.stats.flight_model_residual > cfg.flight_model_tolerance


def test_a_shift_no_plan_meets_at_the_first_plans_flight_times_leaves_no_plan(robot, plans):
    """flat's 1-jump plan from rest lands on the goal's near edge at its least impulse; a
    model that lands slower take-offs 5 cm short leaves no plan at that flight time, and the
    message says it was the flight model's shift."""
    v_ballistic = plans[1].jumps[0].vel_takeoff[0]

    def contrary(com, vel, times):
        pos, v = _ballistic(com, vel, times)
        pos[:, 0] += 0.05 if vel[0] > v_ballistic - 0.01 else -0.05
        return pos, v

    terrain = load_terrain("flat")
    planner = MiqcpPlanner(robot, terrain, stand_height=STAND_HEIGHT, flight=contrary)
    plan = planner.plan(n_jumps=1)
    assert plan.status == "infeasible" and not plan.jumps
    assert plan.message.startswith(
        "1 jump(s) infeasible (with the flight model's shifts at the first plan's flight times)"
    )


def test_next_shift_solves_a_linear_map_in_two_steps():
    """With the model's shift linear in the one tried (s ↦ 0.3 − 0.6 s), one plain step and one
    secant step land on its fixed point 0.3 / 1.6."""
    flown_of = lambda s: 0.3 - 0.6 * s  # noqa: E731
    tried = [np.zeros(3)]
    flown = [flown_of(tried[0])]
    tried.append(next_shift(tried, flown))
    np.testing.assert_allclose(tried[1], 0.3)
    flown.append(flown_of(tried[1]))
    np.testing.assert_allclose(next_shift(tried, flown), 0.3 / 1.6)


def test_plan_shift_is_zero_for_a_ballistic_model(plans):
    shift = plan_shift(plans[1], _ballistic, (0.5, 0.75))
    assert shift.shape == (1, 6)
    np.testing.assert_allclose(shift, 0.0, atol=1e-12)


def _ballistic(com, vel, times):
    t = np.asarray(times, float)
    pos = np.asarray(com) + np.outer(t, vel)
    pos[:, 1] -= GRAVITY * t**2 / 2
    return pos, np.stack([np.full_like(t, vel[0]), vel[1] - GRAVITY * t], axis=-1)


GEOMETRY = BoomGeometry(radius=1.25, pivot_height=-0.012, mount_angle=math.radians(12.1))


def test_the_booms_flight_keeps_the_yaw_momentum():
    """x = R·ψ speeds up as the boom pitches up, by cos²φ₀ / cos²φ (the yaw momentum kept),
    and slows again as it comes down; z is ballistic."""
    flight = BoomFlight(GEOMETRY)
    com, vel = (0.6, 0.57), (1.3, 2.6)
    t = np.linspace(0.0, 0.45, 10)
    pos, v = flight(com, vel, t)
    np.testing.assert_allclose(pos[:, 1], com[1] + vel[1] * t - GRAVITY * t**2 / 2, atol=1e-12)
    np.testing.assert_allclose(v[:, 1], vel[1] - GRAVITY * t, atol=1e-12)
    cos2 = 1 - ((pos[:, 1] - GEOMETRY.pivot_height) / GEOMETRY.radius) ** 2
    np.testing.assert_allclose(v[:, 0] * cos2, vel[0] * cos2[0], rtol=1e-9)
    assert v[:, 0].max() > 1.5 * vel[0]  # paper-2's jump up to the platform: 27° → 45°

    def speed(s):  # ẋ at time s, from the pitch of the ballistic height
        z = com[1] + vel[1] * s - GRAVITY * s**2 / 2
        return vel[0] * cos2[0] / (1 - ((z - GEOMETRY.pivot_height) / GEOMETRY.radius) ** 2)

    flown = [com[0] + quad(speed, 0.0, s, epsabs=1e-12)[0] for s in t]
    np.testing.assert_allclose(pos[:, 0], flown, atol=1e-6)


def test_a_flight_out_of_the_booms_reach_is_refused():
    with pytest.raises(ValueError, match="leaves the boom's reach"):
        BoomFlight(GEOMETRY)((0.0, 0.5), (0.0, 6.0), np.array([0.5]))
