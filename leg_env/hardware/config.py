"""Settings of the rig (``configs/rig/``): its own description, the driver's link and safety
settings, and the emulator's physics and noise, one file each (:data:`RIG_FILES`)."""

from __future__ import annotations

import dataclasses
import ipaddress
import math
import os
import typing
from dataclasses import dataclass
from pathlib import Path
from typing import Any, Literal

from leg_env.config import ConfigError, config_dir, from_dict, load_yaml, to_dict
from leg_env.hardware.boom import BoomGeometry
from leg_env.robot import RobotParams
from leg_env.settings import check_settings, setting


@dataclass(frozen=True)
class BoomConfig:
    """The passive boom as built: a yaw and a pitch hinge at the pivot, the leg at its end;
    what an operator of a real rig measures and writes in ``configs/rig/rig.yaml``. Its masses
    give the mass the boom adds along the arc (:attr:`added_mass`), which the driver lumps into
    the leg's (:attr:`leg_env.hardware.rig_io.RigIO.effective_mass`)."""

    radius: float = setting(
        "Pitch axis to the leg's base; must equal the robot's `boom_radius`.", unit="m", range="> 0"
    )
    pivot_height: float = setting(
        "Height of the pitch axis above z = 0, the planted foot's contact point on flat ground "
        '(docs/hardware.md, "The boom\'s cost").',
        unit="m",
    )
    upright_height: float = setting(
        "Base height at which the leg's plane is vertical: the leg is mounted on the boom at the "
        "pitch that puts the base there, asin((upright_height − pivot_height) / radius), so "
        "that it stands upright at the env's `stand_height`.",
        unit="m",
    )
    tube_mass: float = setting(
        "The tube from the pivot to the leg (a uniform rod).", unit="kg", range=">= 0"
    )
    counterweight_mass: float = setting(
        "The counterweight behind the pivot.", unit="kg", range=">= 0"
    )
    counterweight_arm: float = setting(
        "The counterweight's distance from the yaw axis.", unit="m", range=">= 0"
    )
    hub_mass: float = setting(
        "Yaw hub and bearings (a 3 cm sphere on the axis).", unit="kg", range=">= 0"
    )
    yaw_stops_deg: tuple[float, float] = setting(
        "Mechanical stops of the yaw.", unit="deg", ordered=True
    )
    pitch_stops_deg: tuple[float, float] = setting(
        "Mechanical stops of the pitch; the mount angle lies between them.",
        unit="deg",
        ordered=True,
    )
    mount: Literal["rigid", "roll"] = setting(
        "How the leg sits on the boom's end: `rigid` (the paper's: its plane tilts with the "
        "pitch, so a planted foot slides radially as the leg extends) or `roll` (a passive "
        "hinge about the tangent keeps the plane vertical; no encoder).",
        choices=("rigid", "roll"),
        default="rigid",
    )

    def __post_init__(self) -> None:
        check_settings(self, "boom.")
        if not abs(self.upright_height - self.pivot_height) < self.radius:
            raise ValueError(
                f"boom.upright_height {self.upright_height} m is out of the boom's reach: it must "
                f"lie within boom.radius {self.radius} m of boom.pivot_height {self.pivot_height} m"
            )
        lo, hi = self.pitch_stops_deg
        if not lo < math.degrees(self.mount_angle) < hi:
            raise ValueError(
                f"boom.upright_height {self.upright_height} m puts the boom at "
                f"{math.degrees(self.mount_angle):.1f} deg, outside boom.pitch_stops_deg "
                f"[{lo}, {hi}]"
            )

    @property
    def mount_angle(self) -> float:
        """rad, the boom pitch at which the base is at ``upright_height``: the leg is mounted
        at this angle on the boom, so its plane is vertical there."""
        return math.asin((self.upright_height - self.pivot_height) / self.radius)

    @property
    def geometry(self) -> BoomGeometry:
        return BoomGeometry(self.radius, self.pivot_height, self.mount_angle)

    @property
    def yaw_inertia(self) -> float:
        """kg m² about the yaw axis (tube as a rod from the pivot, point counterweight)."""
        return (
            self.tube_mass * self.radius**2 / 3
            + self.counterweight_mass * self.counterweight_arm**2
        )

    @property
    def added_mass(self) -> float:
        """kg the boom adds to the leg's inertia along the arc: I_yaw / R²."""
        return self.yaw_inertia / self.radius**2


