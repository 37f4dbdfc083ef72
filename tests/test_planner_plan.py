import dataclasses
import json
import re

import numpy as np
import pytest

from leg_env import bezier
from leg_env.action import load_action_bounds
from leg_env.env_config import load_env_config
from leg_env.terrain import Segment, Terrain, load_terrain
from planners import MiqcpPlanner, Plan, TouchdownState, check_plan, load_planner_config
from planners.plan import PlanStats, flight_arc, stance_profile
from planners.status import NlpStatus, PlanStatus, SolveStatus

STAND_HEIGHT = load_env_config().stand_height
"""m: the env's standing height, the planner's at-rest start."""


@pytest.fixture(scope="module")
def plan_flat(robot):
    """A checked 2-jump plan on flat ground: jump 1 lands on the goal's edge."""
    terrain = load_terrain("flat")
    plan = MiqcpPlanner(robot, terrain, stand_height=STAND_HEIGHT).plan(n_jumps=2)
    assert check_plan(plan, robot, terrain).ok
    return terrain, plan


def test_json_round_trip(plan_flat):
    _, plan = plan_flat
    text = plan.to_json()
    again = Plan.from_json(text)
    assert again == plan or again.to_json() == text
    assert again.to_json() == text
    keys = set(plan.to_dict())
    assert {
        "status",
        "solver",
        "solve_time_s",
        "build_time_s",
        "objective",
        "robot",
        "terrain",
        "jumps",
        "final",
    } <= keys


def test_json_status_is_its_string_and_the_message_lives_in_stats(plan_flat):
    _, plan = plan_flat
    failed = dataclasses.replace(plan, status=PlanStatus.ERROR, message="why it failed")
    data = json.loads(failed.to_json())
    assert data["status"] == "error" and data["stats"]["message"] == "why it failed"
    again = Plan.from_json(failed.to_json())
    assert again.status is PlanStatus.ERROR and again.message == "why it failed"
    assert again.stats == plan.stats
    with pytest.raises(ValueError, match=r"malformed value \(status must be one of \['optimal', "):
        Plan.from_json(json.dumps({**data, "status": "solved"}))
    with pytest.raises(ValueError, match=r"stats.message: expected a string, found 3"):
        Plan.from_json(json.dumps({**data, "stats": {**data["stats"], "message": 3}}))
    with pytest.raises(ValueError, match=r"status must be a PlanStatus, .* found 'optimal'"):
        dataclasses.replace(plan, status="optimal")
    with pytest.raises(ValueError, match=r"stats must be a PlanStats, found \{'message'"):
        dataclasses.replace(plan, stats={"message": "twice"})


def test_every_statistic_round_trips_through_the_json_typed(plan_flat, every_stat):
    _, plan = plan_flat
    full = dataclasses.replace(plan, stats=every_stat, message="why")
    data = json.loads(full.to_json())
    names = [f.name for f in dataclasses.fields(PlanStats)]
    assert list(data["stats"]) == [*names, "message"]  # declaration order, the message last
    assert data["stats"]["whole_course"][1] == {
        "jumps": 2,
        "status": "optimal",
        "solve_time_s": 1.5,
    }
    again = Plan.from_json(full.to_json())
    assert again == full
    assert again.stats.nlp_status is NlpStatus.CHECK_FAILED
    assert again.stats.whole_course[0].status is SolveStatus.INFEASIBLE
    assert again.stats.check_violations == every_stat.check_violations  # a tuple, as written


def test_only_the_statistics_a_planner_set_are_written(plan_flat):
    _, plan = plan_flat
    data = json.loads(plan.to_json())
    assert None not in data["stats"].values()
    assert "nlp_status" not in data["stats"] and plan.stats.nlp_status is None
    assert data["stats"]["n_jumps"] == 2 and data["stats"]["program"] == plan.stats.program
    assert PlanStats(decisions=4).to_dict() == {"decisions": 4}


def test_a_stats_object_in_another_key_order_reads_the_same(plan_flat):
    """The NLP wrote its statistics in an order of its own before they were a PlanStats."""
    _, plan = plan_flat
    data = json.loads(plan.to_json())
    data["stats"] = {
        "nlp_status": "no_warm_start",
        "init": "miqcp",
        "init_time_s": 2.0,
        "message": "no MIQCP plan to start from",
    }
    again = Plan.from_json(json.dumps(data))
    assert again.stats == PlanStats(
        nlp_status=NlpStatus.NO_WARM_START, init="miqcp", init_time_s=2.0
    )
    assert again.message == "no MIQCP plan to start from"
    assert json.loads(again.to_json())["stats"] == data["stats"]


