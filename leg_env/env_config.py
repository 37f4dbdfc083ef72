"""Settings of the env and its jump controller (``configs/env/legjump.yaml``)."""

from __future__ import annotations

import dataclasses
from dataclasses import dataclass
from pathlib import Path
from typing import Any

from leg_env.config import config_dir, from_dict, load_yaml, to_dict
from leg_env.domain_randomization import DomainRandomization
from leg_env.settings import check_settings, setting


@dataclass(frozen=True)
class ControllerConfig:
    """Gains and failure bounds of :mod:`leg_env.control` (``controller:`` in
    ``configs/env/legjump.yaml``; each key in docs/settings.md)."""

    swing_kp: float = setting(
        "Flight PD gain on the foot position relative to the base.", unit="N/m", range="> 0"
    )
    swing_kd: float = setting(
        "Its damping; with the foot's ~0.03 kg effective mass, slightly over-damped.",
        unit="N s/m",
        range="> 0",
    )
    swing_tuck_depth: float = setting(
        "Foot below the hip while tucked (the leg folded).", unit="m", range="> 0"
    )
    swing_lift: float = setting(
        "Via point above the straight swing when there is no edge to clear.",
        unit="m",
        range="> 0",
    )
    swing_retract: float = setting(
        "Share of the predicted flight time by which the foot has retracted to the tuck.",
        range="> 0",
    )
    swing_extend: float = setting(
        "Share of the predicted flight time the extension to the foot target takes, ending at "
        "`swing_end`.",
        range="> 0",
    )
    swing_end: float = setting(
        "Share of the predicted flight time at which the foot is at its target, before "
        "touchdown; swing_retract < swing_end − swing_extend < swing_end <= 1.",
        range="> 0",
    )
    touchdown_retraction: bool = setting(
        "Whether the swing sweeps the leg back about the hip (leg length held) at the predicted "
        "touchdown just enough that the foot's velocity relative to the ground then lies "
        "inside the friction cone (`stand_friction` of the robot's μ): a foot meeting the "
        "ground at a glancing angle, as at a landing near the flight's apex, otherwise slides "
        "at the impact, whose normal impulse is small."
    )
    min_extend_time: float = setting(
        "Shortest extension (when the leg stays tucked over a step).", unit="s", range="> 0"
    )
    landing_reach: float = setting(
        "How far under a surface the held foot's path may peak and still land there, at its "
        "apex (a jump planned to land at its apex, flown low).",
        unit="m",
        range="> 0",
    )
    corner_skim: float = setting(
        "The held foot's path coming down this close to a corner where the ground turns down "
        "skims over it and lands beyond (planned footholds keep `edge_margin` from segment "
        "ends).",
        unit="m",
        range="> 0",
    )
    stand_kp_x: float = setting(
        "Standing and settle PD of the CoM over the foot, horizontal: soft, so that a landing "
        "at ~1 m/s is braked, not thrown over the foot.",
        unit="N/m",
        range="> 0",
    )
    stand_kd_x: float = setting("Its horizontal damping.", unit="N s/m", range="> 0")
    stand_kp_z: float = setting(
        "Standing PD, vertical: stiff enough to catch the landing.", unit="N/m", range="> 0"
    )
    stand_kd_z: float = setting(
        "Its vertical damping, about critical for the leg's mass.", unit="N s/m", range="> 0"
    )
    stand_friction: float = setting(
        "Share of the friction coefficient the settle GRF and the stance feedback may use.",
        range="> 0",
    )
    stance_kp: float = setting(
        "Stance feedback on the CoM's position error from the trajectory the action's GRF "
        "implies from the touchdown state; `stance_kp` and `stance_kd` both 0: the paper's "
        "feedforward stance.",
        unit="N/m",
        range=">= 0",
    )
    stance_kd: float = setting("Its damping on the velocity error.", unit="N s/m", range=">= 0")
    stance_max_correction: float = setting(
        "Bound on each axis of the stance feedback force.", unit="N", range="> 0"
    )
    stance_inverse_dynamics: bool = setting(
        "Add to τ = Jᵀ F the torques the leg's links and rotors take as the CoM follows F "
        "(`leg_env.leg_dynamics`), so that the ground pushes with the commanded GRF; false: "
        "the massless-leg torques of the paper.",
    )
    min_flight_time: float = setting(
        "Time without contact before a new contact counts as a touchdown.",
        unit="s",
        range="> 0",
    )
    max_flight_time: float = setting(
        "Time without touchdown before the jump fails as `no_touchdown`.",
        unit="s",
        range="> 0",
    )
    slip_limit: float = setting(
        "Distance the foot may slide during a stance before the jump fails as `slip`.",
        unit="m",
        range="> 0",
    )
    wall_tolerance: float = setting(
        "Depth the foot centre may sit below the surface at touchdown (the contact's depth) "
        "before the touchdown counts as hitting a wall.",
        unit="m",
        range="> 0",
    )
    overextension: float = setting(
        "Leg length over thigh + shank beyond which the leg is `overextended`.", range="> 0"
    )
    fall_height: float = setting(
        "The settle fails if the CoM gets this close to the ground.", unit="m", range="> 0"
    )

    def __post_init__(self) -> None:
        check_settings(self, "controller.")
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

    progress: float = setting("Reward per m the foothold moves towards the goal region.")
    success: float = setting("Reward once, when the robot has settled on the goal.")
    failure: float = setting("Reward once, on any failure.")
    torque_saturation: float = setting(
        "Reward per jump times the share of its ticks with a clamped torque."
    )

    def __post_init__(self) -> None:
        check_settings(self, "reward.")


