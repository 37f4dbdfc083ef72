"""The course graph (landing cells, cost-to-go, the receding horizon's targets) and the planner
policy's receding horizon on a course longer than its horizon."""

import itertools
import json
import math

import gymnasium as gym
import numpy as np
import pytest

import leg_env  # noqa: F401
from agents.suites import load_suite
from leg_env.config import ConfigError
from leg_env.episode import run_episode
from leg_env.terrain import Segment, Terrain, load_terrain
from planners.course import CourseGraph, JumpReach
from planners.miqcp import load_planner_config
from planners.plan import TouchdownState
from planners.policy import PlannerPolicy
from planners.policy_config import load_policy_config

COURSE = Terrain(
    "four-platforms",
    (
        Segment(-0.5, 0.0, 0.3, 0.0),
        Segment(0.5, 0.05, 0.95, 0.05),
        Segment(1.15, 0.0, 1.6, 0.0),
        Segment(1.8, 0.1, 2.7, 0.1),
    ),
    (2.15, 2.45),
    0.0,
)
"""Four platforms between 20 cm gaps, the goal 2.2 m ahead: beyond one jump of the graph."""


def _graph(terrain):
    pc = load_policy_config()
    return CourseGraph.build(terrain, load_planner_config(), pc.horizon_reach, pc.horizon_cell)


def test_cost_to_go_counts_graph_jumps_to_the_goal():
    g = _graph(load_terrain("course-9m"))
    goal = [c for c in g.cells if c.goal]
    assert len(goal) == 1 and g.cost_to_go[g.cells.index(goal[0])] == 0
    reach = g.reach.forward
    for cell, cost in zip(g.cells, g.cost_to_go):
        assert cell.goal or cell.hi - cell.lo <= 0.1 + 1e-9
        if cost < math.inf and not cell.goal:  # one jump on: a cell one fewer from the goal
            nxt = [d for d, c in zip(g.cells, g.cost_to_go) if c == cost - 1 and g.links(cell, d)]
            assert nxt and all(d.lo - cell.hi <= reach for d in nxt)
    start = g.from_foothold(0.0, 0)
    # 8 m at most 1 m + a platform per jump: more jumps than fewest-jumps mode tries
    assert 4 < g.goal_jumps(start) < math.inf


def test_targets_rank_by_terminal_cost_and_span_segments():
    g = _graph(load_terrain("course-9m"))
    here = g.from_foothold(0.0, 0)
    targets = g.targets(here, 2)
    assert targets and all(t.jumps <= 2 and not t.cell.goal for t in targets)
    costs = [t.cost for t in targets]
    assert costs == sorted(costs)  # never a dearer target before a cheaper one
    assert costs[0] == g.goal_jumps(here)  # the best lies on a shortest path
    for cost in set(costs):  # within a cost, each segment's best first
        tier = [t for t in targets if t.cost == cost]
        firsts = {t.cell.segment for t in tier}
        assert len({t.cell.segment for t in tier[: len(firsts)]}) == len(firsts)
    for t in targets:  # the terminal cost: jumps there, then the cell's cost-to-go
        assert t.cost == t.jumps + g.cost_to_go[g.cells.index(t.cell)]
    # within reach, the goal is the only best target
    last = g.from_foothold(7.2, 9)
    assert g.targets(last, 2)[0].cell.goal


def test_spans_merge_a_segment_s_cells_of_one_cost():
    g = _graph(load_terrain("course-9m"))
    here = g.from_foothold(0.0, 0)
    cells, spans = g.targets(here, 2), g.spans(here, 2)
    assert [t.cost for t in spans] == sorted(t.cost for t in spans)
    assert len(spans) < len(cells)
    for t in spans:  # each the union of the cells it covers, all of its cost and jumps
        ours = [c for c in cells if c.cell.segment == t.cell.segment]
        inside = sorted((c for c in ours if t.cell.lo <= c.cell.centre <= t.cell.hi),
                        key=lambda c: c.cell.lo)  # fmt: skip
        assert math.isclose(inside[0].cell.lo, t.cell.lo)
        assert math.isclose(inside[-1].cell.hi, t.cell.hi)
        assert all((c.cost, c.jumps) == (t.cost, t.jumps) for c in inside)
    for a, b in itertools.pairwise(sorted(spans, key=lambda t: t.cell.lo)):  # maximal runs
        assert not (a.cell.segment == b.cell.segment and (a.cost, a.jumps) == (b.cost, b.jumps)
                    and math.isclose(a.cell.hi, b.cell.lo))  # fmt: skip


def test_an_unreachable_goal_leaves_no_target():
    high = Terrain(
        "wall", (Segment(-0.5, 0.0, 0.5, 0.0), Segment(0.5, 2.0, 1.5, 2.0)), (1.0, 1.3), 0.0
    )
    g = _graph(high)
    assert g.goal_jumps(g.from_foothold(0.0, 0)) == math.inf
    assert g.targets(g.from_foothold(0.0, 0), 3) == []
    with pytest.raises(ValueError, match="forward must be > 0 m"):
        JumpReach(0.0, 0.3, 0.3)


