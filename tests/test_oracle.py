"""The foothold-sequence search against the one-MILP oracle on the program of the samples:
the same optimum within the MIP gap, or both infeasible; and the default planner's refined
plan never below that optimum, always passing check_plan."""

import pytest

from leg_env.terrain import load_terrain
from planners import TouchdownState, load_planner_config
from planners.miqcp.oracle import FEATURE_SETS, compare, solve_oracle, terrain_sample

CONFIGS = ("miqcp", "paper-only")


def _assert_consistent(a):
    assert a.agree, f"{a.terrain} {a.config} {a.n_jumps} jump(s): {a.why}"
    if a.oracle_status == "infeasible":  # the refinement only adds rows
        assert a.refined_status == "infeasible", a
    if a.refined_objective is not None:
        assert a.refined_check_ok, a
        assert a.refined_objective >= a.oracle_objective * (1 - 2e-4), a
        if a.refined_program == "samples":  # no refinement row: the samples' optimum
            assert a.refined_objective <= a.oracle_objective * (1 + 2e-4), a


def _cases(count, seed, jumps):
    """Each terrain of the sample once per jump count, the configs alternating by terrain."""
    return [
        (t, CONFIGS[i % 2], n) for i, t in enumerate(terrain_sample(count, seed)) for n in jumps
    ]


FAST = [(t, c, 1 + i % 2) for i, (t, c, _) in enumerate(_cases(20, 11, (1,)))]
SLOW = _cases(40, 12, (1, 2)) + _cases(20, 13, (3,))


@pytest.mark.parametrize("config", CONFIGS)
def test_slope_up_regression(robot, stand_height, config):
    """The terrain where the search once returned a worse plan than an earlier revision: the
    search finds the samples' optimum, and the default planner's refined plan is checked."""
    a = compare(robot, load_terrain("slope-up"), load_planner_config(config), 2, stand_height)
    assert a.search_status == a.oracle_status == "optimal"
    _assert_consistent(a)


def test_terrain_sample_is_seeded_and_covers_every_feature_set():
    a, b = terrain_sample(10, 3), terrain_sample(10, 3)
    assert [t.to_dict() for t in a] == [t.to_dict() for t in b]
    assert [t.to_dict() for t in a] != [t.to_dict() for t in terrain_sample(10, 4)]
    assert len(FEATURE_SETS) == 8  # with 5 difficulties, 40 terrains meet every pair


@pytest.mark.parametrize("case", range(len(FAST)))
def test_search_equals_oracle_fast_sample(robot, stand_height, case):
    """20 generated terrains (every difficulty, four feature sets), 1 or 2 jumps."""
    terrain, config, n = FAST[case]
    _assert_consistent(compare(robot, terrain, load_planner_config(config), n, stand_height))


@pytest.mark.slow
@pytest.mark.parametrize("case", range(len(SLOW)))
def test_search_equals_oracle_slow_sample(robot, stand_height, case):
    """40 more terrains (every difficulty with every feature set) at 1 and 2 jumps, and 20
    at 3."""
    terrain, config, n = SLOW[case]
    _assert_consistent(compare(robot, terrain, load_planner_config(config), n, stand_height))


def test_oracle_reports_an_impossible_start(robot, make_planner):
    terrain = load_terrain("flat")
    planner = make_planner(terrain, refine=False)
    start = TouchdownState(
        (0.0, 0.0), terrain.segment_at(0.0), (0.0, 0.5), (0.0, 0.0)
    )  # the CoM 0.5 m above the foot: out of the leg's reach
    result = solve_oracle(planner, start, 1)
    assert result.status == "infeasible"
    assert result.plan is None
    assert "outside the workspace" in result.message


def test_search_without_refinement_reports_the_check(robot, make_planner, stand_height):
    """Without the dense refinement a plan is the samples' optimum: check_plan's violations
    go into its stats instead of failing the search (paper-only, slope-up: the torque between
    samples exceeds τ_max)."""
    terrain = load_terrain("slope-up")
    planner = make_planner(terrain, load_planner_config("paper-only"), refine=False)
    plan = planner.plan(n_jumps=2)
    assert plan.status == "optimal"
    assert any("torque" in v for v in plan.stats.check_violations)
