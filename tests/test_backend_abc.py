"""The IO backend contract as an abstract base class (``leg_env/backend.py``): its declared
defaults, the backends that subclass it, no members looked up by name in the env, the
controller or the planner policy, and the effective mass as one setting that the controller's
stance reference and the planner both read."""

import re
from pathlib import Path

import numpy as np
import pytest

from leg_env.backend import IOBackend, lumped_mass
from leg_env.env import LegJumpEnv
from leg_env.hardware.rig_io import RigIO
from leg_env.robot import load_robot
from leg_env.sim import MujocoIO
from leg_env.terrain import load_terrain

ROOT = Path(__file__).resolve().parents[1]
HOP = np.array([12] * 4 + [24] * 4 + [0.12, -0.27], np.float32)


class _Heavy(MujocoIO):
    """A MuJoCo backend that declares an effective mass, as the boom rig does."""

    effective_mass = 3.25


def test_backends_subclass_the_contract():
    assert issubclass(MujocoIO, IOBackend) and issubclass(RigIO, IOBackend)
    with pytest.raises(TypeError, match="abstract"):
        IOBackend()

    class Partial(IOBackend):
        def reset(self, qpos): ...
        def sense(self): ...
        def actuate(self, tau_hip, tau_knee): ...

    with pytest.raises(TypeError, match="advance"):
        Partial()


def test_declared_defaults():
    io = MujocoIO(load_robot(), load_terrain("flat"), 0.001)
    assert io.step_info() == {}
    assert io.effective_mass is None and io.flight is None and io.foot_reach(0.01) is None
    assert io.set_terrain(load_terrain("flat")) is None and io.close() is None
    assert io.mark_outcome("success") is None
    assert len(io.contact_force()) == 2  # MujocoIO measures it; the default is None
    assert IOBackend.contact_force(io) is None


@pytest.mark.parametrize("path", ["leg_env/env.py", "leg_env/control.py", "planners/policy.py"])
def test_no_backend_member_looked_up_by_name(path):
    text = (ROOT / path).read_text()
    probes = re.findall(r"(?:getattr|hasattr)\((?:self\.)?(?:env\.)?(?:io|_backend)\b", text)
    assert probes == []


def test_lumped_mass():
    assert lumped_mass("robot", _Heavy.__new__(_Heavy), 2.0) == 2.0
    assert lumped_mass("backend", _Heavy.__new__(_Heavy), 2.0) == 3.25
    assert lumped_mass("backend", None, 2.0) == 2.0
    assert lumped_mass(1.5, None, 2.0) == 1.5
    with pytest.raises(ValueError, match="effective_mass"):
        lumped_mass("boom", None, 2.0)


@pytest.mark.parametrize("choice", [None, "backend", "robot", 2.75])
def test_controller_and_planner_read_the_same_effective_mass(choice):
    from planners.policy import PlannerPolicy

    robot, flat = load_robot(), load_terrain("flat")
    env = LegJumpEnv(terrain=flat, io=_Heavy(robot, flat, 0.001))
    policy = PlannerPolicy(env, effective_mass=choice)
    env.reset(seed=0)
    seen = []
    jump = env.controller.jump
    env.controller.jump = lambda io, a, f, rec, mass: seen.append(mass) or jump(io, a, f, rec, mass)
    env.step(HOP)
    expected = {None: 3.25, "backend": 3.25, "robot": robot.mass, 2.75: 2.75}[choice]
    assert env.effective_mass == policy.effective_mass
    assert seen == [expected] and policy.planning_robot().mass == expected