def test_receding_horizon_reaches_the_goal_of_a_course_beyond_its_horizon():
    env = gym.make("LegJump-v3", terrain=COURSE)
    # fewest-jumps mode up to one jump: the graph's two jumps to the goal lie beyond it
    policy = PlannerPolicy(env, mode="replan", max_jumps=1)
    result = run_episode(env.unwrapped, policy)
    assert policy.receding
    assert result.success, result.failure
    horizon = policy.policy_config.horizon_jumps
    assert all(len(p.jumps) <= horizon for p in policy.plans)
    assert any(not t.cell.goal for t in policy.targets) and policy.targets[-1].cell.goal
    assert len(result.jumps) >= 2
    assert np.median(result.landing_errors) < 0.03


def test_a_start_beyond_the_horizon_recedes_where_its_first_jump_progresses():
    """wild-000: the course graph puts the goal three jumps out, within the planner's
    max_jumps but beyond the horizon's two. The first decision is the receding horizon's (a
    window of two jumps, not the fewest-jumps search up to three over the whole course), and
    its first jump lands where the graph needs fewer jumps to the goal."""
    env = gym.make("LegJump-v3", terrain=load_suite("wild").terrain(0))
    obs, _ = env.reset(seed=0)
    policy = PlannerPolicy(env)
    horizon = policy.horizon()
    start = policy.planning_start(policy.touchdown_state())
    assert horizon.goal_jumps(start) == 3 == policy.config.max_jumps
    policy.predict(obs)
    plan = policy.plans[-1]
    assert policy.receding and len(plan.jumps) <= policy.policy_config.horizon_jumps
    assert horizon.progresses(start, plan, start.segment)


def test_a_start_whose_receding_first_jump_is_a_hop_in_place_plans_the_whole_course():
    """steps-039: the goal needs three jumps and the graph says one. The receding horizon's
    best plan (two jumps to the tread before the drop) opens with a hop in place, which from
    the next touchdown it would fly again until the jumps run out; so that start plans by the
    fewest-jumps search, three jumps to the goal, and the episode succeeds."""
    env = gym.make("LegJump-v3", terrain=load_suite("steps").terrain(39))
    env.reset(seed=39)
    policy = PlannerPolicy(env)
    horizon = policy.horizon()
    start = policy.planning_start(policy.touchdown_state())
    found = horizon.plan(start)
    assert found is not None and not horizon.progresses(start, found[0], found[2])
    result = run_episode(env.unwrapped, policy, seed=39)
    assert not policy.receding and len(policy.initial_plan.jumps) == 3
    assert result.success, result.failure


def test_short_courses_do_not_recede():
    env = gym.make("LegJump-v3", terrain="paper-1")
    policy = PlannerPolicy(env, mode="replan")
    result = run_episode(env.unwrapped, policy)
    assert result.success and not policy.receding and policy.targets == []


def test_bad_horizon_config_names_the_field(tmp_path, monkeypatch):
    from leg_env.config import config_dir, from_dict, load_yaml
    from planners.policy_config import PolicyConfig

    data = load_yaml(config_dir() / "planner" / "policy.yaml")
    data["horizon_reach"] = {**data["horizon_reach"], "up": -0.1}
    with pytest.raises(ConfigError, match=r"horizon_reach.*up must be > 0 m, found -0.1"):
        from_dict(PolicyConfig, data, "policy.yaml")
    data = load_yaml(config_dir() / "planner" / "policy.yaml")
    data["horizon_jumps"] = 0
    with pytest.raises(ConfigError, match=r"horizon_jumps must be >= 1 or null, found 0"):
        from_dict(PolicyConfig, data, "policy.yaml")


def test_whole_course_mode_proves_the_fewest_jumps_and_refines_its_sequence():
    from leg_env.env_config import load_env_config
    from leg_env.robot import load_robot
    from planners import MiqcpPlanner, check_plan
    from planners.miqcp.whole_course import plan_whole_course

    robot, terrain = load_robot(None), load_terrain("paper-2")
    stand = load_env_config().stand_height
    cfg = load_planner_config()
    plan = plan_whole_course(MiqcpPlanner(robot, terrain, cfg, stand_height=stand))
    fewest = MiqcpPlanner(robot, terrain, cfg, stand_height=stand).plan()
    assert plan.feasible and len(plan.jumps) == len(fewest.jumps)
    tried = plan.stats.whole_course
    assert [t.status for t in tried[:-1]] == ["infeasible"] * (len(plan.jumps) - 1)
    bound = plan.stats.samples_objective
    assert bound <= plan.objective * (1 + cfg.mip_gap)  # refinement rows only add
    assert plan.stats.refinement_gap == pytest.approx(plan.objective / bound - 1)
    assert check_plan(plan, robot, terrain).ok