@dataclass(frozen=True)
class BoomPhysics:
    """What the emulator's MuJoCo boom adds to the rig's description: the bearings' friction
    and damping and the mount's give (``configs/rig/emulator.yaml``)."""

    yaw_damping: float = setting("Yaw bearing's viscous friction.", unit="N m s/rad", range=">= 0")
    pitch_damping: float = setting(
        "Pitch bearing's viscous friction.", unit="N m s/rad", range=">= 0"
    )
    yaw_friction: float = setting(
        "Yaw bearing's Coulomb friction (MuJoCo's frictionloss).", unit="N m", range=">= 0"
    )
    pitch_friction: float = setting("Pitch bearing's Coulomb friction.", unit="N m", range=">= 0")
    roll_damping: float = setting(
        "Damping of the roll mount's hinge.", unit="N m s/rad", range=">= 0", default=0.01
    )
    mount_stiffness: float | None = setting(
        "The rigid mount's give about the tangent at the boom's end: the tube's bending, EI/R "
        '(docs/hardware.md, "The rigid mount\'s give"); rigid mount only. null: perfectly '
        "rigid, a planted foot with no elastic give across the leg's plane.",
        unit="N m/rad",
        range="> 0",
        default=None,
    )
    mount_damping: float = setting(
        "Damping of that give.", unit="N m s/rad", range=">= 0", default=0.0
    )

    def __post_init__(self) -> None:
        check_settings(self, "boom_physics.")


@dataclass(frozen=True)
class SensorConfig:
    """The emulator's sensors: encoder resolution, noise and the contact switch."""

    joint_encoder_bits: int = setting(
        "Counts per turn of the hip and knee encoders, as a power of 2.",
        unit="bits",
        range="[8, 32]",
    )
    boom_encoder_bits: int = setting(
        "Counts per turn of the boom encoders, as a power of 2.", unit="bits", range="[8, 32]"
    )
    velocity_noise: float = setting(
        "Standard deviation of the joint velocity estimates.", unit="rad/s", range=">= 0"
    )
    boom_velocity_noise: float = setting(
        "Standard deviation of the boom velocity estimates.", unit="rad/s", range=">= 0"
    )
    torque_noise: float = setting(
        "Standard deviation of the measured joint torques (motor current × k_t).",
        unit="N m",
        range=">= 0",
    )
    contact_threshold: float = setting(
        "Foot force that closes the contact switch.", unit="N", range=">= 0"
    )

    def __post_init__(self) -> None:
        check_settings(self, "sensors.")


@dataclass(frozen=True)
class MotorConfig:
    """The emulator's drives."""

    bandwidth_hz: float = setting(
        "First-order torque response of the drives; 0: ideal.", unit="Hz", range=">= 0"
    )

    def __post_init__(self) -> None:
        check_settings(self, "motor.")


@dataclass(frozen=True)
class FirmwareConfig:
    """The rig's own loop and rules, which its firmware enforces whatever the controller does
    (the emulator's are these)."""

    rate_hz: int = setting(
        "Sensor packets per second: the control loop; the driver refuses a rig that runs at "
        "another rate.",
        unit="Hz",
        range=">= 1",
    )
    watchdog_ms: float = setting(
        "No valid command this long: the drives go to DAMPING.", unit="ms", range="> 0"
    )
    off_after_ms: float = setting(
        "DAMPING this long without a valid command: OFF.", unit="ms", range="> 0"
    )
    command_stale_ms: float = setting(
        "A command answering a reading older than this is dropped.", unit="ms", range="> 0"
    )
    session_timeout_ms: float = setting(
        "No packet from the controller this long: the session ends.", unit="ms", range="> 0"
    )
    datagrams_per_tick: int = setting(
        "The most datagrams the rig takes from its socket in one control period; the rest wait "
        "in the socket, so that no sender can starve the loop or delay the watchdog "
        "(docs/hardware.md).",
        range=">= 1",
    )
    damping_gain: float = setting(
        "Gain of the DAMPING mode, τ = −k q̇.", unit="N m s/rad", range=">= 0"
    )

    def __post_init__(self) -> None:
        check_settings(self, "firmware.")


