"""Settings of the rig, its emulator and the hardware backend (``configs/robot/rig.yaml``)."""

from __future__ import annotations

import dataclasses
import ipaddress
import math
import os
from dataclasses import dataclass
from pathlib import Path
from typing import Any, Literal

from leg_env.config import config_dir, from_dict, load_yaml, to_dict
from leg_env.hardware.boom import BoomGeometry
from leg_env.robot import RobotParams


def _range(name: str, lo_hi: tuple[float, float]) -> None:
    if not lo_hi[0] < lo_hi[1]:
        raise ValueError(f"{name} needs lower < upper, found {list(lo_hi)}")


@dataclass(frozen=True)
class BoomConfig:
    """The passive boom: a yaw and a pitch hinge at the pivot, the leg rigid at its end.

    ``pivot_height``: the pitch axis above z = 0; ``upright_height``: the base height at which
    the leg's plane is vertical, which sets the angle the leg is mounted at on the boom
    (:attr:`mount_angle`); ``mount_stiffness`` (N m/rad, None: perfectly rigid) and
    ``mount_damping``: the rigid mount's give about the tangent at the boom's end. Lengths m,
    masses kg, damping N m s/rad, friction N m, stops deg."""

    radius: float
    pivot_height: float
    upright_height: float
    tube_mass: float
    counterweight_mass: float
    counterweight_arm: float
    hub_mass: float
    yaw_damping: float
    pitch_damping: float
    yaw_friction: float
    pitch_friction: float
    yaw_stops_deg: tuple[float, float]
    pitch_stops_deg: tuple[float, float]
    mount: Literal["rigid", "roll"] = "rigid"
    roll_damping: float = 0.01
    mount_stiffness: float | None = None
    mount_damping: float = 0.0

    def __post_init__(self) -> None:
        if self.mount not in ("rigid", "roll"):
            raise ValueError(f"boom.mount must be 'rigid' or 'roll', found {self.mount!r}")
        k = self.mount_stiffness
        if k is not None and not (math.isfinite(k) and k > 0):
            raise ValueError(f"boom.mount_stiffness must be > 0 N m/rad or null, found {k}")
        if not self.radius > 0:
            raise ValueError(f"boom.radius must be > 0 m, found {self.radius}")
        for f in ("pivot_height", "upright_height"):
            if not math.isfinite(getattr(self, f)):
                raise ValueError(f"boom.{f} must be a finite height (m), found {getattr(self, f)}")
        if not abs(self.upright_height - self.pivot_height) < self.radius:
            raise ValueError(
                f"boom.upright_height {self.upright_height} m is out of the boom's reach: it must "
                f"lie within boom.radius {self.radius} m of boom.pivot_height {self.pivot_height} m"
            )
        for f in (
            "tube_mass",
            "counterweight_mass",
            "counterweight_arm",
            "hub_mass",
            "yaw_damping",
            "pitch_damping",
            "yaw_friction",
            "pitch_friction",
            "roll_damping",
            "mount_damping",
        ):
            if getattr(self, f) < 0:
                raise ValueError(f"boom.{f} must be >= 0, found {getattr(self, f)}")
        _range("boom.yaw_stops_deg", self.yaw_stops_deg)
        _range("boom.pitch_stops_deg", self.pitch_stops_deg)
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
class SensorConfig:
    """Encoders (counts per turn), noise std (rad/s, N m), contact threshold (N)."""

    joint_encoder_bits: int
    boom_encoder_bits: int
    velocity_noise: float
    boom_velocity_noise: float
    torque_noise: float
    contact_threshold: float

    def __post_init__(self) -> None:
        for f in ("joint_encoder_bits", "boom_encoder_bits"):
            if not 8 <= getattr(self, f) <= 32:
                raise ValueError(f"sensors.{f} must be in [8, 32], found {getattr(self, f)}")
        for f in ("velocity_noise", "boom_velocity_noise", "torque_noise", "contact_threshold"):
            if getattr(self, f) < 0:
                raise ValueError(f"sensors.{f} must be >= 0, found {getattr(self, f)}")


@dataclass(frozen=True)
class MotorConfig:
    """Drive bandwidth (Hz; 0 = ideal) and the DAMPING mode's gain (N m s/rad)."""

    bandwidth_hz: float
    damping_gain: float

    def __post_init__(self) -> None:
        if self.bandwidth_hz < 0 or self.damping_gain < 0:
            raise ValueError("motor.bandwidth_hz and motor.damping_gain must be >= 0")


