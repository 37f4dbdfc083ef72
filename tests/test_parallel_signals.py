"""Ctrl-C and SIGTERM stop a command running on a Ray it started: its tasks or trials are
cancelled, partial results are written, the Ray is shut down and no process outlives it."""

import json
import re
import signal
import subprocess
import sys
import time
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parent.parent


def _descendants(pid):
    """PIDs below ``pid`` in the process tree, from /proc."""
    parents = {}
    for stat in Path("/proc").glob("[0-9]*/stat"):
        try:
            parents[int(stat.parent.name)] = int(stat.read_text().rsplit(")", 1)[1].split()[1])
        except (OSError, IndexError, ValueError):
            continue
    found, frontier = set(), {pid}
    while frontier:
        frontier = {p for p, parent in parents.items() if parent in frontier} - found
        found |= frontier
    return found


def _alive(pid):
    try:
        state = Path(f"/proc/{pid}/stat").read_text().rsplit(")", 1)[1].split()[0]
    except OSError:
        return False
    return state != "Z"


def _stop_when(cmd, tmp_path, started, sig, code) -> str:
    """Start ``cmd``, send it ``sig`` once ``started()`` is true; check that it exits ``code``
    within 60 s and that none of the processes it started (Ray's included) is left alive.
    Returns its stderr."""
    log = tmp_path / "stderr.txt"
    with open(log, "wb") as err:
        proc = subprocess.Popen(cmd, stdout=subprocess.DEVNULL, stderr=err, cwd=tmp_path)
    deadline = time.monotonic() + 180
    everyone = set()
    while time.monotonic() < deadline and not started(log.read_text()):
        assert proc.poll() is None, log.read_text()
        time.sleep(0.2)
        everyone |= _descendants(proc.pid)
    everyone |= _descendants(proc.pid)
    assert len(everyone) >= 3, "Ray never started"
    proc.send_signal(sig)
    try:
        proc.wait(timeout=60)
    except subprocess.TimeoutExpired:
        proc.kill()
        raise
    assert proc.returncode == code, log.read_text()
    deadline = time.monotonic() + 15
    while time.monotonic() < deadline and any(_alive(p) for p in everyone):
        time.sleep(0.2)
    assert not [p for p in everyone if _alive(p)], "a process outlived the command"
    return log.read_text()


@pytest.mark.parametrize(
    ("sig", "code"),
    [(signal.SIGTERM, 143), pytest.param(signal.SIGINT, 130, marks=pytest.mark.slow)],
)
def test_signal_stops_evaluate_on_ray_and_writes_partial_results(tmp_path, sig, code):
    out = tmp_path / "res"
    cmd = [sys.executable, "-m", "agents.cli", "evaluate", "--policy", "planner:open_loop",
           "--suite", "mixed", "--ray", "--jobs", "2", "--out", str(out)]  # fmt: skip
    log = _stop_when(cmd, tmp_path, lambda text: re.search(r"\| *[1-9][0-9]*/60", text), sig, code)
    word = "terminated" if code == 143 else "interrupted"
    assert log.splitlines()[-1] == f"legjump evaluate: {word}"
    summary = json.loads((out / "results.json").read_text())
    assert summary["partial"] is True and 1 <= summary["episodes"] < 60


@pytest.mark.slow
@pytest.mark.parametrize(("sig", "code"), [(signal.SIGTERM, 143), (signal.SIGINT, 130)])
def test_signal_stops_a_sweep_and_writes_a_partial_summary(tmp_path, sig, code):
    sweep = tmp_path / "sweep.yaml"
    sweep.write_text(
        "command: train\ngrid: {algo: [ppo], seed: [0, 1, 2]}\n"
        "settings: {timesteps: 100000, n_envs: 1}\n"
    )
    out = tmp_path / "sweep"
    cmd = [sys.executable, "-m", "agents.cli", "sweep", str(sweep), "--out", str(out)]
    log = _stop_when(cmd, tmp_path, lambda _: (out / "ppo-base-seed0" / "config.yaml").is_file(),
                     sig, code)  # fmt: skip
    assert log.splitlines()[-1].startswith("legjump sweep: ")
    summary = json.loads((out / "summary.json").read_text())
    assert summary["partial"] is True and len(summary["unfinished"]) == 3
