"""planners.miqcp.sequences: which sequence the search takes next, and where each starts."""

import numpy as np

from leg_env.terrain import load_terrain
from planners.miqcp.sequences import FootholdSequence, next_sequence, start_levels


def _seq(rounds, bound):
    z = np.zeros(3)
    return FootholdSequence((0,), z, z, z, z, rounds=rounds, bound=bound)


def test_unsolved_sequences_come_first_then_the_fewest_rounds_near_the_lowest_bound():
    solved_low, solved_high, solved_near, fresh = (
        _seq(3, 7.0),
        _seq(1, 9.0),
        _seq(2, 7.2),
        _seq(0, -np.inf),
    )
    open_ = [solved_low, solved_high, solved_near, fresh]
    assert next_sequence(open_, [], 0.05) is fresh
    assert next_sequence(open_, [fresh], 0.05) is solved_near  # within 5 % of 7.0, 2 rounds
    assert next_sequence(open_, [fresh, solved_near], 0.05) is solved_low
    assert next_sequence(open_, [fresh, solved_near, solved_low], 0.05) is None  # 9.0 too far
    assert next_sequence(open_, [fresh, solved_near, solved_low], 1.0) is solved_high
    assert next_sequence(open_, [fresh], 0.0) is solved_low


def test_sequences_start_with_the_papers_samples_and_the_final_touchdown_exact(make_planner):
    planner = make_planner(load_terrain("paper-2"))
    cfg = planner.config
    mdl = planner.model(2, 0)
    r = cfg.refinement(2)
    hull, exact = start_levels(mdl, r, relaxed=True)
    paper = [i for i, p in enumerate(mdl.points) if p.candidate % r == 0 and i > 0]
    assert np.flatnonzero(hull).tolist() == paper
    assert np.flatnonzero(exact).tolist() == [len(mdl.points) - 1]
    _, exact = start_levels(mdl, r, relaxed=False)
    assert np.array_equal(exact, hull)
    take_off = planner.model(1, 0, to_goal=False)
    hull, exact = start_levels(take_off, cfg.refinement(1), relaxed=True)
    assert hull[-1] == exact[-1] == 0 and hull[0] == 0
