"""The IOBackend contract, one test over MujocoIO and RigIO → emulator (lockstep, --no-boom,
--ideal): the same torques and actions give the same readings, touchdowns and trajectories.

Stated tolerance: 1e-9 (m, rad, s). In practice the two are bit-for-bit equal: the emulator
runs the same MjSpec (leg_env.sim.build_spec) and the protocol carries float64.
"""

import numpy as np
import pytest

from leg_env.env import LegJumpEnv
from leg_env.hardware.emulator import RigEmulator
from leg_env.hardware.rig_io import RigIO
from leg_env.robot import load_robot
from leg_env.sim import MujocoIO, standing_qpos
from leg_env.terrain import load_terrain

TOL = 1e-9
HOPS = [
    np.array([4, 4, 4, 4, 20, 20, 20, 20, 0.08, -0.27], np.float32),
    np.array([2, 6, 6, 2, 18, 24, 24, 18, 0.1, -0.26], np.float32),
    np.array([0, 2, 2, 0, 16, 20, 20, 16, 0.05, -0.27], np.float32),
]


@pytest.fixture(scope="module")
def emulator():
    emu = RigEmulator(lockstep=True, boom=False, ideal=True).start()
    yield emu
    emu.stop()


@pytest.fixture(params=["mujoco", "rig"])
def backend(request, emulator):
    robot, flat = load_robot(), load_terrain("flat")
    if request.param == "mujoco":
        yield MujocoIO(robot, flat, 0.001)
        return
    io = RigIO(emulator.address, robot)
    io.set_terrain(flat)
    yield io
    io.close()


def test_what_a_reading_reflects_and_what_actuate_returns(backend):
    """Reading 0 is the robot at rest at qpos, time 0; the reading after the k-th advance is
    the state k ticks later under the torques given before it; actuate returns the clamp."""
    robot, flat = load_robot(), load_terrain("flat")
    qpos = standing_qpos(robot, flat, 0.25)
    s0 = backend.reset(qpos)
    assert s0.time == 0.0
    assert (s0.x, s0.z, s0.q_hip, s0.q_knee) == tuple(qpos)
    assert (s0.vx, s0.vz, s0.dq_hip, s0.dq_knee) == (0.0, 0.0, 0.0, 0.0)
    assert backend.actuate(25.0, -12.5) == (10.0, -10.0)  # clamped to ±10 N m
    assert backend.actuate(1.5, -0.5) == (1.5, -0.5)  # the last call before advance counts
    # the expected state after one tick: MuJoCo stepped once with (1.5, -0.5)
    ref = MujocoIO(robot, flat, 0.001)
    ref.reset(qpos)
    ref.actuate(1.5, -0.5)
    ref.advance()
    backend.advance()
    s1, r1 = backend.sense(), ref.sense()
    assert s1.time == pytest.approx(0.001, abs=1e-12)
    assert np.allclose(s1[:8], r1[:8], atol=TOL, rtol=0) and s1.contact == r1.contact
    for k in range(2, 6):
        backend.actuate(0.0, 0.0)
        backend.advance()
        assert backend.sense().time == pytest.approx(0.001 * k, abs=1e-12)


def _episode(io=None):
    env = LegJumpEnv(terrain="flat", io=io, record_trajectory=True)
    env.reset(seed=0)
    out = []
    for a in HOPS:
        _, reward, terminated, truncated, info = env.step(a)
        out.append((info, reward))
        if terminated or truncated:
            break
    env.close()
    return out


def test_same_actions_same_touchdowns_and_trajectory(emulator):
    sim = _episode()
    rig = _episode(RigIO(emulator.address))
    assert len(sim) == len(rig) == len(HOPS)
    for (a, ra), (b, rb) in zip(sim, rig):
        assert a["failure"] is None and b["failure"] is None
        assert np.allclose(a["foothold"], b["foothold"], atol=TOL, rtol=0)
        assert abs(a["flight_time"] - b["flight_time"]) < TOL
        assert ra == pytest.approx(rb, abs=1e-9)
        ta, tb = a["trajectory"], b["trajectory"]
        assert len(ta.t) == len(tb.t)
        for field in ("t", "base", "base_vel", "q", "tau", "grf_cmd", "phase"):
            assert np.allclose(getattr(ta, field), getattr(tb, field), atol=TOL, rtol=0), field
        assert b["link_lost"] == 0 and b["link_rejected"] == 0
        assert b["link_readings"] == b["link_ticks"] == len(tb.t) or b["link_readings"] > 0
