"""``legjump train`` with worker processes (``--n-envs`` >= 2) stops on SIGTERM and Ctrl-C as
``evaluate`` does (:mod:`agents.workers`): within seconds, every time, with the model saved,
the workers gone and one line on stderr."""

import os
import signal
import subprocess
import sys
import threading
import time

import pytest
from processes import alive, children

EXIT_WITHIN_S = 3.0
"""The issue's ~2 s from the signal to the command's last line (the workers stopped, the model
saved, the run recorded), with room for a loaded test machine: about 0.2 s on an idle one.
The interpreter's teardown of torch and MuJoCo after it (0.8 s idle, over 2 s on a busy
machine) is not the command's to shorten; the exit itself is held to the hang limit."""

TRAINING = """\
features: [flat]
terrain_repeats: 2
curriculum: {start: 0.0, step: 0.1, max: 1.0, threshold: 0.5, window: 10}
eval: {freq: 1000000, episodes: 2, difficulty: 0.2}
checkpoint_freq: 1000000
"""
PPO = """\
LegJump-v3:
  n_timesteps: 1000000
  n_envs: 2
  normalize: true
  policy: MlpPolicy
  n_steps: 16
  batch_size: 16
  n_epochs: 1
  policy_kwargs: {net_arch: [16, 16]}
"""


def _descendants(pid: int) -> set[int]:
    """The processes under ``pid`` (SB3's workers are the forkserver's children)."""
    found = children(pid)
    for child in list(found):
        found |= _descendants(child)
    return found


def _stop_training(tmp_path, n_envs: int, group_sigint: bool, delay_s: float) -> None:
    """Start a tiny PPO run with ``n_envs`` workers; once it has logged a rollout, wait
    ``delay_s`` (to land in another phase of a step) and send SIGTERM to the command, or SIGINT
    to its process group as a terminal's Ctrl-C does; check how it ends."""
    (tmp_path / "training.yaml").write_text(TRAINING)
    (tmp_path / "ppo.yaml").write_text(PPO)
    out = tmp_path / "run"
    cmd = [sys.executable, "-m", "agents.cli", "train", "--algo", "ppo", "--out", str(out),
           "--n-envs", str(n_envs), "--config", str(tmp_path / "ppo.yaml"),
           "--training", str(tmp_path / "training.yaml")]  # fmt: skip
    proc = subprocess.Popen(
        cmd, stdout=subprocess.DEVNULL, stderr=subprocess.PIPE, text=True, start_new_session=True
    )
    lines: list[tuple[float, str]] = []  # stderr's lines with the time each arrived
    reader = threading.Thread(
        target=lambda: lines.extend((time.monotonic(), line) for line in proc.stderr), daemon=True
    )
    reader.start()
    progress = out / "progress.csv"
    deadline = time.monotonic() + 120
    while time.monotonic() < deadline and not (progress.is_file() and progress.stat().st_size):
        time.sleep(0.05)  # until the first rollout is logged: training has started
    workers = _descendants(proc.pid)
    assert len(workers) >= n_envs, "workers never started"
    time.sleep(delay_s)
    t0 = time.monotonic()
    if group_sigint:
        os.killpg(proc.pid, signal.SIGINT)
    else:
        proc.send_signal(signal.SIGTERM)
    try:
        proc.wait(timeout=30)
    except subprocess.TimeoutExpired:
        os.killpg(proc.pid, signal.SIGKILL)
        proc.wait()
        raise AssertionError("train hung after the signal") from None
    reader.join(timeout=5)
    err = "".join(text for _, text in lines)
    code, line = (130, "interrupted") if group_sigint else (143, "terminated")
    assert proc.returncode == code, err
    assert err.splitlines()[-1] == f"legjump train: {line}", err
    assert "Traceback" not in err
    elapsed = lines[-1][0] - t0
    assert elapsed < EXIT_WITHIN_S, f"the last line came {elapsed:.2f} s after the signal"
    assert (out / "model.zip").is_file() and (out / "vecnormalize.npz").is_file()
    deadline = time.monotonic() + 5  # the forkserver notices its parent's exit
    while time.monotonic() < deadline and any(alive(p) for p in workers):
        time.sleep(0.1)
    assert not [p for p in workers if alive(p)], "a worker outlived the command"


def test_ctrl_c_stops_training_workers_and_saves_the_model(tmp_path):
    _stop_training(tmp_path, 2, group_sigint=True, delay_s=0.0)


@pytest.mark.slow
@pytest.mark.parametrize("repeat", range(20))
def test_sigterm_stops_training_within_seconds_every_time(tmp_path, repeat):
    """SB3's ``SubprocVecEnv.close`` could wait forever on a reply the interrupted main process
    had half read (1 in 4 runs with 2 workers, 4 in 10 with 3)."""
    _stop_training(tmp_path, 2 + repeat % 2, group_sigint=False, delay_s=0.1 * (repeat % 5))
