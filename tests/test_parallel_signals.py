"""Ctrl-C and SIGTERM stop a command running on a Ray it started: its tasks or trials are
cancelled, partial results are written, the Ray is shut down and no process outlives it."""

import json
import re
import signal
import sys
from pathlib import Path

import pytest
from processes import stop_when

ROOT = Path(__file__).resolve().parent.parent


def _stop_when(cmd, tmp_path, started, sig, code) -> str:
    """Start ``cmd``, send it ``sig`` once ``started()`` is true and Ray runs; check that it
    exits ``code`` within 60 s and that none of the processes it started (Ray's included) is
    left alive. Returns its stderr."""

    def ready(err: str, procs: set[int]) -> bool:
        return started(err) and len(procs) >= 3  # the driver's Ray: raylet, GCS, workers

    return stop_when(cmd, tmp_path / "stderr.txt", ready, sig, code, cwd=tmp_path)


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