OFFSCREEN_PX = (1920, 1080)
"""px, width and height of the MuJoCo model's offscreen buffer (:func:`leg_env.sim.new_spec`),
which ``render()`` draws into."""


@dataclass(frozen=True)
class EnvConfig:
    """Everything tunable of :class:`leg_env.env.LegJumpEnv` besides robot and terrain
    (``configs/env/legjump.yaml``; each key in docs/settings.md). Every key can be overridden by
    a keyword argument of the env (``gym.make("LegJump-v3", settle_time=1.0)``)."""

    timestep: float = setting(
        "Physics and control tick (1 kHz: the rig's loop rate).", unit="s", range="(0, 0.01]"
    )
    max_jumps: int | None = setting(
        "Jumps per episode before truncation; null: from the course, at least `min_jumps` and "
        "`jumps_per_metre` per m from the start to the goal's far end (rounded up), so that a "
        "long course gets the budget it needs.",
        range=">= 1",
    )
    min_jumps: int = setting("The least jump budget of a course (`max_jumps` null).", range=">= 1")
    jumps_per_metre: float = setting(
        "Jump budget per m of course (`max_jumps` null).", unit="jumps/m", range=">= 0"
    )
    settle_time: float = setting(
        "Time the robot must stay up on the goal after the last touchdown; at most "
        "`max_settle_time`.",
        unit="s",
    )
    reset_settle_time: float = setting(
        "Time of standing control after a reset, before the first jump; at most `max_settle_time`.",
        unit="s",
    )
    max_settle_time: float = setting(
        "Bound of the two settle times: a reset or a step simulates them tick by tick (1e9 s "
        "would run for days).",
        unit="s",
    )
    stand_height: float = setting(
        "CoM above the foot when standing (the start and settle pose).", unit="m", range="> 0"
    )
    difficulty: float = setting(
        "Difficulty of the random terrains (`generate_terrain`).", range="[0, 1]"
    )
    n_obs_segments: int = setting(
        "Terrain segments in the observation, from the current one on.", range=">= 1"
    )
    render_width: int = setting(
        "Width of `render()`'s frames; within the model's offscreen buffer.",
        unit="px",
        range=">= 16",
    )
    render_height: int = setting(
        "Height of `render()`'s frames; within the model's offscreen buffer.",
        unit="px",
        range=">= 16",
    )
    controller: ControllerConfig = setting("The jump controller (`leg_env.control`).")
    reward: RewardWeights = setting("The reward's terms, each a weight.")
    enforce_landing_limits: bool = setting(
        "A landing past the robot's `landing_limits` fails the jump (`hard_landing`); false "
        'reports it in `info["landing_violations"]` only (docs/agents.md, "Landing limits").',
        default=False,
    )
    domain_randomization: DomainRandomization | None = setting(
        "Per-episode scales of the simulated robot and sensing errors, for training "
        '(`leg_env.domain_randomization`; docs/agents.md, "Domain randomization and the wide '
        'distribution"); null: the nominal robot, exact observations.',
        default=None,
    )

    def __post_init__(self) -> None:
        check_settings(self)
        for name in ("settle_time", "reset_settle_time"):
            value = getattr(self, name)
            if not 0 <= value <= self.max_settle_time:
                raise ValueError(
                    f"{name} must be in [0, max_settle_time = {self.max_settle_time}] s, "
                    f"found {value}"
                )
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
