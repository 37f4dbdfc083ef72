"""The emulator as a process: Ctrl-C and SIGTERM end it within about a second, idle or with a
controller in session, with 130 / 143, after its drives went off (the controller's last
reading says OFF) and its socket closed, and leave no process behind."""

import signal
import subprocess
import sys
import threading
import time

import numpy as np
import pytest
from processes import alive, descendants

from leg_env.env import LegJumpEnv
from leg_env.hardware.config import load_rig_config
from leg_env.hardware.emulator_cli import spawn_emulator, stop_process
from leg_env.hardware.protocol import Mode
from leg_env.hardware.rig_io import RigIO

HOP = np.array([4, 4, 4, 4, 20, 20, 20, 20, 0.08, -0.27], np.float32)
EXIT_WITHIN_S = 1.5
"""s from the signal to the exit (measured: about 0.1 s; the margin is for a busy machine)."""
BUSY_RIG = load_rig_config(None, link={"watchdog_ms": 40.0})
"""The real-time fault tests' 40 ms watchdog (a busy 2-core machine)."""
LEGJUMP = [sys.executable, "-m", "agents.cli", "rig", "emulate"]
CODES = {signal.SIGTERM: 143, signal.SIGINT: 130}


class _Controller:
    """A planner-free episode of hops on the emulator in a thread, until the rig goes away."""

    def __init__(self, addr) -> None:
        self.io = RigIO(addr, rig=BUSY_RIG)
        self.env = LegJumpEnv(terrain="flat", io=self.io)
        self.env.reset(seed=0)
        self.failures: list = []
        self.thread = threading.Thread(target=self._run, daemon=True)
        self.thread.start()

    def _run(self) -> None:
        while True:
            _, _, terminated, truncated, info = self.env.step(HOP)
            if info["failure"] == "link_lost":
                self.failures.append("link_lost")
                return
            if terminated or truncated:
                self.env.reset()


def _signal_and_wait(proc: subprocess.Popen, sig: int) -> tuple[int, float]:
    below = descendants(proc.pid)
    t0 = time.monotonic()
    proc.send_signal(sig)
    try:
        proc.wait(timeout=30)
    except subprocess.TimeoutExpired:
        proc.kill()
        raise
    took = time.monotonic() - t0
    stop_process(proc)
    assert not any(alive(p) for p in below | {proc.pid})  # nothing left behind
    return proc.returncode, took


def _check(sig, session: bool, command=None) -> subprocess.Popen:
    proc, addr = spawn_emulator(command=command)
    try:
        ctl = _Controller(addr) if session else None
        if ctl is not None:
            deadline = time.monotonic() + 10
            while ctl.io.step_info()["link_readings"] < 200 and time.monotonic() < deadline:
                time.sleep(0.01)  # a jump under way
        rc, took = _signal_and_wait(proc, sig)
    finally:
        stop_process(proc)
    assert rc == CODES[sig], proc.errors
    assert took < EXIT_WITHIN_S
    assert "Traceback" not in proc.errors
    assert f"rig emulator: {int(session)} session(s)" in proc.output  # its clean-up ran
    if ctl is not None:
        ctl.thread.join(5)
        assert ctl.failures == ["link_lost"]  # the controller saw the rig go
        assert ctl.io.link.msg.mode == Mode.OFF  # its last reading: the drives were off
        ctl.env.close()
    return proc


@pytest.mark.parametrize("session", [False, True], ids=["idle", "session"])
@pytest.mark.parametrize("sig", [signal.SIGTERM, signal.SIGINT], ids=["SIGTERM", "SIGINT"])
def test_a_signal_stops_the_emulator_process_at_once(sig, session):
    _check(sig, session)


@pytest.mark.slow
@pytest.mark.parametrize("session", [False, True], ids=["idle", "session"])
@pytest.mark.parametrize("sig", [signal.SIGTERM, signal.SIGINT], ids=["SIGTERM", "SIGINT"])
def test_a_signal_stops_legjump_rig_emulate_at_once(sig, session):
    proc = _check(sig, session, LEGJUMP)
    word = "terminated" if sig == signal.SIGTERM else "interrupted"
    assert f"legjump rig: {word}" in proc.errors  # agents.cli's own handling, then the exit
