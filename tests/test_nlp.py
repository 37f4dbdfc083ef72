"""The paper's NLP (planners.nlp): the smooth terrain, the three initializations, the statuses
that tell a local optimum from a plan failing check_plan and from IPOPT's failures, the CLI
and the policy."""

import dataclasses
import json

import gymnasium as gym
import numpy as np
import pytest

import leg_env  # noqa: F401
from agents.cli import main
from agents.commands.plan import NLP_INITS
from agents.policies import check_policy_spec
from leg_env.env_config import load_env_config
from leg_env.episode import run_episode
from leg_env.robot import load_robot
from leg_env.terrain import Segment, Terrain, load_terrain
from planners import MiqcpPlanner, check_plan
from planners.nlp import INITS, NlpPlanner, impulse, load_nlp_config
from planners.nlp.terrain import SmoothTerrain
from planners.policy import PlannerPolicy
from planners.status import NlpStatus, PlanStatus

ROBOT = load_robot()
STAND = load_env_config().stand_height
GAPPY = Terrain(
    "gappy",
    (Segment(-0.5, 0.0, 0.3, 0.0), Segment(0.45, 0.1, 0.7, 0.25), Segment(0.7, 0.05, 1.5, 0.05)),
    (1.0, 1.3),
    0.0,
)
"""A gap, a sloped stone and a step down: every kind of edge the smoothing blends."""


@pytest.mark.parametrize("terrain", [GAPPY, load_terrain("paper-2")], ids=["gappy", "paper-2"])
def test_smooth_terrain_is_continuous_and_exact_away_from_edges(terrain):
    cfg = load_nlp_config()
    ground = SmoothTerrain(terrain, cfg)
    x_lo, x_hi = terrain.x_range
    # continuity: the largest change between neighbours shrinks with the spacing (no jump)
    coarse = np.max(np.abs(np.diff(ground.at(np.linspace(x_lo, x_hi, 2001))[0])))
    fine = np.max(np.abs(np.diff(ground.at(np.linspace(x_lo, x_hi, 20001))[0])))
    assert fine < coarse / 5
    ends = np.array([x for s in terrain.segments for x in (s.x0, s.x1)])
    eps, delta = cfg.terrain_smoothing, cfg.edge_width
    for s in terrain.segments:
        xs = np.linspace(s.x0, s.x1, 201)
        far = xs[np.min(np.abs(xs[:, None] - ends[None]), axis=1) > eps]
        h, dh, _ = ground.at(far)
        assert np.allclose(h, [s.height_at(x) for x in far], atol=1e-12, rtol=0)
        assert np.allclose(dh, s.slope, atol=1e-9)
        inner = xs[(xs > s.x0 + delta) & (xs < s.x1 - delta)]
        assert np.all(ground.at(inner)[2] == 0.0)  # no penalty inside
        assert ground.at(s.x0)[2] == pytest.approx(1.0) and ground.at(s.x1)[2] == pytest.approx(1)
    gap = [(a.x1 + b.x0) / 2 for a, b in zip(terrain.segments, terrain.segments[1:])]
    gap = [x for x in gap if terrain.segment_at(x) is None]
    assert gap and np.all(ground.at(np.array(gap))[2] == 1.0)  # over a gap: the full penalty
    assert np.all(ground.at(np.array(gap))[0] < terrain.z_range[0])  # and the ground is below


def test_nlp_from_the_miqcp_plan_on_paper_1_is_checked_and_at_least_as_good():
    terrain = load_terrain("paper-1")
    nlp = NlpPlanner(ROBOT, terrain, "miqcp", stand_height=STAND)
    plan = nlp.plan(n_jumps=2)
    warm = nlp.miqcp().plan(n_jumps=2)
    assert plan.stats.init_objective == pytest.approx(warm.objective)
    assert plan.stats.ipopt_status == "Solve_Succeeded"
    assert plan.stats.nlp_status == "local_optimum" and plan.status == "feasible"
    check = check_plan(plan, ROBOT, terrain, start=None)
    assert check.ok, check.violations
    assert plan.objective == pytest.approx(impulse(plan))
    assert plan.objective <= warm.objective * 1.01  # the target: within 1 % of the MIQCP or better
    assert plan.stats.cost >= plan.objective - 1e-9  # cost = impulse + edge penalty