@dataclass(frozen=True)
class LinkConfig:
    """The driver's link (:class:`leg_env.hardware.rig_io.RigIO`; the emulator binds its
    address): timeouts, tries, the hold, the sequence window of
    :class:`leg_env.hardware.protocol.SeqFilter` and the shared key (:func:`link_key`)."""

    host: str = setting("The rig's address when none is given.")
    port: int = setting("The rig's UDP port.", range="[0, 65535]")
    watchdog_ms: float = setting(
        "No valid reading this long: the episode ends as `link_lost`.", unit="ms", range="> 0"
    )
    lockstep_watchdog_ms: float = setting(
        "The same against a lockstep emulator (a test's busy process).", unit="ms", range="> 0"
    )
    handshake_timeout_ms: float = setting("Wait per HELLO try.", unit="ms", range="> 0")
    handshake_tries: int = setting(
        "HELLO tries before the rig counts as unreachable.", range=">= 1"
    )
    ack_timeout_ms: float = setting(
        "Wait per TERRAIN or PLACE try (the emulator rebuilds its model).", unit="ms", range="> 0"
    )
    ack_tries: int = setting("TERRAIN or PLACE tries.", range=">= 1")
    torque_off_repeats: int = setting(
        "OFF commands sent on a stop, `close()` and exit (UDP may drop one).", range=">= 1"
    )
    idle_after_ms: float = setting(
        "On a real-time rig: the controller silent this long, the driver holds the pose.",
        unit="ms",
        range="> 0",
    )
    hold_kp: float = setting("The hold's joint stiffness (plus the last torque).", unit="N m/rad")
    hold_kd: float = setting("The hold's joint damping.", unit="N m s/rad")
    hold_max_s: float = setting("After holding this long: DAMPING.", unit="s")
    seq_window: int = setting(
        "How far a sequence number may lie ahead of the newest accepted (beyond: dropped as "
        "ahead, the newest kept): a forged packet at the window's edge holds back at most "
        "seq_window − 1 genuine ones, fewer than the commands of `firmware.watchdog_ms`.",
        unit="packets",
        range=">= 1",
    )
    seq_window_per_s: float = setting(
        "Rate at which the window widens while nothing is accepted, so that a sender that lost "
        "a burst is taken again: above the rate a sender numbers (a reading or a command a "
        "tick, and a few replies).",
        unit="packets/s",
        range=">= 0",
    )
    key_file: str | None = setting(
        'File with the shared HMAC-SHA256 key (at least 16 bytes, e.g. `python -c "import '
        'secrets; print(secrets.token_hex(32))"`, mode 600); null: no tag, loopback only '
        '(docs/hardware.md, "Threat model").',
        default=None,
    )

    def __post_init__(self) -> None:
        check_settings(self, "link.")


@dataclass(frozen=True)
class JointRange:
    """Hip and knee ranges (deg)."""

    hip: tuple[float, float] = setting("The hip's range.", unit="deg", ordered=True)
    knee: tuple[float, float] = setting("The knee's range.", unit="deg", ordered=True)

    def __post_init__(self) -> None:
        check_settings(self)


@dataclass(frozen=True)
class SafetyConfig:
    """The driver's limits (:func:`leg_env.hardware.safety.sanitise_command`): soft joint
    limits bring DAMPING, hard ones OFF and an error; boom angles outside their range OFF and
    an error."""

    joint_soft_deg: JointRange = setting("Beyond: DAMPING.")
    joint_hard_deg: JointRange = setting(
        "Beyond: OFF and `joint_limit`; inside the robot's `joint_limits_deg`."
    )
    boom_yaw_deg: tuple[float, float] = setting(
        "Beyond: OFF and `boom_limit` (inside the stops).", unit="deg", ordered=True
    )
    boom_pitch_deg: tuple[float, float] = setting(
        "Beyond: OFF and `boom_limit` (inside the stops).", unit="deg", ordered=True
    )

    def __post_init__(self) -> None:
        check_settings(self, "safety.")
        for j in ("hip", "knee"):
            (slo, shi), (hlo, hhi) = (
                getattr(self.joint_soft_deg, j),
                getattr(self.joint_hard_deg, j),
            )
            if not hlo < slo < shi < hhi:
                raise ValueError(
                    f"safety: the {j}'s soft range [{slo}, {shi}] must lie inside its hard "
                    f"range [{hlo}, {hhi}]"
                )


RIG_FILES = {
    "rig": ("boom", "firmware"),
    "driver": ("link", "safety"),
    "emulator": ("boom_physics", "sensors", "motor"),
}
"""The three files of ``configs/rig/`` and the sections of :class:`RigConfig` each holds: the
rig's own description (what an operator of a real rig fills in), the driver's link and safety
settings, and the emulator's physics and noise."""


