"""The controller's terrain queries (leg_env.ground) against hand-made terrains."""

import math

import pytest

from leg_env.ground import Ground
from leg_env.terrain import Segment, Terrain


def terrain(*segments: Segment) -> Terrain:
    return Terrain("t", segments, (segments[-1].x0 + 0.01, segments[-1].x1 - 0.01), 0.0)


FLAT = Segment(-0.5, 0.0, 0.3, 0.0)


def test_height_is_the_segment_under_x_and_none_over_a_gap():
    g = Ground(terrain(FLAT, Segment(0.4, -0.1, 1.0, 0.2)), 0.0)
    assert g.height(0.1) == 0.0
    assert g.height(0.35) is None
    assert g.height(0.7) == pytest.approx(0.05)
    assert g.height(-0.6) is None and g.height(1.1) is None


@pytest.mark.parametrize(
    "after, corner",
    [
        (Segment(0.3, 0.0, 0.6, -0.1), True),  # a slope down begins
        (Segment(0.3, -0.1, 0.6, -0.1), True),  # a step down
        (Segment(0.4, 0.0, 0.6, 0.0), True),  # a gap
        (Segment(0.3, 0.0, 0.6, 0.1), False),  # a slope up: the ground turns up
        (Segment(0.3, 0.1, 0.6, 0.1), False),  # a step up: a wall, not a corner
    ],
)
def test_a_corner_is_where_the_ground_turns_down(after, corner):
    g = Ground(terrain(FLAT, after), 0.0)
    assert g.near_corner(0.295, 0.01) is corner  # before it
    assert g.near_corner(after.x0 + 0.005, 0.01) is corner  # past it
    assert not g.near_corner(0.28, 0.01)  # farther than ``within`` from it
    assert g.near_corner(0.6, 0.01)  # the terrain's end


def test_top_near_is_the_highest_ground_within_reach():
    g = Ground(terrain(FLAT, Segment(0.3, 0.2, 0.5, 0.2), Segment(0.5, 0.0, 1.0, 0.0)), 0.1)
    assert g.top_near(0.0) == 0.0  # the step is 0.3 m away, beyond the reach
    assert g.top_near(0.25) == 0.2  # within reach of the step
    assert g.top_near(0.75) == 0.0
    assert g.top_near(5.0) == math.inf  # off the table: no fast answer
