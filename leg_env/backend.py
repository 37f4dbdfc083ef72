"""The IO backend contract between the jump controller and a robot, simulated or real.

A backend gives one reading per control tick and takes one torque command per tick
(DESIGN.md "IO backends"). :class:`leg_env.sim.MujocoIO` is the simulator; the hardware
backend and the emulated rig implement the same three methods, so the controller and the env
are written once.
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