@dataclass(frozen=True)
class FirmwareConfig:
    """The rig's own loop and rules (Hz, ms; ``datagrams_per_tick``: the most datagrams the
    rig takes from its socket in one control period, so that no sender can starve the loop)."""

    rate_hz: int
    watchdog_ms: float
    off_after_ms: float
    command_stale_ms: float
    session_timeout_ms: float
    datagrams_per_tick: int

    def __post_init__(self) -> None:
        if self.rate_hz < 1:
            raise ValueError(f"firmware.rate_hz must be >= 1, found {self.rate_hz}")
        if self.datagrams_per_tick < 1:
            raise ValueError(
                f"firmware.datagrams_per_tick must be >= 1, found {self.datagrams_per_tick}"
            )
        for f in ("watchdog_ms", "off_after_ms", "command_stale_ms", "session_timeout_ms"):
            if getattr(self, f) <= 0:
                raise ValueError(f"firmware.{f} must be > 0 ms, found {getattr(self, f)}")


@dataclass(frozen=True)
class LinkConfig:
    """The link, both ends (:class:`leg_env.hardware.rig_io.RigIO`, the emulator): ms, N m/rad,
    N m s/rad, s; ``seq_window`` (packets) and ``seq_window_per_s`` (packets/s) of
    :class:`leg_env.hardware.protocol.SeqFilter`; ``key_file``: the shared HMAC key (None: no
    tag; required off loopback, see :func:`link_key`)."""

    host: str
    port: int
    watchdog_ms: float
    lockstep_watchdog_ms: float
    handshake_timeout_ms: float
    handshake_tries: int
    ack_timeout_ms: float
    ack_tries: int
    torque_off_repeats: int
    idle_after_ms: float
    hold_kp: float
    hold_kd: float
    hold_max_s: float
    seq_window: int
    seq_window_per_s: float
    key_file: str | None = None

    def __post_init__(self) -> None:
        if not 0 <= self.port < 65536:
            raise ValueError(f"link.port must be in [0, 65535], found {self.port}")
        if self.seq_window < 1:
            raise ValueError(f"link.seq_window must be >= 1 packet, found {self.seq_window}")
        if not (math.isfinite(self.seq_window_per_s) and self.seq_window_per_s >= 0):
            raise ValueError(
                f"link.seq_window_per_s must be >= 0 packets/s, found {self.seq_window_per_s}"
            )
        for f in (
            "watchdog_ms",
            "lockstep_watchdog_ms",
            "handshake_timeout_ms",
            "ack_timeout_ms",
            "idle_after_ms",
        ):
            if getattr(self, f) <= 0:
                raise ValueError(f"link.{f} must be > 0 ms, found {getattr(self, f)}")
        for f in ("handshake_tries", "ack_tries", "torque_off_repeats"):
            if getattr(self, f) < 1:
                raise ValueError(f"link.{f} must be >= 1, found {getattr(self, f)}")


@dataclass(frozen=True)
class JointRange:
    """Hip and knee ranges (deg)."""

    hip: tuple[float, float]
    knee: tuple[float, float]

    def __post_init__(self) -> None:
        _range("hip", self.hip)
        _range("knee", self.knee)


@dataclass(frozen=True)
class SafetyConfig:
    """RigIO's limits (deg): soft joint limits bring DAMPING, hard ones OFF and an error;
    boom angles outside their range OFF and an error."""

    joint_soft_deg: JointRange
    joint_hard_deg: JointRange
    boom_yaw_deg: tuple[float, float]
    boom_pitch_deg: tuple[float, float]

    def __post_init__(self) -> None:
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
        _range("safety.boom_yaw_deg", self.boom_yaw_deg)
        _range("safety.boom_pitch_deg", self.boom_pitch_deg)


@dataclass(frozen=True)
class RigConfig:
    """Everything of ``configs/robot/rig.yaml``."""

    boom: BoomConfig
    sensors: SensorConfig
    motor: MotorConfig
    firmware: FirmwareConfig
    link: LinkConfig
    safety: SafetyConfig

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
    """Load ``configs/robot/rig.yaml`` (or ``path``) and apply overrides, nested as dicts
    (``safety={"joint_soft_deg": {...}}``)."""
    if isinstance(path, RigConfig):
        if not overrides:
            return path
        data, source = to_dict(path), "RigConfig"
    else:
        p = Path(path) if path is not None else config_dir() / "robot" / "rig.yaml"
        data, source = load_yaml(p), str(p)
    data = _merge(data, overrides)
    if overrides:
        source = f"{source} (with overrides {sorted(overrides)})"
    return from_dict(RigConfig, data, source)


def _merge(base: dict, over: dict) -> dict:
    out = dict(base)
    for k, v in over.items():
        if dataclasses.is_dataclass(v):
            v = to_dict(v)
        out[k] = _merge(out[k], v) if isinstance(v, dict) and isinstance(out.get(k), dict) else v
    return out


def deg_to_rad(lo_hi: tuple[float, float]) -> tuple[float, float]:
    return math.radians(lo_hi[0]), math.radians(lo_hi[1])