@pytest.mark.parametrize(
    "stats, error",
    [
        ({"rounds": 1, "sequnces": 2}, r"stats: unknown key\(s\) \['sequnces'\]; valid keys are "),
        ({"rounds": "4"}, r"stats.rounds: expected an integer, found '4'"),
        ({"nlp_status": "solved"}, r"stats.nlp_status: expected one of \['local_optimum', "),
        ({"whole_course": [{"jumps": 1}]}, r"stats.whole_course\[0\]: missing key 'status'"),
        ([1, 2], r"stats: expected an object, found \[1, 2\]"),
    ],
)
def test_a_malformed_statistic_is_named(plan_flat, stats, error):
    _, plan = plan_flat
    data = {**json.loads(plan.to_json()), "stats": stats}
    with pytest.raises(ValueError, match=r"plan JSON: malformed value \(" + error):
        Plan.from_json(json.dumps(data))


def test_actions_reproduce_takeoff(robot, plan_flat):
    _, plan = plan_flat
    for j, a in zip(plan.jumps, plan.actions()):
        acc = np.stack([a.grf_x_coeffs(), a.grf_z_coeffs(robot.weight)]) / robot.mass
        acc[1] -= 9.81
        vel = bezier.integrate(acc, j.stance_time, np.array(j.vel_touchdown))
        pos = bezier.integrate(vel, j.stance_time, np.array(j.com_touchdown))
        np.testing.assert_allclose(pos[:, -1], j.com_takeoff, atol=1e-9)
        np.testing.assert_allclose(vel[:, -1], j.vel_takeoff, atol=1e-9)
    nxt = plan.final["foothold"]
    np.testing.assert_allclose(
        plan.actions()[-1].foot_target, np.subtract(nxt, plan.jumps[-1].com_landing)
    )


def _jump(plan: Plan, i: int, **changes) -> Plan:
    """``plan`` with jump ``i`` changed."""
    jumps = list(plan.jumps)
    jumps[i] = dataclasses.replace(jumps[i], **changes)
    return dataclasses.replace(plan, jumps=tuple(jumps))


def _shift(v, dx=0.0, dz=0.0) -> tuple[float, float]:
    return (v[0] + dx, v[1] + dz)


def _flagged(plan, robot, terrain, pattern, only=True, **kw) -> None:
    """check_plan flags ``plan`` with a violation matching ``pattern``; with ``only``, with
    that violation alone."""
    chk = check_plan(plan, robot, terrain, **kw)
    assert not chk.ok
    assert any(re.fullmatch(pattern, v) for v in chk.violations), chk.violations
    if only:
        assert len(chk.violations) == 1, chk.violations


def test_check_plan_flags_a_plan_without_a_solution(robot, plan_flat):
    terrain, plan = plan_flat
    infeasible = dataclasses.replace(plan, status=PlanStatus.INFEASIBLE)
    _flagged(infeasible, robot, terrain, r"plan status is 'infeasible'")
    for empty in (dataclasses.replace(plan, jumps=()), dataclasses.replace(plan, final=None)):
        _flagged(empty, robot, terrain, r"plan has no jumps or no final foothold")


@pytest.mark.parametrize(
    "name, moved",
    [
        ("foothold", lambda s: {"foothold": _shift(s.foothold, dx=1e-3)}),
        ("com_touchdown", lambda s: {"com": _shift(s.com, dz=1e-3)}),
        ("vel_touchdown", lambda s: {"com_vel": _shift(s.com_vel, dx=1e-3)}),
    ],
)
def test_check_plan_flags_a_first_touchdown_off_the_start(robot, plan_flat, name, moved):
    terrain, plan = plan_flat
    start = TouchdownState.at_rest(terrain, STAND_HEIGHT)
    assert check_plan(plan, robot, terrain, start=start).ok
    off = dataclasses.replace(start, **moved(start))
    _flagged(
        plan, robot, terrain, rf"jump 0: {name} \[.*\] differs from the start state .*", start=off
    )


