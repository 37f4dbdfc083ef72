"""The course generator: seeded, each feature drawn within its YAML ranges, lengths as asked,
bad YAML a one-line error naming the field; the course suites built from it."""

import itertools
import math

import numpy as np
import pytest
import yaml

from agents.suites import load_suite
from leg_env.config import ConfigError, config_dir
from leg_env.course_gen import COURSE_FEATURES, generate_course, load_course_spec
from leg_env.terrain import STEP_HEIGHT


def _course(seed, feature, d=1.0, length=3.0):
    return generate_course(np.random.default_rng(seed), length, d, (feature,))


def test_courses_are_seeded_and_as_long_as_asked():
    a = generate_course(np.random.default_rng(5), 6.0)
    assert a == generate_course(np.random.default_rng(5), 6.0)
    assert a != generate_course(np.random.default_rng(6), 6.0)
    spec = load_course_spec()
    for seed in range(10):
        t = generate_course(np.random.default_rng(seed), 4.0)
        last = t.segments[-1]
        assert last.x1 - last.x0 >= min(spec.goal_platform)
        assert last.x0 < 4.0 + max(spec.platform) + 1e-9  # features stop at the length
        assert t.in_goal(t.goal[0]) and t.goal[0] > 4.0 - 1e-9 - max(spec.goal_platform)
        assert t.segment_at(t.start) == 0


def test_steep_slopes_stay_within_their_angles():
    lo, hi = load_course_spec().steep_slope.angle_deg
    angles = [
        abs(math.degrees(s.angle))
        for seed in range(20)
        for s in _course(seed, "steep_slope").segments
        if s.slope != 0
    ]
    assert angles and all(lo - 1e-6 <= a <= hi + 1e-6 for a in angles)
    assert max(angles) > lo + 0.8 * (hi - lo)  # full difficulty reaches the hard end
    easy = [abs(math.degrees(s.angle)) for s in _course(0, "steep_slope", 0.0).segments]
    assert all(a in (0.0, pytest.approx(lo)) for a in easy)  # difficulty 0: the easiest


def test_sloped_stones_are_short_tilted_and_between_gaps():
    spec = load_course_spec().sloped_stone
    for seed in range(15):
        segs = _course(seed, "sloped_stone").segments
        stones = [s for s in segs if s.slope != 0]
        assert stones
        for s in stones:
            assert min(spec.width) - 1e-9 <= s.x1 - s.x0 <= max(spec.width) + 1e-9
            a = abs(math.degrees(s.angle))
            assert min(spec.angle_deg) - 1e-6 <= a <= max(spec.angle_deg) + 1e-6
            i = segs.index(s)
            assert segs[i - 1].x1 < s.x0 and s.x1 < segs[i + 1].x0  # gaps on both sides
    tilts = {np.sign(s.slope) for seed in range(15) for s in _course(seed, "sloped_stone").segments}
    assert tilts == {-1.0, 0.0, 1.0}  # up and down


def test_narrow_stairs_have_their_treads_and_risers_up_and_down():
    spec = load_course_spec().narrow_stairs
    risers = []
    for seed in range(15):
        segs = _course(seed, "narrow_stairs").segments
        for a, b in itertools.pairwise(segs):
            assert a.x1 == b.x0  # stairs have walls, no gaps
            if abs(b.z0 - a.z1) > STEP_HEIGHT:
                risers.append(b.z0 - a.z1)
        treads = [s.x1 - s.x0 for s in segs[1:-1]]
        assert all(min(spec.tread) - 1e-9 <= w for w in treads)
    assert all(min(spec.rise) - 1e-9 <= abs(r) <= max(spec.rise) + 1e-9 for r in risers)
    assert min(risers) < 0 < max(risers)


@pytest.mark.parametrize(("feature", "sign"), [("ledge", 1.0), ("drop", -1.0)])
def test_ledges_rise_and_drops_fall_within_their_heights(feature, sign):
    lo, hi = getattr(load_course_spec(), feature).height
    walls = []
    for seed in range(10):
        segs = _course(seed, feature).segments
        walls += [b.z0 - a.z1 for a, b in itertools.pairwise(segs)]
    assert all(lo - 1e-9 <= sign * w <= hi + 1e-9 for w in walls)


def test_gaps_have_their_widths():
    spec = load_course_spec().gap
    widths = [
        b.x0 - a.x1
        for seed in range(10)
        for a, b in zip(_course(seed, "gap").segments, _course(seed, "gap").segments[1:])
    ]
    assert all(min(spec.width) - 1e-9 <= w <= max(spec.width) + 1e-9 for w in widths)


def test_bad_generator_yaml_is_one_line_naming_the_field(tmp_path):
    data = yaml.safe_load((config_dir() / "generator" / "course.yaml").read_text())
    cases = [
        (("steep_slope", "angle_deg"), [20.0, 70.0], r"steep_slope.angle_deg: \[20.0, 70.0\]"),
        (("ledge", "height"), [0.2, -0.5], r"ledge.height: expected \[easiest, hardest\] > 0"),
        (("gap", "width"), "wide", r"gap.width: expected a list, found 'wide'"),
        (("narrow_stairs", "treads"), [0.2, 0.15], r"narrow_stairs: unknown key\(s\) \['treads'\]"),
    ]
    for (group, key), value, message in cases:
        bad = {k: dict(v) if isinstance(v, dict) else v for k, v in data.items()}
        bad[group][key] = value
        path = tmp_path / "g.yaml"
        path.write_text(yaml.safe_dump(bad))
        with pytest.raises(ConfigError, match=message) as info:
            load_course_spec(path)
        assert "\n" not in str(info.value)
    with pytest.raises(ValueError, match=r"features: unknown \['lava'\]"):
        generate_course(np.random.default_rng(0), 3.0, 1.0, ("lava",))


def test_course_suites_draw_their_lengths_and_keep_only_checked_draws():
    long, wild = load_suite("long"), load_suite("wild")
    assert long.n_terrains == wild.n_terrains == 60
    assert wild.difficulty == 1.0 and set(wild.features) == set(COURSE_FEATURES)
    lo, hi = long.length
    assert (lo, hi) == (3.0, 10.0)
    for i in range(0, 60, 12):
        t = long.terrain(i)
        j = long.kept()[i]
        assert str(j) not in long.dropped
        assert t.segments == long.draw(j).segments  # terrain i is the i-th draw kept
        assert lo - 1e-9 <= t.segments[-1].x0 and t.goal[1] - t.start > lo
    for j in map(int, long.dropped):
        assert j not in long.kept()
