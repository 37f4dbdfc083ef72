"""planners.miqcp.groups and the builder: each constraint group owns its named rows, the
config's list is the program, and its order does not change it."""

import dataclasses

import numpy as np
import pytest

from agents.suites import load_suite
from leg_env.terrain import load_terrain
from planners.miqcp.builder import build_model
from planners.miqcp.config import load_planner_config
from planners.miqcp.groups import GROUPS, PAPER_GROUPS
from planners.miqcp.groups.footholds import goal_footholds, lower_x, upper_x


def _model(planner, cfg, n=2):
    p = planner.problem
    return build_model(p.robot, p.terrain, cfg, p.bounds, p.slope_groups, n, 0)


@pytest.fixture(scope="module")
def paper2(make_planner):
    return make_planner(load_terrain("paper-2"))


def test_every_row_belongs_to_one_named_group(make_planner):
    """The rows the groups name partition the program's rows; every group of the default
    config writes some on mixed-025 (a slope down: step margins too; a step up: base
    clearance) or mixed-017 (steps down: knee clearance), and the objective's epigraph rows
    are the builder's own."""
    written = set()
    for index in (25, 17):
        mdl = make_planner(load_suite("mixed").terrain(index)).model(2, 0)
        for sense, (a, _, _) in enumerate((mdl.data.ineq, mdl.data.eq)):
            named = np.concatenate([rows[sense] for rows in mdl.rows.values()])
            assert np.array_equal(np.sort(named), np.arange(a.shape[0]))
        written |= set(mdl.rows)
    assert written == set(GROUPS) | {"objective"}


def test_paper_only_is_the_papers_groups_and_a_subset_of_the_default(paper2):
    """paper-only's model has only the paper's groups' rows; each of its groups writes the
    same number of rows as in the default model (normal_force aside: it replaces friction's
    unilateral rows on the inner coefficients)."""
    default = paper2.model(2, 0)
    paper = _model(paper2, load_planner_config("paper-only"))
    assert set(paper.rows) == set(PAPER_GROUPS) | {"objective"}
    for name in set(PAPER_GROUPS) - {"friction"}:
        assert [len(r) for r in paper.rows[name]] == [len(r) for r in default.rows[name]]
    fric = len(paper.rows["friction"][0])
    assert fric == len(default.rows["friction"][0]) + len(default.rows["normal_force"][0])


def test_the_order_of_the_list_does_not_change_the_program(paper2):
    cfg = paper2.config
    reordered = dataclasses.replace(cfg, groups=tuple(reversed(cfg.groups)))
    a, b = paper2.model(2, 0).data, _model(paper2, reordered).data
    for x, y in ((a.ineq, b.ineq), (a.eq, b.eq)):
        assert (x[0] != y[0]).nnz == 0 and (x[1] != y[1]).nnz == 0
        assert np.array_equal(x[2], y[2])
    assert np.array_equal(a.c, b.c) and np.array_equal(a.lb, b.lb)


@pytest.mark.parametrize("name", ["swing_speed", "landing_speeds", "flight_clearance"])
def test_leaving_a_group_out_removes_exactly_its_rows(paper2, name):
    """Without one of legjump's self-contained groups the program is the default's with that
    group's rows taken out, in the same order."""
    cfg = paper2.config
    full = paper2.model(2, 0)
    less = _model(
        paper2, dataclasses.replace(cfg, groups=tuple(g for g in cfg.groups if g != name))
    )
    expected = full.data.without_rows(*full.rows[name])
    assert name not in less.rows and len(full.rows[name][0]) > 0
    for x, y in ((expected.ineq, less.data.ineq), (expected.eq, less.data.eq)):
        assert x[0].shape == y[0].shape and (x[0] != y[0]).nnz == 0
        assert np.array_equal(x[2], y[2])


def test_normal_force_floors_the_inner_coefficients(paper2):
    """With normal_force the unilateral rows of the inner coefficients are its own: on the
    first stance (one slope, no big-M) they read −n·F ≤ −min_normal_force, one per inner
    coefficient; without it friction writes them, with 0."""
    cfg, full = paper2.config, paper2.model(2, 0)
    rows = full.rows["normal_force"][0]
    assert np.isclose(full.data.ineq[2][rows], -cfg.min_normal_force).sum() == 3
    groups = tuple(g for g in cfg.groups if g != "normal_force")
    less = _model(paper2, dataclasses.replace(cfg, groups=groups))
    assert len(less.rows["friction"][0]) == len(full.rows["friction"][0]) + len(rows)
    assert not np.isclose(less.data.ineq[2], -cfg.min_normal_force).any()


def test_step_margins_narrow_the_foothold_intervals():
    """steps-014: the 16 cm step ends with a step up, so with step_margins an intermediate
    foothold keeps riser_margin before it (edge_margin without); mixed-030's goal starts after
    a step down, so its goal interval starts step_margin in."""
    cfg = load_planner_config()
    paper = load_planner_config("paper-only")
    terrain = load_suite("steps").terrain(14)
    seg = terrain.segments[1]
    assert upper_x(terrain, 1, cfg, steps=True) == pytest.approx(seg.x1 - cfg.riser_margin)
    assert upper_x(terrain, 1, cfg, steps=False) == pytest.approx(seg.x1 - cfg.edge_margin)
    goal = load_suite("mixed").terrain(30)
    edge = goal.segments[goal.goal_segment].x0
    assert lower_x(goal, goal.goal_segment, cfg, steps=True) == pytest.approx(
        edge + cfg.step_margin
    )
    assert goal_footholds(goal, cfg)[0] >= edge + cfg.step_margin - 1e-12
    assert goal_footholds(goal, paper)[0] == pytest.approx(
        max(goal.goal[0], edge + paper.edge_margin)
    )


def test_an_infeasible_plan_names_the_group_that_makes_it_so(make_planner):
    """A 0.6 m flight clearance over paper-1's obstacle leaves no 2-jump plan; the diagnosis
    names the legjump groups without whose rows there would be one."""
    cfg = load_planner_config(overrides={"flight_clearance": [0.6, 0.6]})
    plan = make_planner(load_terrain("paper-1"), cfg).plan(n_jumps=2)
    assert plan.status == "infeasible"
    assert plan.message.startswith("2 jump(s) infeasible: goal out of reach with legjump's ")
    assert "flight_clearance" in plan.message and plan.message.endswith("(feasible without)")


def test_footholds_keep_the_edge_margin_from_both_ends(make_planner):
    """stones-002: the intermediate foothold on a 13 cm stone sits at the margin from its far
    end (it binds), with the default's wider margin as with paper-only's 3 cm; a wider margin
    moves it in by the difference."""
    terrain = load_suite("stones").terrain(2)
    for cfg in (load_planner_config(), load_planner_config("paper-only")):
        plan = make_planner(terrain, cfg).plan(n_jumps=2)
        assert plan.feasible
        (mid,) = plan.jumps[1:]
        seg = terrain.segments[mid.segment]
        x, m = mid.foothold[0], cfg.edge_margin
        assert x >= seg.x0 + m - 1e-9 and x <= seg.x1 - m + 1e-9
        assert x == pytest.approx(seg.x1 - m, abs=1e-6)
