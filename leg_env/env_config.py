"""Settings of the env and its jump controller (``configs/env/legjump.yaml``)."""

from __future__ import annotations

import dataclasses
from dataclasses import dataclass
from pathlib import Path
from typing import Any

from leg_env.config import config_dir, from_dict, load_yaml, to_dict
from leg_env.domain_randomization import DomainRandomization


@dataclass(frozen=True)
class ControllerConfig:
    """Gains (N/m, N s/m) and failure bounds (s, m) of :mod:`leg_env.control`.

    ``stance_kp`` and ``stance_kd`` may be 0 (both 0: the paper's feedforward stance)."""

    swing_kp: float
    swing_kd: float
    swing_tuck_depth: float
    swing_lift: float
    swing_retract: float
    swing_extend: float
    swing_end: float
    min_extend_time: float
    landing_reach: float
    corner_skim: float
    stand_kp_x: float
    stand_kd_x: float
    stand_kp_z: float
    stand_kd_z: float
    stand_friction: float
    stance_kp: float
    stance_kd: float
    stance_max_correction: float
    min_flight_time: float
    max_flight_time: float
    slip_limit: float
    wall_tolerance: float
    overextension: float
    fall_height: float

    def __post_init__(self) -> None:
        for f in dataclasses.fields(self):
            if f.name in ("stance_kp", "stance_kd"):
                if not getattr(self, f.name) >= 0:
                    raise ValueError(
                        f"controller.{f.name} must be >= 0, found {getattr(self, f.name)}"
                    )
            elif not getattr(self, f.name) > 0:
                raise ValueError(f"controller.{f.name} must be > 0, found {getattr(self, f.name)}")
        if not self.swing_retract < self.swing_end - self.swing_extend < self.swing_end <= 1.0:
            raise ValueError(
                "controller: need swing_retract < swing_end - swing_extend < swing_end <= 1, "
                f"found {self.swing_retract}, {self.swing_extend}, {self.swing_end}"
            )
        if self.min_flight_time >= self.max_flight_time:
            raise ValueError(
                f"controller.min_flight_time {self.min_flight_time} must be < max_flight_time "
                f"{self.max_flight_time}"
            )


@dataclass(frozen=True)
class RewardWeights:
    """Weights of the named reward terms (see :class:`leg_env.env.LegJumpEnv`)."""

    progress: float
    success: float
    failure: float
    torque_saturation: float


OFFSCREEN_PX = (1920, 1080)
"""px, width and height of the MuJoCo model's offscreen buffer (:func:`leg_env.sim.new_spec`),
which ``render()`` draws into."""


@dataclass(frozen=True)
class EnvConfig:
    """Everything tunable of :class:`leg_env.env.LegJumpEnv` besides robot and terrain."""

    timestep: float
    max_jumps: int | None
    min_jumps: int
    jumps_per_metre: float
    settle_time: float
    reset_settle_time: float
    max_settle_time: float
    stand_height: float
    difficulty: float
    n_obs_segments: int
    render_width: int
    render_height: int
    controller: ControllerConfig
    reward: RewardWeights
    enforce_landing_limits: bool = False
    """A landing past the robot's ``landing_limits`` fails the jump (``hard_landing``); False
    reports it in ``info["landing_violations"]`` only (docs/agents.md, "Landing limits")."""
    domain_randomization: DomainRandomization | None = None
    """Per-episode scales of the simulated robot and sensing errors
    (:mod:`leg_env.domain_randomization`; docs/agents.md, "Domain randomization and the wide
    distribution"); None: the nominal robot, exact observations."""

    def __post_init__(self) -> None:
        if not 0 < self.timestep <= 0.01:
            raise ValueError(f"timestep must be in (0, 0.01] s, found {self.timestep}")
        if self.max_jumps is not None and self.max_jumps < 1:
            raise ValueError(f"max_jumps must be >= 1 or null, found {self.max_jumps}")
        if self.min_jumps < 1:
            raise ValueError(f"min_jumps must be >= 1, found {self.min_jumps}")
        if self.jumps_per_metre < 0:
            raise ValueError(f"jumps_per_metre must be >= 0 jumps/m, found {self.jumps_per_metre}")
        for name in ("settle_time", "reset_settle_time"):
            value = getattr(self, name)
            if not 0 <= value <= self.max_settle_time:
                raise ValueError(
                    f"{name} must be in [0, max_settle_time = {self.max_settle_time}] s, "
                    f"found {value}"
                )
        if self.stand_height <= 0:
            raise ValueError(f"stand_height must be > 0 m, found {self.stand_height}")
        if not 0 <= self.difficulty <= 1:
            raise ValueError(f"difficulty must be in [0, 1], found {self.difficulty}")
        if self.n_obs_segments < 1:
            raise ValueError(f"n_obs_segments must be >= 1, found {self.n_obs_segments}")
        if self.render_width < 16 or self.render_height < 16:
            raise ValueError("render_width and render_height must be >= 16 px")
        width, height = OFFSCREEN_PX
        if self.render_width > width or self.render_height > height:
            raise ValueError(
                f"render_width x render_height must fit the model's {width} x {height} px "
                f"offscreen buffer, found {self.render_width} x {self.render_height}"
            )


def load_env_config(path: str | Path | None = None, **overrides: Any) -> EnvConfig:
    """Load ``configs/env/legjump.yaml`` and apply keyword overrides (nested as dicts).

    Raises:
        ConfigError: on a malformed file, an unknown override or an invalid value.
    """
    path = Path(path) if path is not None else config_dir() / "env" / "legjump.yaml"
    data = load_yaml(path)
    source = str(path)
    for key, value in overrides.items():
        if dataclasses.is_dataclass(value):
            value = to_dict(value)
        if isinstance(value, dict) and isinstance(data.get(key), dict):
            data[key] = {**data[key], **value}
        else:
            data[key] = value
        source = f"{path} (with overrides {sorted(overrides)})"
    return from_dict(EnvConfig, data, source)
