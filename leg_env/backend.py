"""The IO backend contract between the jump controller and a robot, simulated or real.

A backend gives one reading per control tick and takes one torque command per tick
(docs/design.md "The IO backend contract"). :class:`leg_env.sim.MujocoIO` is the simulator;
:class:`leg_env.hardware.rig_io.RigIO` talks to the rig (or its emulator) over UDP. Both
implement the same methods, so the controller and the env are written once.

The contract (pinned by ``tests/test_hardware_contract.py`` over the sim and the emulated rig):

* ``reset(qpos)`` returns reading 0, the robot at rest at ``qpos``, ``time`` 0;
* the reading after the k-th ``advance()`` reflects the state k control periods after the
  reset (``time == k * timestep`` up to the backend's clock), under the torques of the
  ``actuate`` call made before that ``advance()``;
* ``actuate`` returns the torques the backend applies in the coming period, after its own
  clamp (and, on the rig, its safety rules).

A backend that must stop the robot (a lost link, a rig fault, a joint or boom limit) turns the
torques off itself and raises :class:`BackendStop`; the env ends the episode with the
failure it names. Optional methods the env uses where a backend has them: ``set_terrain``
(a backend that serves any terrain, told the env's at reset), ``step_info`` (extra ``info``
keys, e.g. link statistics) and ``close``; and the planner policy's, where the robot differs
from the planar model it plans on: ``effective_mass`` (kg to plan with), ``foot_reach(slide)``
(m a touchdown may lie off the base) and ``flight`` (the flight where it is not ballistic in the
planar coordinates; :class:`planners.policy.PlannerPolicy`).
"""

from __future__ import annotations

from typing import NamedTuple, Protocol

import numpy as np


class Sensors(NamedTuple):
    """One reading of the robot (what the rig's encoders and contact switch give).

    A NamedTuple rather than a dataclass: it is created every tick and must stay cheap.

    Attributes:
        q_hip, q_knee: joint angles (rad), convention of :mod:`leg_env.robot`.
        dq_hip, dq_knee: joint velocities (rad/s).
        x, z: base position, world frame (m) (boom angles × boom radius on the rig).
        vx, vz: base velocity (m/s).
        contact: the foot touches the ground.
        time: backend time (s) since reset.
    """

    q_hip: float
    q_knee: float
    dq_hip: float
    dq_knee: float
    x: float
    z: float
    vx: float
    vz: float
    contact: bool
    time: float


class BackendStop(RuntimeError):
    """The backend stopped the robot and the episode cannot go on.

    Attributes:
        failure: the :class:`leg_env.control.Failure` value it maps to (``"link_lost"``,
            ``"rig_fault"``, ``"joint_limit"``, ``"boom_limit"``).
    """

    def __init__(self, failure: str, message: str) -> None:
        super().__init__(message)
        self.failure = failure


class IOBackend(Protocol):
    """What the controller needs from a robot."""

    timestep: float
    """Control period (s)."""

    def reset(self, qpos: np.ndarray) -> Sensors:
        """Bring the robot to rest at ``qpos`` = [x, z, q_hip, q_knee]; time restarts at 0."""
        ...

    def sense(self) -> Sensors:
        """The latest reading."""
        ...

    def actuate(self, tau_hip: float, tau_knee: float) -> tuple[float, float]:
        """Command joint torques (N m); returns the torques applied after the backend's clamp."""
        ...

    def advance(self) -> None:
        """Let one control period pass (a physics step, or wait for the next packet)."""
        ...
