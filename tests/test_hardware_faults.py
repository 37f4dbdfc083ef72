"""Faults, each with its documented outcome, nothing hanging, no process left behind."""

import ast
import os
import re
import signal
import subprocess
import sys
import threading
import time

import numpy as np
import pytest

from leg_env.env import LegJumpEnv
from leg_env.hardware.config import load_rig_config
from leg_env.hardware.emulator import RigEmulator
from leg_env.hardware.emulator_cli import spawn_emulator, stop_process
from leg_env.hardware.faults import FaultSpec
from leg_env.hardware.rig_io import RigIO

HOP = np.array([4, 4, 4, 4, 20, 20, 20, 20, 0.08, -0.27], np.float32)
SLACK_S = 0.03
"""s beyond the watchdog that the stop may take on a busy machine (scheduling, one select)."""
BUSY_RIG = load_rig_config(None, link={"watchdog_ms": 40.0})
"""A 40 ms watchdog for the real-time tests: on a shared 2-core CI machine a process can be off
the CPU for 20 ms, which the default would call a lost link before the fault is injected."""


def _off_commands(proc: subprocess.Popen) -> int:
    """OFF commands the emulator process took, from its end-of-run line."""
    stop_process(proc)
    m = re.search(r"'OFF': (\d+)", proc.output)
    return int(m.group(1)) if m else -1


@pytest.fixture
def spawned():
    procs = []

    def start(*args):
        proc, addr = spawn_emulator(*args)
        procs.append(proc)
        return proc, addr

    yield start
    for proc in procs:
        stop_process(proc)
        assert proc.poll() is not None  # reaped: no orphan


def _two_hops_without_link_loss(addr) -> dict:
    """Two hops on flat through the real-time emulator at ``addr``; none loses the link.
    Returns the last step's ``info``."""
    env = LegJumpEnv(terrain="flat", io=RigIO(addr, rig=BUSY_RIG))
    env.reset(seed=0)
    infos = []
    for _ in range(2):
        _, _, terminated, truncated, info = env.step(HOP)
        infos.append(info)
        if terminated or truncated:
            break
    env.close()
    assert all(i["failure"] != "link_lost" for i in infos)
    return infos[-1]


@pytest.mark.slow
def test_loss_and_delay_the_episode_goes_on_with_statistics(spawned):
    _, addr = spawned("--faults", "loss=0.05,delay_ms=3", "--seed", "3")
    info = _two_hops_without_link_loss(addr)
    assert info["link_lost"] > 0  # 5 % of the readings never came
    assert info["link_readings"] > 200
    assert info["link_latency_median_ms"] >= 3.0  # reading → command: 1.5 ms each way


def _end_line(proc: subprocess.Popen, name: str) -> dict:
    """A dict of the emulator process's end-of-run line (``drops``, ``faults``)."""
    stop_process(proc)
    m = re.search(name + r" (\{[^}]*\})", proc.output)
    assert m, proc.output + proc.errors
    return ast.literal_eval(m.group(1))


def test_corrupted_datagrams_are_dropped_and_counted_both_ways_and_the_episode_goes_on(spawned):
    proc, addr = spawned("--faults", "corrupt=0.02", "--seed", "5")
    info = _two_hops_without_link_loss(addr)
    assert info["link_readings"] > 200
    rejects = info["link_rejects"]
    bad = rejects["crc"] + rejects["malformed"]  # a flipped bit fails the CRC (or the magic)
    # a dropped reading is a gap in the sequence (seen once the next one comes)
    assert bad > 0 and info["link_lost"] >= bad - 1
    faults = _end_line(proc, "faults")
    drops = _end_line(proc, "drops")
    assert 0 < bad <= faults["corrupted_out"]  # (the last may have come after the close)
    # every corrupted command was dropped by the rig's framing check, none acted on
    assert faults["corrupted_in"] > 0
    assert drops.get("crc", 0) + drops.get("malformed", 0) == faults["corrupted_in"]


def test_delay_holds_datagrams_both_ways():
    """delay_ms is added to the round trip: half on the way out, half on the way in."""
    with RigEmulator(lockstep=True, boom=False, ideal=True, faults=FaultSpec(delay_ms=4)) as emu:
        with RigIO(emu.address) as io:
            rtts = [io.ping(i) for i in range(5)]  # PING in, PONG out
            io.reset([0.0, 0.25, -0.9, 1.8])
            for _ in range(20):
                io.actuate(0.0, 0.0)
                io.advance()
            info = io.step_info()
    assert min(rtts) >= 4e-3
    # the rig's clock, a reading sent → the command answering it taken: both held 2 ms
    assert info["link_latency_median_ms"] >= 4.0
    assert info["link_readings"] == 20 and info["link_lost"] == 0