@dataclass(frozen=True)
class RigConfig:
    """The rig (``configs/rig/``, one section per key; :data:`RIG_FILES` says which file holds
    which; each key in docs/settings.md)."""

    boom: BoomConfig = setting("The boom as built.")
    firmware: FirmwareConfig = setting("The rig's firmware.")
    link: LinkConfig = setting("The driver's link.")
    safety: SafetyConfig = setting("The driver's limits.")
    boom_physics: BoomPhysics = setting("The emulated boom's friction, damping and give.")
    sensors: SensorConfig = setting("The emulated sensors.")
    motor: MotorConfig = setting("The emulated drives.")

    def check_robot(self, robot: RobotParams) -> None:
        """Raise unless the rig and the robot agree (boom radius, joint limits)."""
        if abs(self.boom.radius - robot.boom_radius) > 1e-9:
            raise ValueError(
                f"rig boom.radius {self.boom.radius} m differs from the robot's boom_radius "
                f"{robot.boom_radius} m"
            )
        for j in ("hip", "knee"):
            lo, hi = getattr(robot.joint_limits_deg, j)
            hlo, hhi = getattr(self.safety.joint_hard_deg, j)
            if not lo <= hlo < hhi <= hi:
                raise ValueError(
                    f"rig safety.joint_hard_deg.{j} [{hlo}, {hhi}] must lie inside the robot's "
                    f"joint_limits_deg.{j} [{lo}, {hi}]"
                )

    @property
    def dt(self) -> float:
        return 1.0 / self.firmware.rate_hz


KEY_MIN_BYTES = 16
"""The shortest shared key accepted (128 bits; ``secrets.token_hex(32)`` makes 64 bytes)."""


def is_loopback(host: str) -> bool:
    """``host`` is ``localhost`` or a loopback IP address (no name is resolved)."""
    if host == "localhost":
        return True
    try:
        return ipaddress.ip_address(host).is_loopback
    except ValueError:
        return False


def link_key(cfg: LinkConfig, host: str) -> bytes | None:
    """The shared key of ``link.key_file`` (its bytes, surrounding whitespace stripped), or None
    without one.

    Raises:
        ValueError: ``host`` (the address bound or connected to) is not loopback and there is no
            key, or the key is shorter than :data:`KEY_MIN_BYTES`.
        FileNotFoundError: the key file is missing.
    """
    if cfg.key_file is None:
        if not is_loopback(host):
            raise ValueError(
                f"address {host!r} is not loopback and link.key_file is not set: a rig off "
                "loopback needs a shared key (docs/hardware.md, 'Threat model')"
            )
        return None
    path = Path(cfg.key_file).expanduser()
    if not path.is_file():
        raise FileNotFoundError(f"link.key_file {str(path)!r}: no such file")
    key = path.read_bytes().strip()
    if len(key) < KEY_MIN_BYTES:
        raise ValueError(
            f"link.key_file {str(path)!r}: the key must be at least {KEY_MIN_BYTES} bytes, found "
            f"{len(key)}"
        )
    return key


def load_rig_config(
    path: str | os.PathLike | RigConfig | None = None, **overrides: Any
) -> RigConfig:
    """Load the rig's three files from directory ``path`` (default ``configs/rig/``; see
    :data:`RIG_FILES`) and apply overrides by section, nested as dicts
    (``safety={"joint_soft_deg": {...}}``).

    Raises:
        ConfigError: naming the file (and the overrides) of a missing or unknown key or a bad
            value, or an override of no section.
    """
    unknown = sorted(set(overrides) - set(RigConfig.__dataclass_fields__))
    if unknown:
        raise ConfigError(
            f"rig override(s) {unknown}: unknown; valid keys are "
            f"{sorted(RigConfig.__dataclass_fields__)}"
        )
    if isinstance(path, RigConfig) and not overrides:
        return path
    folder = config_dir() / "rig" if path is None else path
    hints = typing.get_type_hints(RigConfig)
    sections = {}
    for stem, names in RIG_FILES.items():
        if isinstance(folder, RigConfig):
            data, source = {n: to_dict(getattr(folder, n)) for n in names}, "RigConfig"
        else:
            p = Path(folder) / f"{stem}.yaml"
            data, source = load_yaml(p), str(p)
        mine = {k: v for k, v in overrides.items() if k in names}
        data = _merge(data, mine)
        if mine:
            source = f"{source} (with overrides {sorted(mine)})"
        extra = sorted(set(data) - set(names))
        if extra:
            raise ConfigError(f"{source}: unknown key(s) {extra}; valid keys are {sorted(names)}")
        for name in names:
            if name not in data:
                raise ConfigError(f"{source}: missing key {name!r}")
            sections[name] = from_dict(hints[name], data[name], f"{source}.{name}")
    return RigConfig(**sections)


def _merge(base: dict, over: dict) -> dict:
    out = dict(base)
    for k, v in over.items():
        if dataclasses.is_dataclass(v):
            v = to_dict(v)
        out[k] = _merge(out[k], v) if isinstance(v, dict) and isinstance(out.get(k), dict) else v
    return out


def deg_to_rad(lo_hi: tuple[float, float]) -> tuple[float, float]:
    return math.radians(lo_hi[0]), math.radians(lo_hi[1])
