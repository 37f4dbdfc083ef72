import hashlib
import json
import subprocess
import sys

import numpy as np
import pytest

from agents.suites import bundled_suites, load_suite
from leg_env.config import ConfigError
from leg_env.terrain import FEATURES, STONE_WIDTH, generate_terrain


def test_bundled_suites_have_fifty_terrains_or_more():
    names = bundled_suites()
    assert {"easy", "gaps", "steps", "slopes", "mixed", "hard", "stones"} <= set(names)
    for name in names:
        suite = load_suite(name)
        assert suite.terrain_files or suite.n_terrains >= 50  # a file suite lists what it has


def test_suite_terrains_are_deterministic_and_distinct():
    s = load_suite("mixed")
    a, b = s.terrains(8), s.terrains(8)
    assert a == b
    assert len({t.segments for t in a}) == 8
    # terrain i does not depend on how many are drawn
    assert s.terrain(5) == s.terrains()[5]


def test_suite_terrains_same_in_another_process():
    s = load_suite("gaps")
    code = (
        "import json; from agents.suites import load_suite; "
        "print(json.dumps([t.to_dict() for t in load_suite('gaps').terrains(4)]))"
    )
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True)
    assert json.loads(out.stdout) == [t.to_dict() for t in s.terrains(4)]


def test_suite_features_are_respected():
    slopes = load_suite("slopes").terrains(30)
    assert sum(any(seg.slope != 0 for seg in t.segments) for t in slopes) > 10
    gaps = load_suite("gaps").terrains(30)
    assert sum(any(b.x0 > a.x1 for a, b in zip(t.segments, t.segments[1:])) for t in gaps) > 10
    for t in load_suite("steps").terrains(30):
        assert all(a.x1 == b.x0 for a, b in zip(t.segments, t.segments[1:]))


def test_unknown_suite_and_bad_field(tmp_path):
    with pytest.raises(ConfigError, match=r"unknown suite 'lava'.*'mixed'"):
        load_suite("lava")
    path = tmp_path / "s.yaml"
    path.write_text("name: x\nseed: 1\nn_terrains: 0\ndifficulty: 0.5\nfeatures: [gap]\n")
    with pytest.raises(ConfigError, match=r"n_terrains must be >= 1, found 0"):
        load_suite(path)


SUITE_SHA256 = {
    "easy": "ae22397a8857d15503022a4a516ecaab69aea1af619e3e02319db0cb718e2528",
    "gaps": "c8a6835848a932823ca5d969af902ed97bdc13e30be527633bc7e6f258a2e831",
    "steps": "620a07ecf0e9a65a0935283b6d73fb930b94d44da9c8ea4ca702e4b57767097f",
    "slopes": "a85dd797e752ffa8e3bbcb6b26edff9ae0e961ecc138ecd53ec7b2610f10aee4",
    "mixed": "00082ba9ce5d53ca8d53e02113af10a2faad218ee841641ad14a6cf6f6dd8c61",
}
"""SHA-256 of each published suite's terrains (their JSON, keys sorted): results refer to them."""


@pytest.mark.parametrize("name", sorted(SUITE_SHA256))
def test_published_suites_keep_exactly_their_terrains(name):
    blob = json.dumps([t.to_dict() for t in load_suite(name).terrains()], sort_keys=True)
    assert hashlib.sha256(blob.encode()).hexdigest() == SUITE_SHA256[name]


def test_hard_suite_is_full_difficulty_with_every_feature():
    hard = load_suite("hard")
    assert (hard.n_terrains, hard.difficulty, set(hard.features)) == (60, 1.0, set(FEATURES))
    assert load_suite("stones").n_terrains == 50


def test_stones_are_narrow_platforms_between_gaps_some_sloped():
    suite = load_suite("stones")
    stones = [seg for t in suite.terrains() for seg in t.segments[1:-1]]
    lo, hi = STONE_WIDTH
    assert len(stones) > suite.n_terrains
    assert all(lo <= s.x1 - s.x0 <= hi for s in stones)
    assert 0.15 < np.mean([s.slope != 0 for s in stones]) < 0.45
    assert len({round(s.z0, 6) for s in stones}) > 0.9 * len(stones)  # at different heights
    for t in suite.terrains():
        assert all(b.x0 > a.x1 for a, b in zip(t.segments, t.segments[1:]))  # gaps between


def test_stones_are_deterministic_per_seed():
    def draw(seed):
        return generate_terrain(np.random.default_rng(seed), 0.5, ("stones",))

    assert draw(3) == draw(3)
    assert len({draw(s).segments for s in range(10)}) == 10


def test_gallery_suite_lists_terrain_files_each_with_a_comment():
    from leg_env.config import config_dir
    from leg_env.terrain import bundled_terrains

    gallery = load_suite("gallery")
    assert gallery.terrain_files and gallery.n_terrains == len(gallery.terrain_files)
    assert set(gallery.terrain_files) == set(bundled_terrains())  # every bundled terrain, once
    assert len(gallery.terrain_files) == len(set(gallery.terrain_files)) >= 12
    names = [t.name for t in gallery.terrains()]
    assert names == list(gallery.terrain_files)
    for name in names:
        first = (config_dir() / "terrains" / f"{name}.yaml").read_text().splitlines()[0]
        assert first.startswith("# ") and len(first) > 20, name
    long = [t for t in gallery.terrains() if t.goal[1] - t.start > 4.0]
    assert {t.name for t in long} == {"course-4m", "course-9m"}


def test_file_suite_errors_name_the_field(tmp_path):
    path = tmp_path / "s.yaml"
    path.write_text("name: x\nseed: 1\nterrain_files: [flat]\n")
    with pytest.raises(ConfigError, match=r"terrain_files: a file suite has no generator keys"):
        load_suite(path)
    path.write_text("name: x\nseed: 1\nn_terrains: 3\nfeatures: [gap]\n")
    with pytest.raises(ConfigError, match=r"difficulty: missing"):
        load_suite(path)
    path.write_text("name: x\nterrain_files: [lava]\n")
    with pytest.raises(ConfigError, match=r"unknown terrain 'lava'"):
        load_suite(path).terrain(0)


def test_env_jump_budget_follows_the_course_length():
    from leg_env.env import LegJumpEnv

    short = LegJumpEnv(terrain="paper-2")
    short.reset(seed=0)
    assert short.config.max_jumps is None and short.max_jumps == short.config.min_jumps == 6
    long = LegJumpEnv(terrain="course-9m")
    long.reset(seed=0)
    t = long.terrain
    assert long.max_jumps == int(np.ceil(long.config.jumps_per_metre * (t.goal[1] - t.start)))
    assert long.max_jumps > 6
    fixed = LegJumpEnv(terrain="course-9m", max_jumps=4)  # set: it is the budget
    fixed.reset(seed=0)
    assert fixed.max_jumps == 4