def test_check_plan_flags_footholds_off_their_segment(robot, plan_flat):
    terrain, plan = plan_flat
    _flagged(_jump(plan, 1, segment=3), robot, terrain, r"jump 1: segment 3 does not exist")
    final = dataclasses.replace(plan, final={**plan.final, "segment": -1})
    _flagged(final, robot, terrain, r"final: segment -1 does not exist")
    # the same plan on ground whose first segment begins past the first foothold (x = 0)
    late = Terrain("late", (Segment(0.05, 0.0, 2.0, 0.0),), terrain.goal, 0.1)
    _flagged(plan, robot, late, r"jump 0: foothold x=0\.0000 off segment 0 \[0\.05, 2\.0\]")
    raised = _jump(plan, 1, foothold=_shift(plan.jumps[1].foothold, dz=1e-3))
    _flagged(raised, robot, terrain, r"jump 1: foothold z=0\.00100 not on segment 0 \(z=0\.00000\)")


def test_check_plan_flags_wrong_grf_coefficients(robot, plan_flat):
    terrain, plan = plan_flat
    j = plan.jumps[1]
    _flagged(
        _jump(plan, 1, grf_x=j.grf_x[:5]),
        robot,
        terrain,
        r"jump 1: expected 6 GRF coefficients per axis",
    )
    fixed = _jump(plan, 1, grf_x=(*j.grf_x[:5], 1.0))
    pattern = r"jump 1: fixed coefficients grf_x\[0\], grf_x\[5\], grf_z\[5\] must be 0"
    _flagged(fixed, robot, terrain, pattern, only=False)  # the take-off moves too
    weight = _jump(plan, 1, grf_z=(j.grf_z[0] + 1.0, *j.grf_z[1:]))
    _flagged(weight, robot, terrain, r"jump 1: grf_z\[0\]=.* must be m·g = .*", only=False)
    bounds = load_action_bounds()
    strong = _jump(plan, 1, grf_z=(*j.grf_z[:4], bounds.f_max + 1.0, 0.0))
    pattern = rf"jump 1: GRF coefficients outside the action box ±{bounds.f_max} N"
    _flagged(strong, robot, terrain, pattern, only=False)


def test_check_plan_flags_a_take_off_the_grf_does_not_reach(robot, plan_flat):
    terrain, plan = plan_flat
    j = plan.jumps[1]  # the last jump: moving its take-off and landing alike moves nothing else
    moved = _jump(
        plan,
        1,
        com_takeoff=_shift(j.com_takeoff, dz=1e-4),
        com_landing=_shift(j.com_landing, dz=1e-4),
    )
    _flagged(moved, robot, terrain, r"jump 1: integrated take-off CoM \[.*\] != .*")
    dv, tf = 1e-3, j.flight_time  # faster: the foot target is on the action box's edge
    faster = _jump(
        plan,
        1,
        vel_takeoff=_shift(j.vel_takeoff, dx=dv),
        com_landing=_shift(j.com_landing, dx=dv * tf),
    )
    _flagged(faster, robot, terrain, r"jump 1: integrated take-off velocity \[.*\] != .*")


def test_check_plan_flags_a_landing_off_the_ballistic_flight(robot, plan_flat):
    terrain, plan = plan_flat
    j = plan.jumps[1]
    long = _jump(plan, 1, com_landing=_shift(j.com_landing, dx=1e-3))  # short: the foot
    _flagged(long, robot, terrain, r"jump 1: flight's landing \[.*\] != planned .*")  # target
    # would leave the action box, on whose edge it is
    backwards = _jump(plan, 1, flight_time=-j.flight_time)
    _flagged(backwards, robot, terrain, r"jump 1: flight's landing .*", only=False)


def test_check_plan_flags_a_touchdown_off_the_last_landing(robot, plan_flat):
    terrain, plan = plan_flat
    j = plan.jumps[0]
    # jump 0 lands elsewhere (its flight made ballistic again): jump 1 does not start there
    tf = j.flight_time + 1e-3
    arc = flight_arc(j, np.array([tf]))[0]
    later = _jump(plan, 0, flight_time=tf, com_landing=(float(arc[0]), float(arc[1])))
    chk = check_plan(later, robot, terrain)
    assert "jump 1: com_touchdown != landing of jump 0" in chk.violations
    assert "jump 1: vel_touchdown != landing velocity of jump 0" in chk.violations
    assert not any(v.startswith("jump 0") for v in chk.violations), chk.violations


def test_check_plan_flags_a_stance_out_of_the_workspace(robot, plan_flat):
    terrain, plan = plan_flat
    j = plan.jumps[1]
    far = _jump(plan, 1, foothold=_shift(j.foothold, dx=0.12))
    _flagged(far, robot, terrain, r"jump 1: CoM leaves the workspace at t=.* s \(margin -.* m\)")
    short = dataclasses.replace(plan, final={**plan.final, "foothold": [0.8, 0.0]})
    _flagged(
        short, robot, terrain, r"final: touchdown CoM-foot \[.*\] outside the workspace", only=False
    )


