"""RigIO's safety rules: the pure function alone, then live against the emulator."""

import math
import time

import numpy as np
import pytest

from leg_env.backend import BackendStop
from leg_env.hardware.config import load_rig_config
from leg_env.hardware.emulator import RigEmulator
from leg_env.hardware.protocol import Fault, Mode
from leg_env.hardware.rig_io import RigIO
from leg_env.hardware.safety import SafetyLimits, sanitise_command
from leg_env.robot import load_robot
from leg_env.sim import standing_qpos
from leg_env.terrain import load_terrain

LIMITS = SafetyLimits.from_config(load_robot(), load_rig_config())
D = math.radians
OK = dict(q_hip=D(-50), q_knee=D(100), dq_hip=1.0, dq_knee=-2.0, yaw=0.0, pitch=0.0, faults=0)


def cmd(th, tk, **kw):
    a = {**OK, **kw}
    return sanitise_command(
        th,
        tk,
        a["q_hip"],
        a["q_knee"],
        a["dq_hip"],
        a["dq_knee"],
        a["yaw"],
        a["pitch"],
        a["faults"],
        LIMITS,
    )


def test_within_limits_passes_unchanged():
    assert cmd(3.0, -4.0) == (Mode.TORQUE, 3.0, -4.0, False, None, "")


def test_torque_clamped_and_reported():
    c = cmd(12.0, -30.0)
    assert (c.mode, c.tau_hip, c.tau_knee, c.clamped, c.stop) == (
        Mode.TORQUE,
        10.0,
        -10.0,
        True,
        None,
    )


def test_soft_limit_brings_damping():
    c = cmd(5.0, 5.0, q_knee=D(169.0))
    k = LIMITS.damping_gain
    assert c.mode is Mode.DAMPING and c.stop is None
    assert (c.tau_hip, c.tau_knee) == (-k * 1.0, k * 2.0)
    assert "knee at 169.0 deg beyond its soft limits [8.0, 168.0]" in c.reason


def test_hard_limit_turns_off_with_an_error():
    c = cmd(5.0, 5.0, q_hip=D(-146.0))
    assert (c.mode, c.tau_hip, c.tau_knee, c.stop) == (Mode.OFF, 0.0, 0.0, "joint_limit")
    assert "hip at -146.0 deg beyond its hard limits" in c.reason


def test_boom_limits_turn_off():
    pitch_hi = LIMITS.pitch[1]
    assert cmd(1.0, 1.0, pitch=pitch_hi - 0.01).mode is Mode.TORQUE
    assert cmd(1.0, 1.0, pitch=pitch_hi + 0.01).stop == "boom_limit"
    assert cmd(1.0, 1.0, yaw=D(-36.0)).stop == "boom_limit"
    assert cmd(1.0, 1.0, yaw=None, pitch=None).mode is Mode.TORQUE  # a rig without a boom


@pytest.mark.parametrize("fault", [Fault.DRIVER, Fault.OVER_TEMPERATURE, Fault.ESTOP])
def test_fault_bits_stop_the_robot(fault):
    c = cmd(1.0, 1.0, faults=int(fault))
    assert (c.mode, c.stop) == (Mode.OFF, "rig_fault") and fault.name.lower() in c.reason
    assert cmd(1.0, 1.0, faults=int(Fault.WATCHDOG)).mode is Mode.TORQUE  # only reported


def test_non_finite_request_damps():
    assert cmd(math.nan, 1.0).mode is Mode.DAMPING


# -- live ------------------------------------------------------------------------------------


@pytest.fixture
def emulator():
    emu = RigEmulator(lockstep=True, boom=False, ideal=True).start()
    yield emu
    emu.stop()


def test_clamp_is_reported_in_info_and_applied(emulator):
    from leg_env.env import LegJumpEnv

    env = LegJumpEnv(terrain="flat", io=RigIO(emulator.address))
    env.reset(seed=0)
    io = env.io
    assert io.actuate(40.0, -40.0) == (10.0, -10.0)
    io.advance()
    assert io.link.msg.tau_hip == 10.0 and io.link.msg.tau_knee == -10.0  # what the rig applied
    assert io.step_info()["link_clamped_ticks"] == 1
    env.close()


def test_approaching_a_joint_limit_damps_then_turns_off(emulator):
    robot, flat = load_robot(), load_terrain("flat")
    qpos = standing_qpos(robot, flat, 0.25)
    hip = math.degrees(qpos[2])  # about -51 deg standing
    rig = load_rig_config(
        None,
        safety={
            "joint_soft_deg": {"hip": [hip - 4, 135.0]},
            "joint_hard_deg": {"hip": [hip - 8, 145.0]},
        },
    )
    with RigIO(emulator.address, robot, rig) as io:
        io.set_terrain(flat)
        io.reset(qpos)
        off0 = emulator.stats["commands"]["OFF"]
        modes = []
        with pytest.raises(BackendStop, match=r"hip at .* beyond its hard limits") as stop:
            for _ in range(2000):  # swing the thigh back until the backend stops it
                io.actuate(-4.0, 0.0)
                modes.append(io._next_cmd[0] if io._next_cmd else None)
                io.advance()
        assert stop.value.failure == "joint_limit"
        first_damping = modes.index(Mode.DAMPING)
        assert all(m is Mode.TORQUE for m in modes[:first_damping])
        assert all(m is Mode.DAMPING for m in modes[first_damping:-1])
        deadline = time.monotonic() + 2.0  # the emulator thread takes the OFFs in its time
        while emulator.stats["commands"]["OFF"] < off0 + 3 and time.monotonic() < deadline:
            time.sleep(0.005)
        assert emulator.stats["commands"]["OFF"] >= off0 + io.rig.link.torque_off_repeats
        assert emulator.mode is Mode.OFF
        assert io.step_info()["link_damping_ticks"] >= 1
        assert np.isfinite(io.sense().q_hip)
