"""The SDP cache checks what it reads: a corrupted entry is recomputed, a bad location falls
back to memory, and planning gives the clean plan either way."""

import logging

import numpy as np
import pytest

from leg_env.checked_npz import checksum
from leg_env.env_config import load_env_config
from planners.miqcp import sdp_cache, torque
from planners.miqcp.workspace import build_workspace

STAND_HEIGHT = load_env_config().stand_height
"""m: the env's standing height, the planner's at-rest start."""


def _entry(robot, directory, monkeypatch, slope=0.1):
    monkeypatch.setenv("LEGJUMP_CACHE", str(directory))
    ws = build_workspace(robot, slope, 3, 5)
    x = torque.bounding_matrices(robot, ws, 3, 5)
    (path,) = directory.glob("torque-*.npz")
    return ws, x, path


def _truncate(path):
    path.write_bytes(path.read_bytes()[:100])


def _randomise(path):
    path.write_bytes(np.random.default_rng(0).bytes(path.stat().st_size))


def _scale(path):
    """Right shape, right key, still positive definite: only the checksum can tell."""
    with np.load(path) as f:
        data = {k: f[k] for k in f.files}
    data["x"] = data["x"] * 3.0
    with open(path, "wb") as f:
        np.savez(f, **data)


def _shrink_with_checksum(path):
    """A consistent entry whose matrices no longer bound the torque: the LMI check fails."""
    with np.load(path) as f:
        data = {k: f[k] for k in f.files}
    data["x"] = data["x"] * 0.5
    data["checksum"] = checksum({"x": data["x"]})
    with open(path, "wb") as f:
        np.savez(f, **data)


@pytest.mark.parametrize("corrupt", [_truncate, _randomise, _scale, _shrink_with_checksum])
def test_corrupted_entry_is_recomputed_with_a_warning(
    robot, tmp_path, monkeypatch, caplog, corrupt
):
    ws, clean, path = _entry(robot, tmp_path, monkeypatch)
    corrupt(path)
    with caplog.at_level(logging.WARNING, logger="planners.miqcp.sdp_cache"):
        again = torque.bounding_matrices(robot, ws, 3, 5)
    np.testing.assert_array_equal(again, clean)
    assert f"SDP cache entry {path} is invalid" in caplog.text
    # the entry was replaced: the next read is silent
    caplog.clear()
    with caplog.at_level(logging.WARNING, logger="planners.miqcp.sdp_cache"):
        np.testing.assert_array_equal(torque.bounding_matrices(robot, ws, 3, 5), clean)
    assert caplog.text == ""


def test_plan_on_a_corrupted_cache_equals_the_clean_plan(robot, tmp_path, monkeypatch, caplog):
    from leg_env.terrain import load_terrain
    from planners import MiqcpPlanner

    monkeypatch.setenv("LEGJUMP_CACHE", str(tmp_path))
    terrain = load_terrain("flat")
    clean = MiqcpPlanner(robot, terrain, stand_height=STAND_HEIGHT).plan(n_jumps=1)
    entries = sorted(tmp_path.glob("torque-*.npz"))
    assert entries
    for path, corrupt in zip(entries, [_truncate, _randomise, _scale] * len(entries)):
        corrupt(path)
    with caplog.at_level(logging.WARNING, logger="planners.miqcp.sdp_cache"):
        again = MiqcpPlanner(robot, terrain, stand_height=STAND_HEIGHT).plan(n_jumps=1)
    assert again.status == clean.status == "optimal"
    assert again.objective == pytest.approx(clean.objective, abs=1e-9)
    assert caplog.text.count("is invalid") == len(entries)


@pytest.mark.parametrize("below", ["", "sub"])
def test_unusable_cache_location_falls_back_to_memory_with_one_warning(
    robot, tmp_path, monkeypatch, caplog, below
):
    """LEGJUMP_CACHE names a file, or a folder inside a file (root ignores read-only bits)."""
    (tmp_path / "a-file").write_text("x")
    where = tmp_path / "a-file" / below
    monkeypatch.setenv("LEGJUMP_CACHE", str(where))
    ws = build_workspace(robot, 0.2, 3, 5)
    ws2 = build_workspace(robot, 0.25, 3, 5)
    with caplog.at_level(logging.WARNING, logger="planners.miqcp.sdp_cache"):
        x = torque.bounding_matrices(robot, ws, 3, 5)
        torque.bounding_matrices(robot, ws2, 3, 5)
        np.testing.assert_array_equal(torque.bounding_matrices(robot, ws, 3, 5), x)
    assert caplog.text.count("is not usable") == 1
    assert "caching in memory only" in caplog.text


def test_empty_cache_variable_is_unset(monkeypatch, tmp_path):
    monkeypatch.chdir(tmp_path)
    monkeypatch.setenv("LEGJUMP_CACHE", "")
    assert sdp_cache.cache_dir() == sdp_cache.Path.home() / ".cache" / "legjump"


def test_concurrent_writers_leave_one_valid_entry(robot, tmp_path, monkeypatch):
    """Writers rename a finished file into place: readers never see half an entry."""
    from concurrent.futures import ThreadPoolExecutor

    monkeypatch.setenv("LEGJUMP_CACHE", str(tmp_path))
    ws = build_workspace(robot, 0.15, 3, 5)
    with ThreadPoolExecutor(4) as pool:
        results = list(pool.map(lambda _: torque.bounding_matrices(robot, ws, 3, 5), range(8)))
    for x in results[1:]:
        np.testing.assert_array_equal(x, results[0])
    assert [p.name for p in tmp_path.iterdir()] == [next(tmp_path.glob("torque-*.npz")).name]