def test_check_plan_flags_the_true_torque_ratio(robot, plan_flat):
    terrain, plan = plan_flat
    worst = check_plan(plan, robot, terrain).worst_torque_ratio
    tau = 0.9 * worst * robot.torque_limit.hip  # a leg 10 % too weak for this plan
    weak = dataclasses.replace(
        robot, torque_limit=dataclasses.replace(robot.torque_limit, hip=tau, knee=tau)
    )
    chk = check_plan(plan, weak, terrain)
    assert not chk.ok and chk.worst_torque_ratio > 1
    assert all(re.fullmatch(r"jump [01]: torque ratio .* > 1 at t=.* s", v) for v in chk.violations)


def test_check_plan_flags_forces_off_the_ground_and_out_of_the_cone(robot, plan_flat):
    terrain, plan = plan_flat
    slippery = dataclasses.replace(robot, friction=0.01)  # jump 0 pushes 20 N forward
    chk = check_plan(plan, slippery, terrain)
    assert chk.violations == ("jump 0: GRF outside the friction cone (μ=0.01)",)
    # the last jump pulls on the ground at the end of its stance, its flight made to follow
    j = plan.jumps[1]
    pull = dataclasses.replace(j, grf_z=(*j.grf_z[:4], -2.0, 0.0))
    p, v, _ = stance_profile(robot, pull, np.array([j.stance_time]))
    pull = dataclasses.replace(pull, com_takeoff=tuple(p[0]), vel_takeoff=tuple(v[0]))
    land = flight_arc(pull, np.array([j.flight_time]))[0]
    pulled = _jump(
        plan,
        1,
        **{k: getattr(pull, k) for k in ("grf_z", "com_takeoff", "vel_takeoff")},
        com_landing=(float(land[0]), float(land[1])),
    )
    _flagged(pulled, robot, terrain, r"jump 1: normal force -.* N < 0", only=False)


def test_check_plan_flags_a_foot_target_outside_the_action_box(robot, plan_flat):
    terrain, plan = plan_flat
    bounds = load_action_bounds()
    lo, hi = bounds.foot_target_x
    narrow = dataclasses.replace(bounds, foot_target_x=(lo, lo + 1e-3))
    chk = check_plan(plan, robot, terrain, bounds=narrow)
    assert chk.violations and all(
        re.fullmatch(r"jump [01]: foot_target \[.*\] outside the action box", v)
        for v in chk.violations
    )
    moved = dataclasses.replace(plan, final={**plan.final, "foothold": [0.5 + hi, 0.0]})
    chk = check_plan(moved, robot, terrain)
    assert "jump 1: foot_target" in " ".join(chk.violations)


def test_check_plan_flags_a_final_foothold_outside_the_goal(robot, plan_flat):
    terrain, plan = plan_flat
    moved = dataclasses.replace(plan, final={"segment": 0, "foothold": [0.45, 0.0]})
    _flagged(
        moved,
        robot,
        terrain,
        r"final: foothold x=0\.4500 not in the goal \[0\.5, 0\.8\]",
        only=False,
    )


def test_check_plan_evaluates_the_planners_dense_instants(robot, plan_flat):
    terrain, plan = plan_flat
    dense = load_planner_config().dense_check  # where the planner guarantees torque and Ω
    times, ratio = check_plan(plan, robot, terrain).torque_ratio[0]
    assert len(times) == len(ratio) == dense
    assert times[0] == 0 and times[-1] == plan.jumps[0].stance_time
    times, _ = check_plan(plan, robot, terrain, instants=11).torque_ratio[0]
    np.testing.assert_allclose(times, np.linspace(0, plan.jumps[0].stance_time, 11))


@pytest.mark.parametrize("terrain", ["paper-1", "paper-2"])
def test_the_jumps_impulse_terms_sum_to_the_programs_objective(terrain, make_planner):
    """PlanJump.impulse is the MIQCP's objective term (the receding chain and the NLP report
    their objective through it): summed over an optimal plan it is the solver's objective."""
    plan = make_planner(load_terrain(terrain)).plan()
    assert plan.status is PlanStatus.OPTIMAL
    assert sum(j.impulse for j in plan.jumps) == pytest.approx(plan.objective, rel=1e-6)
