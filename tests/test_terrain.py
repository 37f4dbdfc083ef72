import math

import mujoco
import numpy as np
import pytest
import yaml

from leg_env.config import ConfigError
from leg_env.plot import save_terrain_png
from leg_env.robot import load_robot
from leg_env.sim import build_spec
from leg_env.terrain import (
    FEATURES,
    Segment,
    Terrain,
    bundled_terrains,
    generate_terrain,
    load_terrain,
)

PAPER_2 = {
    "name": "paper-2",
    "segments": [
        [[-0.5, 0.0], [0.35, 0.0]],
        [[0.55, 0.2], [0.75, 0.35]],
        [[1.0, 0.66], [1.6, 0.66]],
    ],
    "goal": [1.1, 1.5],
    "start": 0.0,
}


def write(tmp_path, data):
    path = tmp_path / "t.yaml"
    path.write_text(yaml.safe_dump(data))
    return path


def test_paper_2_matches_design_example():
    assert load_terrain("paper-2").to_dict() == PAPER_2


def test_queries():
    t = Terrain.from_dict(PAPER_2)
    assert t.segment_at(0.0) == 0
    assert t.segment_at(0.45) is None  # the gap
    assert t.height_at(0.65) == pytest.approx(0.275)
    assert math.degrees(t.slope_angle(1)) == pytest.approx(36.87, abs=0.01)
    assert t.goal_segment == 2
    assert t.in_goal(1.2) and not t.in_goal(0.9)


def test_step_point_belongs_to_upper_segment():
    t = load_terrain("stairs")
    assert t.segment_at(0.2) == 1
    assert t.height_at(0.2) == pytest.approx(0.1)


def test_yaml_round_trip(tmp_path):
    t = load_terrain("paper-1")
    t.save(tmp_path / "p1.yaml")
    assert load_terrain(tmp_path / "p1.yaml") == t


@pytest.mark.parametrize(
    ("change", "message"),
    [
        ({"segments": [[[0.5, 0.0], [0.2, 0.0]]]}, r"segments\[0\]: x not ascending"),
        (
            {"segments": [[[-0.5, 0.0], [0.4, 0.0]], [[0.3, 0.1], [1.6, 0.1]]]},
            r"segments\[1\]: overlaps segments\[0\]",
        ),
        (
            {"segments": [[[-0.5, 0.0], [float("nan"), 0.0]]]},
            r"segments\[0\]: must be finite, found nan",
        ),
        ({"segments": [[[-0.5, 0.0], [0.0, 1.0]], [[0.0, 1.0], [2.0, 1.0]]]}, r"slope 63\.4 deg"),
        ({"goal": [1.7, 1.9]}, r"goal: \[1\.7, 1\.9\] does not lie on one segment"),
        ({"goal": [0.2, 1.2]}, r"does not lie on one segment"),
        ({"start": 0.45}, r"start: x=0\.45 is not on a segment"),
        ({"goal": [1.3, 1.2]}, r"goal: expected \[lo, hi\] with lo < hi"),
        ({"colour": "red"}, r"unknown key\(s\) \['colour'\]"),
        ({"segments": [[0.0, 1.0]]}, r"segments\[0\]: expected \[\[x0, z0\], \[x1, z1\]\]"),
        ({"start": None}, r"start: expected a number"),
        ({"start": "0.0"}, r"start: expected a number, found '0\.0'"),
        ({"goal": [1.1, True]}, r"goal: expected a number, found True"),
        (
            {"segments": [[[-0.5, "0.0"], [1.6, 0.0]]]},
            r"segments\[0\]: expected a number, found '0\.0'",
        ),
        (
            {"segments": [[[-0.5, 0.0], [1e9, 0.0]]]},
            r"segments\[0\]: .* reaches beyond the limits \|x\| <= 50\.0 m",
        ),
        (
            {"segments": [[[0.02 * i, 0.0], [0.02 * i + 0.01, 0.0]] for i in range(65)]},
            r"segments: 65 segments, more than the limit 64",
        ),
    ],
)
def test_malformed_terrain_yaml(tmp_path, change, message):
    path = write(tmp_path, {**PAPER_2, **change})
    with pytest.raises(ConfigError, match=message) as err:
        load_terrain(path)
    assert str(path) in str(err.value)