@pytest.mark.parametrize("terrain", ["stone-down", "slope-27-ledge"])
def test_steep_and_sloped_footholds_hold_in_closed_loop(terrain):
    env = gym.make("LegJump-v3", terrain=terrain)
    result = run_episode(env.unwrapped, PlannerPolicy(env, mode="replan"))
    assert result.success, result.failure


def test_observation_sees_the_course_ahead_as_far_as_configured():
    env = gym.make("LegJump-v3", terrain="course-9m", n_obs_segments=8)
    obs, _ = env.reset(seed=0)
    assert obs.shape == (5 + 5 * 8 + 4,)
    segs = env.unwrapped.terrain.segments
    present = obs[5 : 5 + 5 * 8].reshape(8, 5)
    assert present[:, 4].tolist() == [1.0] * 8  # eight segments ahead of the start
    assert present[7, 2] == pytest.approx(segs[7].x1 - 0.0)  # the eighth's end, from the foot
    assert obs[-4] == pytest.approx(env.unwrapped.terrain.goal[0])  # the goal, 7.8 m ahead


def test_whole_course_mode_goes_on_where_a_count_has_no_plan_within_the_true_limits():
    """On the four platforms two jumps have a plan in the samples' program but none within
    the true limits (the enumerating search says so too): the mode goes on to three jumps,
    the fewest the enumerating search finds."""
    from leg_env.env_config import load_env_config
    from leg_env.robot import load_robot
    from planners import MiqcpPlanner, check_plan
    from planners.miqcp.whole_course import plan_whole_course

    robot, stand, cfg = load_robot(None), load_env_config().stand_height, load_planner_config()
    planner = MiqcpPlanner(robot, COURSE, cfg, stand_height=stand)
    start = TouchdownState.at_rest(COURSE, stand)
    assert not planner.plan(start, 2).feasible
    plan = plan_whole_course(planner)
    assert plan.feasible and len(plan.jumps) == len(planner.plan(start).jumps) == 3
    assert [t.status for t in plan.stats.whole_course] == ["infeasible", "optimal", "optimal"]
    assert check_plan(plan, robot, COURSE).ok


def test_plan_command_goes_on_beyond_fewest_jumps_mode(tmp_path, capfd):
    from agents.cli import main

    path = tmp_path / "course.yaml"
    COURSE.save(path)
    # fewest-jumps mode up to one jump finds nothing: one MILP per count goes on
    rc = main(["plan", "--terrain", str(path), "--set", "max_jumps=1", "--json"])
    out, err = capfd.readouterr()
    assert rc == 0, err
    assert "planning the whole course in one MILP per count" in err
    plan = json.loads(out)
    assert plan["status"] == "optimal" and len(plan["jumps"]) >= 2
    counts = plan["stats"]["whole_course"]
    assert counts[0]["status"] == "infeasible" and counts[-1]["status"] == "optimal"


def test_plan_course_chains_a_plan_of_the_whole_course_within_the_limits():
    from planners import check_plan

    env = gym.make("LegJump-v3", terrain="course-4m")
    env.reset(seed=0)
    base = env.unwrapped
    policy = PlannerPolicy(env)
    plan = policy.plan_course(TouchdownState.at_rest(base.terrain, base.config.stand_height))
    assert plan.status == "feasible" and plan.stats.decisions == len(plan.jumps) >= 3
    assert plan.final["segment"] == base.terrain.goal_segment  # full-terrain indices
    # its objective is the program's, summed over the chained jumps
    assert plan.objective == pytest.approx(sum(j.impulse for j in plan.jumps))
    check = check_plan(plan, base.robot, base.terrain)
    assert check.ok, check.violations


def test_suite_check_drops_draws_without_a_plan_and_says_why(tmp_path, monkeypatch):
    import yaml

    from agents import suite_check
    from agents.suites import load_suite

    wall = Terrain(
        "wall", (Segment(-0.5, 0.0, 0.5, 0.0), Segment(0.5, 2.0, 1.5, 2.0)), (1.0, 1.3), 0.0
    )
    assert "no plan" in suite_check.why_no_plan(wall)
    path = tmp_path / "tiny.yaml"
    path.write_text(
        "# a tiny course suite\nname: tiny\nseed: 7\nn_terrains: 2\n"
        "difficulty: 0.5\nfeatures: [gap]\nlength: [1.0, 2.0]\n"
    )
    drawn = []

    def why(terrain):  # the second draw has no plan, the others do
        drawn.append(terrain)
        return "too far" if len(drawn) == 2 else ""

    monkeypatch.setattr(suite_check, "why_no_plan", why)
    assert suite_check.main([str(path)]) == 0
    data = yaml.safe_load(path.read_text())
    assert data["dropped"] == {"1": "too far"}
    assert path.read_text().startswith("# a tiny course suite")
    suite = load_suite(path)
    assert suite.kept() == [0, 2]
    assert suite.terrain(1).segments == drawn[2].segments  # terrain 1 is draw 2