def test_sensor_freeze_is_link_lost_within_the_watchdog_with_torque_off(spawned):
    proc, addr = spawned("--faults", "freeze_ms=50,freeze_at=0.45")
    io = RigIO(addr, rig=BUSY_RIG)
    env = LegJumpEnv(terrain="flat", io=io)
    env.reset(seed=0)  # 0.2 s of standing: the freeze comes during the first jump (or the
    for _ in range(3):  # second, if a busy machine made the stand slow)
        _, _, terminated, truncated, info = env.step(HOP)
        if terminated or truncated:
            break
    assert terminated and not truncated and info["failure"] == "link_lost"
    assert info["link_rejects"]["stale"] > 0  # the frozen readings were dropped
    assert io.stop_delay_s <= io.rig.link.watchdog_ms / 1e3 + SLACK_S
    assert io.torque_off_sent >= 1
    env.close()
    stop_process(proc)
    assert _off_commands(proc) >= io.rig.link.torque_off_repeats  # the rig got them


def test_emulator_killed_mid_jump_is_link_lost_with_torque_off(spawned):
    proc, addr = spawned()
    io = RigIO(addr, rig=BUSY_RIG)
    env = LegJumpEnv(terrain="flat", io=io)
    env.reset(seed=0)
    killer = threading.Timer(0.1, proc.kill)  # SIGKILL during the stance
    killer.start()
    t0 = time.monotonic()
    _, _, terminated, _, info = env.step(HOP)
    killer.join()
    assert terminated and info["failure"] == "link_lost"
    assert time.monotonic() - t0 < 1.0
    assert io.stop_delay_s <= io.rig.link.watchdog_ms / 1e3 + SLACK_S
    assert io.torque_off_sent >= 1 and io.modes_sent["OFF"] >= io.rig.link.torque_off_repeats
    env.close()  # no hang on a dead peer
    assert proc.wait(5) == -signal.SIGKILL


def test_motor_fault_bit_stops_the_robot():
    faults = FaultSpec(motor_fault_at=0.3)
    with RigEmulator(lockstep=True, boom=False, ideal=True, faults=faults) as emu:
        env = LegJumpEnv(terrain="flat", io=RigIO(emu.address))
        env.reset(seed=0)
        _, _, terminated, _, info = env.step(HOP)
        assert terminated and info["failure"] == "rig_fault"
        assert "driver" in env.io.supervisor.stopped[1]
        assert emu.mode.name == "OFF"
        env.close()


def test_second_controller_refused_while_an_episode_runs():
    with RigEmulator(lockstep=True, boom=False, ideal=True) as emu:
        env = LegJumpEnv(terrain="flat", io=RigIO(emu.address))
        env.reset(seed=0)
        with pytest.raises(ConnectionError, match="busy"):
            RigIO(emu.address)
        _, _, _, _, info = env.step(HOP)  # the first goes on undisturbed
        assert info["failure"] is None
        env.close()


@pytest.mark.slow
def test_ctrl_c_during_a_hardware_episode_turns_torques_off_and_exits_cleanly(tmp_path):
    with RigEmulator(lockstep=True, boom=False, ideal=True) as emu:
        host, port = emu.address
        cmd = [
            sys.executable,
            "-m",
            "agents.cli",
            "rig",
            "run",
            "--address",
            f"{host}:{port}",
            "--terrain",
            "flat",
            "--policy",
            "random",
            "--episodes",
            "100000",
            "--log-dir",
            str(tmp_path),
        ]
        child = subprocess.Popen(
            cmd,
            stdout=subprocess.PIPE,
            stderr=subprocess.PIPE,
            text=True,
            env={**os.environ, "PYTHONUNBUFFERED": "1"},
        )
        try:
            deadline = time.monotonic() + 60
            line = ""
            while time.monotonic() < deadline and not line.startswith("jump"):
                line = child.stdout.readline()
                if not line and child.poll() is not None:
                    break
            assert line.startswith("jump"), child.stderr.read()
            off_before = emu.stats["commands"]["OFF"]
            child.send_signal(signal.SIGINT)
            rc = child.wait(30)
            err = child.stderr.read()
        finally:
            if child.poll() is None:
                child.kill()
                child.wait(5)
            child.stdout.close()
            child.stderr.close()
        deadline = time.monotonic() + 2.0  # the emulator thread takes the last packets
        while emu.session is not None and time.monotonic() < deadline:
            time.sleep(0.005)
        assert rc == 130, err
        assert "legjump rig: interrupted" in err and "Traceback" not in err
        assert emu.stats["commands"]["OFF"] >= off_before + 3  # torque-off sent on the way out
        assert emu.session is None  # and BYE: the rig is free