def test_missing_key(tmp_path):
    data = dict(PAPER_2)
    del data["goal"]
    with pytest.raises(ConfigError, match=r"missing key 'goal'"):
        load_terrain(write(tmp_path, data))


def test_numbers_in_exponent_form_are_numbers(tmp_path):
    path = tmp_path / "t.yaml"
    path.write_text("segments: [[[-5e-1, 0], [1.6e0, 0]]]\ngoal: [1.1, 1.5]\nstart: 0\n")
    assert load_terrain(path).segments == (Segment(-0.5, 0.0, 1.6, 0.0),)


def test_straight_ground_in_pieces_is_one_segment(tmp_path):
    """Collinear touching segments are merged: their join is no edge for planner or env."""
    flat = load_terrain("flat")
    (seg,) = flat.segments
    mid = 0.5 * (seg.x0 + seg.x1)
    pieces = {
        **flat.to_dict(),
        "segments": [[[seg.x0, seg.z0], [mid, seg.z0]], [[mid, seg.z0], [seg.x1, seg.z1]]],
    }
    assert load_terrain(write(tmp_path, pieces)) == flat
    tilted = Terrain("t", (Segment(0, 0, 1, 0.1), Segment(1, 0.1, 2, 0.2)), (1.5, 1.8), 0.2)
    assert tilted.segments == (Segment(0, 0, 2, 0.2),)
    kinked = Terrain("k", (Segment(0, 0, 1, 0.1), Segment(1, 0.1, 2, 0.1)), (1.5, 1.8), 0.2)
    assert len(kinked.segments) == 2


@pytest.mark.parametrize("name", ["../robot/leg", "../terrains/flat", "robot/leg", ".hidden"])
def test_bundled_name_cannot_leave_its_folder(name):
    with pytest.raises(ConfigError, match="a bundled name is a plain name"):
        load_terrain(name)


def test_unknown_terrain_name_lists_bundled():
    with pytest.raises(ConfigError, match=r"unknown terrain 'moon'.*'paper-2'"):
        load_terrain("moon")


@pytest.mark.parametrize("name", bundled_terrains())
def test_bundled_terrain_loads_renders_and_builds(name, tmp_path):
    t = load_terrain(name)
    png = save_terrain_png(t, tmp_path / f"{name}.png")
    assert png.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
    model = build_spec(load_robot(), t, 0.001).compile()
    assert model.ngeom >= len(t.segments) + 4
    assert mujoco.mj_name2id(model, mujoco.mjtObj.mjOBJ_GEOM, "segment0") >= 0


def test_bundled_set():
    assert {"paper-1", "paper-2", "flat", "gap", "stairs", "slope"} <= set(bundled_terrains())


def test_generator_is_seeded_and_varied():
    a = generate_terrain(np.random.default_rng(7), 0.5)
    b = generate_terrain(np.random.default_rng(7), 0.5)
    assert a == b
    others = {generate_terrain(np.random.default_rng(s), 0.5) for s in range(20)}
    assert len(others) == 20


def test_generator_covers_features_and_bounds():
    rng = np.random.default_rng(0)
    slopes, gaps, steps, goal_dist = [], 0, 0, []
    for _ in range(300):
        t = generate_terrain(rng, 1.0)
        slopes += [math.degrees(s.angle) for s in t.segments]
        for a, b in zip(t.segments, t.segments[1:]):
            gaps += b.x0 > a.x1
            steps += b.x0 == a.x1 and b.z0 != a.z1
        goal_dist.append(t.goal[0] - t.start)
    assert max(abs(s) for s in slopes) <= 30.0 + 1e-9
    assert max(slopes) > 20 and min(slopes) < -20
    assert gaps > 30 and steps > 30
    assert 0.25 <= min(goal_dist) and max(goal_dist) <= 1.25


def test_generator_rejects_bad_arguments(rng):
    with pytest.raises(ValueError, match=r"difficulty must be in \[0, 1\], found 2"):
        generate_terrain(rng, 2)
    with pytest.raises(ValueError, match=r"features: unknown \['lava'\]"):
        generate_terrain(rng, 0.5, ("lava",))
    assert set(FEATURES) >= {"gap", "step_up", "slope_up"}


def test_segment_geometry():
    s = Segment(0.0, 0.1, 0.2, 0.3)
    assert s.slope == pytest.approx(1.0)
    assert s.offset == pytest.approx(0.1)
    assert s.height_at(0.1) == pytest.approx(0.2)
