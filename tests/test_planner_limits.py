"""The planner's size limits and bad settings: refused at once with the limit named, never an
exponential blow-up in the number of jumps."""

import itertools

import numpy as np
import pytest

from leg_env.config import ConfigError
from leg_env.env_config import load_env_config
from leg_env.terrain import load_terrain
from planners import MiqcpPlanner, load_planner_config
from planners.miqcp import ProblemTooLarge
from planners.miqcp.planner import cheapest_combinations

STAND_HEIGHT = load_env_config().stand_height
"""m: the env's standing height, the planner's at-rest start."""


def test_cheapest_combinations_equal_the_sorted_product_prefix():
    rng = np.random.default_rng(3)
    for _ in range(50):
        choices = [
            sorted((float(d), int(c)) for d, c in zip(rng.integers(0, 4, n) * 0.5, range(n)))
            for n in rng.integers(1, 4, rng.integers(1, 6))
        ]  # integer-valued distances: many ties, which the order must break as sorted() does
        full = sorted(itertools.product(*choices), key=lambda c: sum(d for d, _ in c))
        for k in (1, 4, 10):
            assert cheapest_combinations(choices, k) == full[:k]


def test_cheapest_combinations_of_forty_lists_visit_few():
    choices = [[(0.0, 0), (0.1 * i, 1), (0.2 * i, 2)] for i in range(1, 41)]  # 3**40 products
    best = cheapest_combinations(choices, 4)
    assert best[0] == tuple((0.0, 0) for _ in range(40))
    assert [sum(d for d, _ in c) for c in best] == pytest.approx([0.0, 0.1, 0.2, 0.2])


def test_plan_with_twenty_jumps_stays_within_memory_or_refuses(robot):
    planner = MiqcpPlanner(robot, load_terrain("flat"), stand_height=STAND_HEIGHT)
    with pytest.raises(ProblemTooLarge, match=r"n_jumps 20 is beyond the configured size: "):
        planner.plan(n_jumps=20)


def test_more_foothold_sequences_than_configured_are_refused(robot):
    cfg = load_planner_config(overrides={"max_sequences": 8})
    planner = MiqcpPlanner(robot, load_terrain("paper-2"), cfg, stand_height=STAND_HEIGHT)
    with pytest.raises(ProblemTooLarge, match=r"4 jumps over 3 standable segments open 3 \*\* 3"):
        planner.plan(n_jumps=4)


@pytest.mark.parametrize(
    ("key", "value", "message"),
    [
        ("mip_gap", -1, r"mip_gap must be in \[0, 1\), found -1"),
        ("time_limit_s", -5, r"time_limit_s must be > 0 s, found -5"),
        ("time_limit_s", 0, r"time_limit_s must be > 0 s, found 0"),
        ("max_jumps", 9, r"max_jumps must be <= jump_limit = 8, found 9"),
        ("n_r", 100, r"n_r must be <= 16, found 100"),
        ("flight_time_step", 0.0001, r"gives 7501 grid points .* more than the limit 200"),
    ],
)
def test_bad_planner_settings_are_refused(key, value, message):
    with pytest.raises(ConfigError, match=message):
        load_planner_config(overrides={key: value})


def test_a_time_limit_is_not_diagnosed_as_no_take_off(robot):
    cfg = load_planner_config(overrides={"time_limit_s": 1e-6})
    plan = MiqcpPlanner(robot, load_terrain("paper-2"), cfg, stand_height=STAND_HEIGHT).plan()
    assert plan.status == "time_limit"
    assert "solver returned time_limit" in plan.message
    assert "no take-off" not in plan.message


def test_workers_change_neither_the_optimum_nor_its_validity(robot):
    """README's determinism claim: another ``workers`` gives the same objective (within the
    MIP gap), each plan passes the checks; the coefficients may differ among equal optima."""
    from planners import check_plan

    terrain = load_terrain("slope")
    plans = {
        w: MiqcpPlanner(
            robot, terrain, load_planner_config(overrides={"workers": w}), stand_height=STAND_HEIGHT
        ).plan()
        for w in (1, 2)
    }
    gap = load_planner_config().mip_gap
    assert plans[1].objective == pytest.approx(plans[2].objective, rel=gap)
    for plan in plans.values():
        assert check_plan(plan, robot, terrain).ok
    again = MiqcpPlanner(
        robot, terrain, load_planner_config(overrides={"workers": 2}), stand_height=STAND_HEIGHT
    ).plan()
    assert again.jumps == plans[2].jumps  # same calls, same workers: the same plan
