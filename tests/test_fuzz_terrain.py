"""Random and mangled terrain YAMLs through load, ``reset`` and ``plan``: each ends soon with a
plan (of any status) or a clear error, never a hang or another exception."""

import time

import numpy as np
import pytest
import yaml

from leg_env.config import ConfigError
from leg_env.env import LegJumpEnv
from leg_env.env_config import load_env_config
from leg_env.terrain import generate_terrain, load_terrain
from planners import MiqcpPlanner, load_planner_config
from planners.status import PlanStatus

STAND_HEIGHT = load_env_config().stand_height
"""m: the env's standing height, the planner's at-rest start."""

CASE_SECONDS = 60.0
"""Generous bound per case: a hang (the 1e9-wide terrain looped for good) is what it catches."""

ODD_VALUES = [1e9, -1e9, float("nan"), float("inf"), "0.5", True, None, [], {}, "x", 0, -0.0]


def _mangle(rng: np.random.Generator, data: dict) -> object:
    """One random change of a valid terrain mapping (or a garbage document)."""
    kind = int(rng.integers(9))
    segs = data.get("segments") or [[[0.0, 0.0], [1.0, 0.0]]]
    data["segments"] = segs
    if kind == 0:  # a value swapped for an odd one
        i = int(rng.integers(len(segs)))
        segs[i][int(rng.integers(2))][int(rng.integers(2))] = ODD_VALUES[
            int(rng.integers(len(ODD_VALUES)))
        ]
    elif kind == 1:
        data.pop(["segments", "goal", "start", "name"][int(rng.integers(4))], None)
    elif kind == 2:
        data["goal"] = [float(v) for v in rng.uniform(-3, 3, 2)]
    elif kind == 3:
        data["start"] = float(rng.uniform(-2, 3))
    elif kind == 4:  # many small segments, possibly overlapping
        xs = np.sort(rng.uniform(-1, 3, int(rng.integers(1, 80))))
        data["segments"] = [[[float(a), 0.0], [float(a) + 0.03, 0.0]] for a in xs]
    elif kind == 5:
        rng.shuffle(segs)
    elif kind == 6:  # a wide span
        segs[-1][1][0] = float(rng.choice([5.0, 49.0, 51.0, 1e9]))
    elif kind == 7:
        return ODD_VALUES[int(rng.integers(len(ODD_VALUES)))]
    else:  # steep or tiny segments
        i = int(rng.integers(len(segs)))
        segs[i][1][1] = segs[i][0][1] + float(rng.uniform(-1, 1))
    return data


def _case(rng, tmp_path, planner_cfg, robot):
    data = generate_terrain(rng, float(rng.uniform(0, 1))).to_dict()
    for _ in range(int(rng.integers(0, 3))):
        data = _mangle(rng, data) if isinstance(data, dict) else data
    path = tmp_path / "t.yaml"
    path.write_text(yaml.safe_dump(data) if rng.random() < 0.95 else str(rng.bytes(40)))
    try:
        terrain = load_terrain(path)
    except ConfigError as exc:
        assert str(path) in str(exc)
        return "refused"
    env = LegJumpEnv(terrain=terrain)
    try:
        env.reset(seed=0)
    except ValueError as exc:  # a start the robot cannot stand on (too steep: it slips)
        assert f"cannot stand at the start of terrain {terrain.name!r}" in str(exc)
        return "no stand"
    plan = MiqcpPlanner(robot, terrain, planner_cfg, stand_height=STAND_HEIGHT).plan()
    assert isinstance(plan.status, PlanStatus)
    return plan.status


def _fuzz(n, seed, tmp_path, robot):
    cfg = load_planner_config(overrides={"max_jumps": 2, "time_limit_s": 10.0})
    rng = np.random.default_rng(seed)
    outcomes = []
    for _ in range(n):
        t0 = time.perf_counter()
        outcomes.append(_case(rng, tmp_path, cfg, robot))
        assert time.perf_counter() - t0 < CASE_SECONDS
    # the cases are varied: some refused at load, some planned
    assert "refused" in outcomes and len(set(outcomes)) >= 2
    return outcomes


def test_random_terrains_load_reset_and_plan_or_refuse(tmp_path, robot):
    _fuzz(10, 11, tmp_path, robot)


@pytest.mark.slow
def test_two_hundred_random_terrains_load_reset_and_plan_or_refuse(tmp_path, robot):
    _fuzz(200, 12, tmp_path, robot)
