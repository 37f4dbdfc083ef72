"""Domain randomization: a new robot and new sensing errors for every episode, for training.

With an env config's ``domain_randomization`` block (:class:`DomainRandomization`), each
``LegJumpEnv.reset`` draws, uniformly within the block's ranges, scales of the simulated
robot: its total mass (the change on the base, as ``configs/robot/leg-mass-110.yaml`` makes
it), each link's mass (the thigh; the shank with the foot, as ``leg-heavy-leg.yaml``), the
foot–ground friction coefficient (``leg-friction-06.yaml``) and each motor's torque limit
(``leg-torque-90.yaml``); and a bias for each observation group, held for the episode, on top
of fresh Gaussian noise at every observation. A scale range ``[s, s]`` is one fixed model
error.

The draws change copies of the nominal values on the existing ``mujoco.MjModel`` (no new
compile; :func:`mujoco.mj_setConst` brings the derived constants along). Like the model-error
robots, only the simulated robot changes: the jump controller and a planner keep the nominal
robot they believe in (its mass for the feedforward, its friction cone, its torque clamp), so
the agent learns to act through the error rather than being told it. The draws come from a
child of the env's seeded generator, so the same seed gives the same robots, and the terrain
draws of a run are the same with and without randomization.
"""

from __future__ import annotations

import math
from dataclasses import asdict, dataclass, fields
from typing import TYPE_CHECKING

import mujoco
import numpy as np

from leg_env.robot import RobotParams

if TYPE_CHECKING:  # leg_env.sim imports the env config, which imports this module
    from leg_env.sim import MujocoIO

_BODIES = ("base", "thigh", "shank")
"""The model's bodies whose mass and inertia are drawn (the shank body carries the foot)."""


def child_rng(parent: np.random.Generator) -> np.random.Generator:
    """A generator of its own from ``parent``'s seed (a spawned child of its seed sequence):
    the same seed gives the same draws, and ``parent``'s own stream (the env's random
    terrains) is left as it is."""
    return np.random.default_rng(parent.bit_generator.seed_seq.spawn(1)[0])


def _check_scale(name: str, r: tuple[float, float]) -> None:
    lo, hi = r
    if not 0 < lo <= hi < math.inf:
        raise ValueError(f"{name}: expected [low, high] with 0 < low <= high, found {list(r)}")


@dataclass(frozen=True)
class SensingNoise:
    """Standard deviations of a Gaussian error on each group of the observation
    (:class:`leg_env.env.LegJumpEnv`'s table): ``base_position`` (m, indices 0–1),
    ``base_velocity`` (m/s, 2–3), ``slope`` (rad, 4) and ``terrain`` (m, each visible segment's
    end points and the goal's bounds and height). The presence flags and the jump budget are
    exact."""

    base_position: float = 0.0
    base_velocity: float = 0.0
    slope: float = 0.0
    terrain: float = 0.0

    def __post_init__(self) -> None:
        for f in fields(self):
            v = getattr(self, f.name)
            if not 0 <= v < math.inf:
                raise ValueError(f"{f.name}: expected a standard deviation >= 0, found {v}")

    def per_index(self, n_obs_segments: int) -> np.ndarray:
        """The standard deviation of each observation index for ``n_obs_segments`` visible
        segments (the env's layout: 5 + 5·K + 4 entries)."""
        k = n_obs_segments
        std = np.zeros(5 + 5 * k + 4)
        std[0:2] = self.base_position
        std[2:4] = self.base_velocity
        std[4] = self.slope
        for i in range(k):
            std[5 + 5 * i : 9 + 5 * i] = self.terrain
        std[-4:-1] = self.terrain
        return std


@dataclass(frozen=True)
class DomainRandomization:
    """Ranges ``[low, high]`` of the per-episode scales of the simulated robot, and the sensing
    errors (see the module docstring); a field left out does not vary.

    Attributes:
        mass_scale: the robot's total mass times this, the difference on the base.
        link_mass_scale: each link's mass (and inertia) times its own draw: the thigh, the
            shank with the foot.
        friction_scale: the Coulomb coefficient of every foot–ground contact times this.
        torque_scale: each motor's torque limit (hip, knee: one draw each) times this.
        observation_noise: standard deviations of fresh noise at every observation.
        observation_bias: standard deviations of a bias drawn at reset, held for the episode.
    """

    mass_scale: tuple[float, float] = (1.0, 1.0)
    link_mass_scale: tuple[float, float] = (1.0, 1.0)
    friction_scale: tuple[float, float] = (1.0, 1.0)
    torque_scale: tuple[float, float] = (1.0, 1.0)
    observation_noise: SensingNoise = SensingNoise()
    observation_bias: SensingNoise = SensingNoise()

    def __post_init__(self) -> None:
        for name in ("mass_scale", "link_mass_scale", "friction_scale", "torque_scale"):
            _check_scale(name, getattr(self, name))

    def check_robot(self, robot: RobotParams) -> None:
        """Refuse a ``mass_scale`` whose low end leaves the base of ``robot`` (the simulated
        one) no mass: the links keep theirs, so the base gets ``low · mass − links``."""
        base = self.mass_scale[0] * robot.mass - robot.link_masses.total
        if base <= 0:
            raise ValueError(
                f"domain_randomization.mass_scale: low {self.mass_scale[0]} leaves the base "
                f"{base:.4g} kg ({robot.mass} kg robot, {robot.link_masses.total} kg of links)"
            )


