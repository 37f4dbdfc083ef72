"""LegJumpHardware-v0: made by gym.make against an emulator, the operator, logs, the policy."""

import dataclasses
import subprocess
import sys
import time

import gymnasium as gym
import numpy as np
import pytest

import leg_env
from leg_env.hardware.emulator import RigEmulator
from leg_env.hardware.log import COLUMNS, load_log, plot_log
from leg_env.hardware.placing import PlaceRequest

HOP = np.array([4, 4, 4, 4, 20, 20, 20, 20, 0.08, -0.27], np.float32)


@pytest.fixture
def emulator():
    emu = RigEmulator(lockstep=True).start()  # the boom, noise on
    yield emu
    emu.stop()


def _address(emu):
    return f"{emu.address[0]}:{emu.address[1]}"


def test_made_by_gym_with_terrain_and_address(emulator, tmp_path):
    assert leg_env.HARDWARE_ENV_ID in gym.registry
    assert gym.spec(leg_env.HARDWARE_ENV_ID).nondeterministic
    env = gym.make(
        "LegJumpHardware-v0", terrain="flat", address=_address(emulator), log_dir=tmp_path
    )
    obs, info = env.reset(seed=0)
    assert info["terrain"] == "flat" and env.observation_space.contains(obs)
    assert emulator.terrain.name == "flat"  # the terrain went to the emulator at reset
    *_, info = env.step(HOP)
    assert info["failure"] is None
    for key in (
        "link_readings",
        "link_lost",
        "link_rejected",
        "link_rejects",
        "link_latency_median_ms",
        "link_latency_p99_ms",
    ):
        assert key in info
    env.close()
    deadline = time.monotonic() + 2.0
    while emulator.session is not None and time.monotonic() < deadline:
        time.sleep(0.005)
    assert emulator.session is None  # close() said BYE
    (log,) = sorted(tmp_path.glob("*.npz"))
    cols, meta = load_log(log)
    assert set(COLUMNS) <= set(cols)
    n = len(cols["t"])
    assert n == info["link_ticks"] + 1  # every tick, and the reading at reset
    assert np.all(np.diff(cols["t"]) > 0)
    assert meta["terrain"]["name"] == "flat"
    png = plot_log(log, tmp_path / "log.png")
    assert png.stat().st_size > 10_000


def test_reset_turns_torques_off_and_asks_the_operator(emulator):
    asked: list[PlaceRequest] = []

    def operator(request: PlaceRequest) -> None:
        assert request.rig.modes_sent["OFF"] >= 1  # torques were off before the placing
        asked.append(request)
        request.rig.place_emulated(request.qpos)

    env = gym.make(
        "LegJumpHardware-v0", terrain="paper-1", address=_address(emulator), operator=operator
    )
    env.reset(seed=0)
    env.reset(seed=1)
    assert len(asked) == 2
    x, z, _, _ = asked[0].qpos
    assert x == 0.0 and z == pytest.approx(0.25 + 0.0)
    assert asked[0].terrain.name == "paper-1"
    env.close()


def test_unknown_operator_is_an_error(emulator):
    with pytest.raises(ValueError, match="operator: expected one of"):
        gym.make("LegJumpHardware-v0", terrain="flat", address=_address(emulator), operator="robot")
    deadline = time.monotonic() + 2.0
    while emulator.session is not None and time.monotonic() < deadline:
        time.sleep(0.005)
    assert emulator.session is None  # the failed env closed its session


@pytest.mark.slow
def test_legjump_log_command(emulator, tmp_path):
    env = gym.make(
        "LegJumpHardware-v0", terrain="flat", address=_address(emulator), log_dir=tmp_path
    )
    env.reset(seed=0)
    env.step(HOP)
    env.close()
    (log,) = sorted(tmp_path.glob("*.npz"))
    out = subprocess.run(
        [sys.executable, "-m", "agents.cli", "log", str(log), "--png", str(tmp_path / "p.png")],
        capture_output=True,
        text=True,
        timeout=120,
    )
    assert out.returncode == 0, out.stderr
    assert "ticks" in out.stdout and (tmp_path / "p.png").is_file()


