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
failure it names.

:class:`IOBackend` is an abstract base class: the four methods above are abstract, and every
other member the env, the controller and the planner policy use is declared here with its
default, which a backend overrides where it has more to say: ``set_terrain`` (a backend that
serves any terrain, told the env's at reset; no-op), ``step_info`` (extra ``info`` keys, e.g.
link statistics; ``{}``), ``close`` (no-op), ``mark_outcome`` (how an episode ended, for a log;
no-op), ``contact_force`` (for a recorded trajectory; None), and the planner policy's, where
the robot differs from the planar model it plans on: ``effective_mass`` (kg to plan with;
None: the robot's), ``foot_reach(slide)`` (m a touchdown may lie off the base; None: no limit)
and ``flight`` (the flight where it is not ballistic in the planar coordinates; None:
ballistic; :class:`planners.policy.PlannerPolicy`).

Which mass the controller's stance reference and the planner lump at the base is one setting,
:data:`EffectiveMass` (``LegJumpEnv.effective_mass``), resolved by :func:`lumped_mass`.
"""

from __future__ import annotations

from abc import ABC, abstractmethod
from typing import Any, Literal, NamedTuple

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


class IOBackend(ABC):
    """What the controller, the env and the planner policy need from a robot."""

    timestep: float
    """Control period (s)."""

    effective_mass: float | None = None
    """kg the planner (and the stance reference) may lump at the base on this backend; None:
    the robot's mass (a backend without a boom)."""

    flight: Any = None
    """The backend's flight model (a :class:`planners.flight.FlightModel`, e.g. the boom's
    :class:`leg_env.hardware.boom.BoomFlight`); None: ballistic in the planar coordinates."""

    @abstractmethod
    def reset(self, qpos: np.ndarray) -> Sensors:
        """Bring the robot to rest at ``qpos`` = [x, z, q_hip, q_knee]; time restarts at 0."""

    @abstractmethod
    def sense(self) -> Sensors:
        """The latest reading."""

    @abstractmethod
    def actuate(self, tau_hip: float, tau_knee: float) -> tuple[float, float]:
        """Command joint torques (N m); returns the torques applied after the backend's clamp."""

    @abstractmethod
    def advance(self) -> None:
        """Let one control period pass (a physics step, or wait for the next packet)."""

    def set_terrain(self, terrain: Any) -> None:  # noqa: B027  (a default, not abstract)
        """Serve ``terrain`` (a :class:`leg_env.terrain.Terrain`) from the next reset on."""

    def step_info(self) -> dict[str, Any]:
        """Extra ``info`` keys of an env step (e.g. link statistics)."""
        return {}

    def close(self) -> None:  # noqa: B027
        """Release the robot (the rig's torques off); idempotent."""

    def mark_outcome(self, outcome: str) -> None:  # noqa: B027
        """Note how the episode ended (``"success"``, a failure), e.g. in a log."""

    def ground_force(self) -> float | None:
        """The ground's normal force on the foot now (N), read every contact tick for the
        landing's peak force; None where the backend does not measure it (the rig)."""
        return None

    def contact_force(self) -> tuple[float, float] | None:
        """The ground's force on the foot (N, x and z) for a recorded trajectory; None where
        the backend does not measure it."""
        return None

    def foot_reach(self, slide: float) -> float | None:
        """m the planner may put a touchdown off the base for a planted foot to slide at most
        ``slide`` m; None: no limit."""
        return None


EffectiveMass = float | Literal["backend", "robot"]
"""The mass (kg) the controller's stance reference and the planner lump at the base: a number
is that mass, ``"backend"`` the backend's :attr:`IOBackend.effective_mass` (the robot's where it
has none), ``"robot"`` the robot's. One setting, ``LegJumpEnv.effective_mass``, read by both."""


def lumped_mass(choice: EffectiveMass, io: IOBackend | None, robot_mass: float) -> float:
    """The kg of ``choice`` (see :data:`EffectiveMass`) on ``io`` for a robot of ``robot_mass``.

    Raises:
        ValueError: a choice that is none of those.
    """
    if choice == "robot":
        return robot_mass
    if choice == "backend":
        mass = None if io is None else io.effective_mass
        return robot_mass if mass is None else float(mass)
    if isinstance(choice, str) or not choice > 0:
        raise ValueError(f"effective_mass: expected kg > 0, 'backend' or 'robot', found {choice!r}")
    return float(choice)