@dataclass(frozen=True)
class RobotDraw:
    """One episode's draws (``info["domain_randomization"]`` at reset).

    Attributes:
        mass_scale: of the total mass (the base takes the difference).
        link_mass_scale: (thigh, shank with the foot).
        friction_scale: of the contact's Coulomb coefficient.
        torque_scale: (hip, knee) of the torque limits.
        observation_bias: added to each observation index this episode (the env's units).
    """

    mass_scale: float
    link_mass_scale: tuple[float, float]
    friction_scale: float
    torque_scale: tuple[float, float]
    observation_bias: tuple[float, ...]

    def info(self) -> dict[str, object]:
        """The draws as plain numbers and lists."""
        return {k: list(v) if isinstance(v, tuple) else v for k, v in asdict(self).items()}


class EpisodeRandomizer:
    """Draws an episode's robot and sensing errors and puts them on a MuJoCo backend.

    It keeps the nominal values of the model it last saw, so a draw never builds on another.

    Args:
        config: the ranges (checked against the simulated robot by the env:
            :meth:`DomainRandomization.check_robot`).
        n_obs_segments: the env's visible segments (the observation's layout).
    """

    def __init__(self, config: DomainRandomization, n_obs_segments: int) -> None:
        self.config = config
        self.rng: np.random.Generator | None = None
        """The generator of the draws and the noise (the env sets it: a child of its seed)."""
        self._noise_std = config.observation_noise.per_index(n_obs_segments)
        self._bias_std = config.observation_bias.per_index(n_obs_segments)
        self._k = n_obs_segments
        self._model: mujoco.MjModel | None = None
        self._nominal: dict[str, np.ndarray] = {}
        self.draw: RobotDraw | None = None

    def new_episode(self, io: MujocoIO) -> RobotDraw:
        """Draw this episode's robot and bias and set the robot on ``io`` from its nominal
        values, before the env stands it up."""
        c, rng = self.config, self.rng
        self.draw = RobotDraw(
            mass_scale=float(rng.uniform(*c.mass_scale)),
            link_mass_scale=tuple(float(v) for v in rng.uniform(*c.link_mass_scale, 2)),
            friction_scale=float(rng.uniform(*c.friction_scale)),
            torque_scale=tuple(float(v) for v in rng.uniform(*c.torque_scale, 2)),
            observation_bias=tuple(float(v) for v in self._bias_std * rng.standard_normal(
                self._bias_std.size)),
        )  # fmt: skip
        self._apply(io, self.draw)
        return self.draw

    def _apply(self, io: MujocoIO, draw: RobotDraw) -> None:
        m = io.model
        if m is not self._model:  # a new terrain's model: its values are the nominal ones
            self._model = m
            self._nominal = {
                k: getattr(m, k).copy()
                for k in ("body_mass", "body_inertia", "geom_friction", "actuator_ctrlrange")
            }
            self._nominal["subtree"] = m.body_subtreemass.copy()
        nom = self._nominal
        base, thigh, shank = (m.body(name).id for name in _BODIES)
        total, links = nom["subtree"][base], nom["subtree"][thigh]
        scales = np.ones(m.nbody)
        scales[base] = (draw.mass_scale * total - links) / nom["body_mass"][base]
        scales[thigh], scales[shank] = draw.link_mass_scale
        m.body_mass[:] = nom["body_mass"] * scales
        m.body_inertia[:] = nom["body_inertia"] * scales[:, None]
        m.geom_friction[:, 0] = nom["geom_friction"][:, 0] * draw.friction_scale
        hip, knee = nom["actuator_ctrlrange"][:, 1] * np.array(draw.torque_scale)
        io.set_torque_limit(float(hip), float(knee))
        mujoco.mj_setConst(m, io.data)

    def observe(self, obs: np.ndarray) -> np.ndarray:
        """``obs`` with the episode's bias and fresh noise on each group; a segment slot the
        observation leaves empty (its presence flag 0) stays zero."""
        noise = self._noise_std * self.rng.standard_normal(obs.size)
        error = np.asarray(self.draw.observation_bias) + noise
        for i in range(self._k):
            error[5 + 5 * i : 10 + 5 * i] *= obs[9 + 5 * i]
        return (obs + error).astype(np.float32)