@pytest.mark.parametrize("init", ["zeros", "heuristic"])
@pytest.mark.parametrize("terrain", ["paper-1", "paper-2"])
def test_each_init_reports_a_status_that_check_plan_agrees_with(init, terrain):
    t = load_terrain(terrain)
    plan = NlpPlanner(ROBOT, t, init, stand_height=STAND).plan(n_jumps=2)
    status = plan.stats.nlp_status
    assert isinstance(status, NlpStatus) and plan.stats.init == init
    if status in ("local_optimum", "check_failed"):
        assert plan.stats.ipopt_status in ("Solve_Succeeded", "Solved_To_Acceptable_Level")
        check = check_plan(dataclasses.replace(plan, status=PlanStatus.FEASIBLE), ROBOT, t)
        assert check.ok == (status == "local_optimum") == plan.feasible
        if not check.ok:
            assert plan.status == "error" and plan.stats.check_violations == check.violations
            assert "fails check_plan" in plan.message
    else:
        assert not plan.feasible and not plan.jumps and plan.stats.ipopt_status in plan.message


def test_ipopt_stopped_by_its_limit_is_named_not_success():
    cfg = load_nlp_config({"ipopt_options": {"max_iter": 2, "print_level": 0, "sb": "yes"}})
    plan = NlpPlanner(ROBOT, load_terrain("paper-1"), "zeros", cfg, stand_height=STAND).plan(
        n_jumps=2
    )
    assert plan.status == "time_limit" and plan.stats.nlp_status == "ipopt_failed"
    assert "Maximum_Iterations_Exceeded" in plan.message and not plan.feasible


def test_a_goal_out_of_reach_is_infeasible():
    far = Terrain("far", (Segment(-0.5, 0.0, 2.5, 0.0),), (2.3, 2.45), 0.0)
    plan = NlpPlanner(ROBOT, far, "heuristic", stand_height=STAND).plan(n_jumps=1)
    assert plan.status == "infeasible" and plan.stats.nlp_status == "infeasible"
    assert "Infeasible_Problem_Detected" in plan.message and plan.objective is None


def test_no_warm_start_without_an_miqcp_plan():
    far = Terrain("far", (Segment(-0.5, 0.0, 2.5, 0.0),), (2.3, 2.45), 0.0)
    plan = NlpPlanner(ROBOT, far, "miqcp", stand_height=STAND).plan(n_jumps=1)
    assert plan.status == "infeasible" and plan.stats.nlp_status == "no_warm_start"
    assert "no MIQCP plan" in plan.message
    assert MiqcpPlanner(ROBOT, far, stand_height=STAND).plan(n_jumps=1).status == "infeasible"


def test_cli_plans_with_the_nlp_and_draws_it(tmp_path, capfd):
    png = tmp_path / "nlp.png"
    argv = ["plan", "--terrain", "paper-1", "--planner", "nlp", "--init", "heuristic"]
    rc = main([*argv, "--jumps", "2", "--json", "--png", str(png)])
    out = json.loads(capfd.readouterr().out)
    assert rc == 0 and out["solver"] == "IPOPT" and out["stats"]["nlp_status"] == "local_optimum"
    assert png.stat().st_size > 1000


def test_cli_bad_init_is_a_one_line_usage_error(capfd):
    with pytest.raises(SystemExit) as exit_:
        main(["plan", "--terrain", "paper-1", "--planner", "nlp", "--init", "ones"])
    err = capfd.readouterr().err
    assert exit_.value.code == 2 and "Traceback" not in err
    assert "legjump plan: error: argument --init: invalid choice: 'ones'" in err
    rc = main(["plan", "--terrain", "paper-1", "--init", "zeros"])
    err = capfd.readouterr().err
    assert rc == 1 and "legjump plan: error: --init zeros: only --planner nlp" in err


def test_policy_spec_names_a_bad_init():
    assert NLP_INITS == INITS  # the parser's --init choices
    for init in INITS:
        check_policy_spec(f"nlp:{init}")
    with pytest.raises(ValueError, match="unknown NLP init 'ones'"):
        check_policy_spec("nlp:ones")


@pytest.mark.slow
def test_nlp_policy_reaches_paper_1_goal_in_closed_loop():
    env = gym.make("LegJump-v3", terrain="paper-1")
    policy = PlannerPolicy(env, planner="nlp", nlp_init="heuristic")
    result = run_episode(env.unwrapped, policy)
    assert result.success and not result.no_plan
    assert all(p.solver == "IPOPT" for p in policy.plans)