@pytest.mark.slow
@pytest.mark.parametrize("boom", [False, True])
def test_planner_policy_runs_unchanged_on_the_rig(boom):
    """Without the boom (ideal) the emulator is the simulator, and the plan works. On rig.yaml's
    boom (the paper's rig: the leg rigid on it, sensors and drives on) the planner, with the
    rig's effective mass and foot reach, reaches paper-2's platform too."""
    from planners.policy import PlannerPolicy

    with RigEmulator(lockstep=True, boom=boom, ideal=not boom) as emu:
        env = gym.make("LegJumpHardware-v0", terrain="paper-2", address=_address(emu))
        policy = PlannerPolicy(env)
        obs, _ = env.reset(seed=0)
        for _ in range(4):
            action, _ = policy.predict(obs)
            obs, _, terminated, truncated, info = env.step(action)
            if terminated or truncated:
                break
        env.close()
    assert info["is_success"], info["failure"]


@pytest.mark.parametrize("lockstep", [True, False])
def test_session_stays_alive_before_the_first_reset(lockstep):
    """A policy that takes longer to build than the rig's session timeout (2 s) must not lose
    the session between gym.make and reset: RigIO's idle thread keeps it alive."""
    from leg_env.hardware.config import load_rig_config

    rig = load_rig_config(None, firmware={"session_timeout_ms": 300.0})
    with RigEmulator(rig=rig, lockstep=lockstep, boom=False, ideal=True) as emu:
        env = gym.make("LegJumpHardware-v0", terrain="flat", address=_address(emu), rig=rig)
        time.sleep(1.0)
        assert emu.session is not None
        env.reset(seed=0)
        env.close()


@pytest.mark.parametrize("boom,mount", [(True, "rigid"), (True, "roll"), (False, "rigid")])
def test_planner_keeps_touchdowns_within_the_rigid_booms_reach(boom, mount):
    """On the rigid mount the planner's touchdowns stay within the rig's foot reach for
    policy.yaml's slide (a foot planted farther off the base slides radially as the base passes
    over it); the roll mount's hinge and the planar rig have no such limit, nor has MujocoIO.
    On either mount the planner plans with the boom's flight; without the boom, ballistic."""
    from leg_env.hardware.boom import BoomFlight
    from leg_env.hardware.config import load_rig_config
    from planners.policy import PlannerPolicy
    from planners.policy_config import load_policy_config

    rig = load_rig_config(None, boom={"mount": mount})
    slide = load_policy_config().backend_foot_slide
    sim = gym.make("LegJump-v3", terrain="flat")
    sim.reset(seed=0)
    free = PlannerPolicy(sim).planner().bounds.foot_target_x
    assert PlannerPolicy(sim).planner().flight is None
    with RigEmulator(rig=rig, lockstep=True, boom=boom, ideal=True) as emu:
        env = gym.make("LegJumpHardware-v0", terrain="flat", address=_address(emu), rig=rig)
        policy = PlannerPolicy(env)
        env.reset(seed=0)
        x_box = policy.planner().bounds.foot_target_x
        flight = policy.planner().flight
        off = dataclasses.replace(load_policy_config(), backend_flight=False)
        assert PlannerPolicy(env, policy_config=off).flight_model() is None
        env.close()
    assert flight == (BoomFlight(rig.boom.geometry) if boom else None)
    if boom and mount == "rigid":
        reach = rig.boom.geometry.touchdown_reach(slide)
        assert 0.1 < reach < free[1]  # the limit binds
        assert policy.foot_reach() == pytest.approx(reach)
        assert x_box == pytest.approx((-reach, reach))
    else:
        assert policy.foot_reach() is None
        assert x_box == free
