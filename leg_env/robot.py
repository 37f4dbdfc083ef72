"""Robot parameters and the planar two-link kinematics every actor shares.

Frames and signs (docs/design.md): x forward, z up, the base never rotates. Joint angles are hinges
about -y, so a positive angle swings the distal link forward (+x):

* the thigh points along ``(sin q_hip, -cos q_hip)`` from the hip,
* the shank along ``(sin(q_hip + q_knee), -cos(q_hip + q_knee))`` from the knee,
* ``foot = hip + l_thigh·(sin q1, -cos q1) + l_shank·(sin q12, -cos q12)``.

``knee: backward`` (the knee behind the foot–hip line) is the branch ``q_knee > 0``.

The planner works with ``p`` = CoM (hip) relative to the foot, as in the paper, so
``p = -(foot - hip)`` and its Jacobian is ``J = ∂p/∂q = -∂foot/∂q``. The joint torques that make
the ground push on the robot with force ``F`` (massless leg, static balance of virtual work) are
``τ = Jᵀ F`` — the paper's (6). All functions take scalars or arrays (broadcasting);
:func:`foot_state_scalar` is the one formula, used with ``math`` by the per-tick controller.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from pathlib import Path
from typing import Literal

import numpy as np

from leg_env.config import from_dict, load_yaml, resolve_config_file

DEFAULT_ROBOT = "leg"


@dataclass(frozen=True)
class Links:
    """Link lengths (m), hip–knee and knee–foot-centre."""

    thigh: float
    shank: float

    def __post_init__(self) -> None:
        for name in ("thigh", "shank"):
            if getattr(self, name) <= 0:
                raise ValueError(f"links.{name} must be > 0 m, found {getattr(self, name)}")


@dataclass(frozen=True)
class TorqueLimit:
    """Peak joint torques (N m)."""

    hip: float
    knee: float

    def __post_init__(self) -> None:
        for name in ("hip", "knee"):
            if getattr(self, name) <= 0:
                raise ValueError(
                    f"torque_limit.{name} must be > 0 N m, found {getattr(self, name)}"
                )


@dataclass(frozen=True)
class Workspace:
    """The paper's workspace Ω: radii (m) of ‖p‖ (3c), the angle margin (deg) (3d), and the
    knee's clearance (m) above the surface, added to the thigh length in (3b)."""

    r_min: float
    r_max: float
    theta_offset_deg: float
    knee_clearance: float = 0.0

    def __post_init__(self) -> None:
        if not 0 < self.r_min < self.r_max:
            raise ValueError(
                f"workspace needs 0 < r_min < r_max, found r_min={self.r_min}, r_max={self.r_max}"
            )
        if self.knee_clearance < 0:
            raise ValueError(
                f"workspace.knee_clearance must be >= 0 m, found {self.knee_clearance}"
            )
        if not 0 <= self.theta_offset_deg < 90:
            raise ValueError(
                f"workspace.theta_offset_deg must be in [0, 90), found {self.theta_offset_deg}"
            )


@dataclass(frozen=True)
class LinkMasses:
    """Masses (kg) the simulation gives the links; the planner lumps everything at the base."""

    thigh: float = 0.03
    shank: float = 0.02
    foot: float = 0.005

    def __post_init__(self) -> None:
        for name in ("thigh", "shank", "foot"):
            if getattr(self, name) < 0:
                raise ValueError(f"link_masses.{name} must be >= 0 kg, found {getattr(self, name)}")

    @property
    def total(self) -> float:
        return self.thigh + self.shank + self.foot


@dataclass(frozen=True)
class LandingLimits:
    """What the rig tolerates at a landing: the env reports each exceedance in ``info`` and,
    with ``enforce_landing_limits``, fails the jump as ``hard_landing`` (docs/agents.md,
    "Landing limits").

    Attributes:
        touchdown_speed: most CoM speed ‖(vx, vz)‖ at a touchdown (m/s).
        peak_force: most normal ground force during any contact (N): a landing's impact, a
            stance's push or the settle.
    """

    touchdown_speed: float = 2.0
    peak_force: float = 80.0

    def __post_init__(self) -> None:
        if self.touchdown_speed <= 0 or self.peak_force <= 0:
            raise ValueError(
                f"landing_limits need touchdown_speed > 0 m/s and peak_force > 0 N, found "
                f"{self.touchdown_speed}, {self.peak_force}"
            )


@dataclass(frozen=True)
class JointLimits:
    """Joint ranges (deg) enforced by the simulation and the hardware backend."""

    hip: tuple[float, float] = (-150.0, 150.0)
    knee: tuple[float, float] = (3.0, 175.0)

    def __post_init__(self) -> None:
        for name in ("hip", "knee"):
            lo, hi = getattr(self, name)
            if not lo < hi:
                raise ValueError(f"joint_limits_deg.{name} needs lower < upper, found [{lo}, {hi}]")


@dataclass(frozen=True)
class RobotParams:
    """Everything about the leg that the env, the planner and the hardware share.

    Attributes:
        mass: total mass (kg), lumped at the base by the planner.
        links: link lengths (m).
        torque_limit: peak joint torques (N m).
        knee: inverse-kinematics branch, ``backward`` (``q_knee > 0``) or ``forward``.
        friction: Coulomb coefficient foot–ground.
        workspace: radii (m) and angle margin (deg) of Ω, the paper's (3c)–(3d).
        stance_time: fixed stance duration (s).
        boom_radius: boom arm length (m); the rig turns boom angles into base x, z with it.
        link_masses: simulated link masses (kg); their sum stays under 10 % of ``mass``.
        foot_radius: radius of the foot sphere (m).
        base_size: half-extents (m) of the base box (x, y, z).
        joint_limits_deg: joint ranges (deg).
        armature: reflected motor inertia per joint (kg m²).
        joint_damping: viscous joint damping (N m s/rad).
        landing_limits: the touchdown speed (m/s) and ground force (N) the rig tolerates.

    The fields after ``boom_radius`` have defaults so that a robot YAML with only docs/design.md's
    keys still loads; ``configs/robot/leg.yaml`` states every value and where it comes from.
    """

    mass: float
    links: Links
    torque_limit: TorqueLimit
    knee: Literal["backward", "forward"]
    friction: float
    workspace: Workspace
    stance_time: float
    boom_radius: float
    link_masses: LinkMasses = field(default_factory=LinkMasses)
    foot_radius: float = 0.012
    base_size: tuple[float, float, float] = (0.05, 0.04, 0.025)
    joint_limits_deg: JointLimits = field(default_factory=JointLimits)
    armature: float = 2e-4
    joint_damping: float = 0.01
    landing_limits: LandingLimits = field(default_factory=LandingLimits)

    def __post_init__(self) -> None:
        if self.mass <= 0:
            raise ValueError(f"mass must be > 0 kg, found {self.mass}")
        if self.knee not in ("backward", "forward"):
            raise ValueError(f"knee must be 'backward' or 'forward', found {self.knee!r}")
        if self.friction <= 0:
            raise ValueError(f"friction must be > 0, found {self.friction}")
        reach = self.links.thigh + self.links.shank
        if self.workspace.r_max >= reach:
            raise ValueError(
                f"workspace.r_max must be < thigh + shank = {reach} m (singular at full "
                f"extension), found {self.workspace.r_max}"
            )
        if self.workspace.r_min <= abs(self.links.thigh - self.links.shank):
            raise ValueError(
                f"workspace.r_min must be > |thigh - shank| = "
                f"{abs(self.links.thigh - self.links.shank)} m, found {self.workspace.r_min}"
            )
        if self.stance_time <= 0:
            raise ValueError(f"stance_time must be > 0 s, found {self.stance_time}")
        if self.boom_radius <= 0:
            raise ValueError(f"boom_radius must be > 0 m, found {self.boom_radius}")
        if self.link_masses.total >= 0.1 * self.mass:
            raise ValueError(
                f"link_masses sum to {self.link_masses.total} kg, not under 10 % of mass "
                f"{self.mass} kg (the point-mass model of the paper assumes it)"
            )
        if self.foot_radius <= 0:
            raise ValueError(f"foot_radius must be > 0 m, found {self.foot_radius}")
        if min(self.base_size) <= 0:
            raise ValueError(f"base_size entries must be > 0 m, found {self.base_size}")
        if self.armature < 0 or self.joint_damping < 0:
            raise ValueError(
                f"armature and joint_damping must be >= 0, found {self.armature}, "
                f"{self.joint_damping}"
            )

    @property
    def knee_sign(self) -> float:
        """+1 for the backward-knee branch (q_knee > 0), -1 for forward."""
        return 1.0 if self.knee == "backward" else -1.0

    @property
    def tau_max(self) -> np.ndarray:
        """Torque limits as an array [hip, knee] (N m)."""
        return np.array([self.torque_limit.hip, self.torque_limit.knee])

    @property
    def weight(self) -> float:
        """m·g (N)."""
        return self.mass * GRAVITY

    @property
    def com_masses(self) -> tuple[float, float, float, float]:
        """(thigh, shank, foot, total) masses (kg), the ``masses`` of :func:`com_offset_scalar`."""
        lm = self.link_masses
        return lm.thigh, lm.shank, lm.foot, self.mass


GRAVITY = 9.81
"""m/s²; one value for the point-mass planner, the env and the MuJoCo model."""


def load_robot(path: str | Path | None = None) -> RobotParams:
    """Load a robot YAML (default ``configs/robot/leg.yaml``; a bare name looks there)."""
    path = resolve_config_file(DEFAULT_ROBOT if path is None else path, "robot")
    return from_dict(RobotParams, load_yaml(path), str(path))


# --- kinematics ------------------------------------------------------------------------------


def foot_state_scalar(l1, l2, q1, q2, sin=math.sin, cos=math.cos):
    """Foot position and Jacobian in one pass: (x, z, j11, j12, j21, j22)."""
    q12 = q1 + q2
    s1, c1 = l1 * sin(q1), l1 * cos(q1)
    s12, c12 = l2 * sin(q12), l2 * cos(q12)
    return s1 + s12, -c1 - c12, c1 + c12, c12, s1 + s12, s12


def forward_kinematics(robot: RobotParams, q: np.ndarray) -> np.ndarray:
    """Foot position relative to the hip (m) for joint angles ``q[..., 2]`` (rad)."""
    q = np.asarray(q, dtype=float)
    x, z = foot_state_scalar(
        robot.links.thigh, robot.links.shank, q[..., 0], q[..., 1], np.sin, np.cos
    )[:2]
    return np.stack([x, z], axis=-1)


def knee_position(robot: RobotParams, q: np.ndarray) -> np.ndarray:
    """Knee position relative to the hip (m)."""
    q = np.asarray(q, dtype=float)
    return robot.links.thigh * np.stack([np.sin(q[..., 0]), -np.cos(q[..., 0])], axis=-1)


def ik_scalar(l1, l2, knee_sign, x, z, acos, atan2, sin, cos, clip):
    """Joint angles (q_hip, q_knee) (rad) putting the foot at (x, z) m relative to the hip, on
    the knee branch ``knee_sign``: the one formula, with the functions passed in (numpy's for
    :func:`inverse_kinematics`, CasADi's for the symbolic torque limit of
    :mod:`planners.nlp`). ``clip`` maps the knee's cosine into the domain of ``acos``."""
    c2 = clip((x * x + z * z - l1 * l1 - l2 * l2) / (2 * l1 * l2))
    q2 = knee_sign * acos(c2)
    q1 = atan2(x, -z) - atan2(l2 * sin(q2), l1 + l2 * cos(q2))
    return q1, q2


def inverse_kinematics(robot: RobotParams, foot: np.ndarray) -> np.ndarray:
    """Joint angles (rad) putting the foot at ``foot`` (relative to the hip, m), on the
    configured knee branch.

    Raises:
        ValueError: if a point is out of reach (distance not in [|l1 - l2|, l1 + l2]).
    """
    foot = np.asarray(foot, dtype=float)
    l1, l2 = robot.links.thigh, robot.links.shank
    x, z = foot[..., 0], foot[..., 1]
    r2 = x * x + z * z
    c2 = (r2 - l1 * l1 - l2 * l2) / (2 * l1 * l2)
    if np.any(np.abs(c2) > 1 + 1e-12):
        bad = np.asarray(foot).reshape(-1, 2)[np.abs(np.atleast_1d(c2)).ravel() > 1][0]
        raise ValueError(
            f"foot position {bad.tolist()} m out of reach: distance {np.hypot(*bad):.4f} m not "
            f"in [{abs(l1 - l2)}, {l1 + l2}]"
        )
    q1, q2 = ik_scalar(
        l1,
        l2,
        robot.knee_sign,
        x,
        z,
        np.arccos,
        np.arctan2,
        np.sin,
        np.cos,
        lambda v: np.clip(v, -1.0, 1.0),
    )
    return np.stack([q1, q2], axis=-1)


def foot_jacobian(robot: RobotParams, q: np.ndarray) -> np.ndarray:
    """∂foot/∂q, shape ``q.shape[:-1] + (2, 2)`` (rows x, z; columns hip, knee)."""
    q = np.asarray(q, dtype=float)
    j = foot_state_scalar(
        robot.links.thigh, robot.links.shank, q[..., 0], q[..., 1], np.sin, np.cos
    )[2:]
    return np.stack([np.stack(j[:2], -1), np.stack(j[2:], -1)], axis=-2)


def rolling_offset(robot: RobotParams, slope_rad: float) -> np.ndarray:
    """r·t (m): what the round foot's rolling adds to each column of ∂foot/∂q on a surface of
    that slope. The ground pushes at the contact point, one foot radius below the centre along
    the normal; as the shank turns, that point rolls along the tangent t."""
    return robot.foot_radius * np.array([math.cos(slope_rad), math.sin(slope_rad)])


def com_jacobian(robot: RobotParams, p: np.ndarray, slope_rad: float | None = None) -> np.ndarray:
    """The paper's J(p) = ∂p/∂q for p = CoM relative to the foot (m), via IK.

    With ``slope_rad`` (the stance surface) it is the Jacobian of the contact point that the
    round foot rolls on (:func:`rolling_offset`), so Jᵀ F are the torques the leg really needs.
    """
    q = inverse_kinematics(robot, -np.asarray(p, dtype=float))
    jf = foot_jacobian(robot, q)
    if slope_rad is not None:
        jf = jf + rolling_offset(robot, slope_rad)[:, None]
    return -jf


def joint_torques(
    robot: RobotParams, q: np.ndarray, grf: np.ndarray, slope_rad: float | None = None
) -> np.ndarray:
    """Joint torques (N m) that make the ground push on the robot with ``grf`` (N, world
    frame): τ = Jᵀ F with J = ∂p/∂q = -∂foot/∂q; with ``slope_rad`` including the rolling
    of the round foot on that surface (:func:`rolling_offset`)."""
    jf = foot_jacobian(robot, q)
    if slope_rad is not None:
        jf = jf + rolling_offset(robot, slope_rad)[:, None]
    return -np.einsum("...ji,...j->...i", jf, np.asarray(grf, dtype=float))


def com_offset(robot: RobotParams, q: np.ndarray) -> np.ndarray:
    """Whole-robot CoM minus the base origin (m) for joint angles ``q``.

    The planner's point mass is the whole robot; the base carries all but the link masses
    (:class:`LinkMasses`), so the CoM sits this far from the base: each link's mass at its
    midpoint, the foot's at the foot centre. With no external horizontal force in flight, the
    CoM — not the base — follows the ballistic path.
    """
    q = np.asarray(q, dtype=float)
    l1, l2 = robot.links.thigh, robot.links.shank
    x, z = com_offset_scalar(
        l1, l2, robot.com_masses, q[..., 0], q[..., 1], 0.0, 0.0, np.sin, np.cos
    )[:2]
    return np.stack([x, z], axis=-1)


def com_offset_scalar(l1, l2, masses, q1, q2, dq1, dq2, sin=math.sin, cos=math.cos):
    """:func:`com_offset` (m) and its rate (m/s) in one pass: (x, z, vx, vz), for joint
    velocities ``dq1``, ``dq2`` (rad/s); ``masses`` = (thigh, shank, foot, total) (kg)."""
    mt, ms, mf, m = masses
    fx, fz, j11, j12, j21, j22 = foot_state_scalar(l1, l2, q1, q2, sin, cos)
    s1, c1 = sin(q1), cos(q1)
    kx, kz = l1 * s1, l1 * -c1
    kvx, kvz = l1 * c1 * dq1, l1 * s1 * dq1
    fvx, fvz = j11 * dq1 + j12 * dq2, j21 * dq1 + j22 * dq2
    return (
        (mt * kx / 2 + ms * (kx + fx) / 2 + mf * fx) / m,
        (mt * kz / 2 + ms * (kz + fz) / 2 + mf * fz) / m,
        (mt * kvx / 2 + ms * (kvx + fvx) / 2 + mf * fvx) / m,
        (mt * kvz / 2 + ms * (kvz + fvz) / 2 + mf * fvz) / m,
    )


def com_state(
    robot: RobotParams, q: np.ndarray, base: np.ndarray, dq: np.ndarray, base_vel: np.ndarray
) -> tuple[np.ndarray, np.ndarray]:
    """Whole-robot CoM position (m) and velocity (m/s) from joint and base state."""
    h = 1e-6  # rad; central difference of com_offset along dq
    dq = np.asarray(dq, dtype=float)
    rate = (com_offset(robot, q + h * dq) - com_offset(robot, q - h * dq)) / (2 * h)
    return np.asarray(base) + com_offset(robot, q), np.asarray(base_vel) + rate


def torque_ratio(robot: RobotParams, tau: np.ndarray) -> np.ndarray:
    """max over joints of |τ_i| / τ_max,i — 1.0 means a joint is at its limit."""
    return np.max(np.abs(np.asarray(tau)) / robot.tau_max, axis=-1)


def stance_torque_ratio(
    robot: RobotParams, p: np.ndarray, grf: np.ndarray, slope_rad: float
) -> np.ndarray:
    """:func:`torque_ratio` of a stance with the CoM at ``p`` (m, relative to the foot) and
    the ground pushing ``grf`` (N, world frame) on a surface inclined by ``slope_rad``: IK for
    the joint angles, then Jᵀ F. Raises like :func:`inverse_kinematics` when out of reach."""
    q = inverse_kinematics(robot, -np.asarray(p, dtype=float))
    return torque_ratio(robot, joint_torques(robot, q, grf, slope_rad))


def knee_disc(robot: RobotParams, slope_rad: float) -> tuple[np.ndarray, float]:
    """Centre and radius (m) of the disc that (3b) keeps p out of: the knee would touch the
    surface at the centre, l_shank behind (backward knee) the foot; the radius adds the knee
    clearance, room for the leg to give at a touchdown."""
    tangent = np.array([math.cos(slope_rad), math.sin(slope_rad)])
    return _knee_centre_along(robot) * tangent, _knee_radius(robot)


def _knee_centre_along(robot: RobotParams) -> float:
    """m, where along the surface's tangent (from the foot) the knee would touch it."""
    return -robot.knee_sign * robot.links.shank


def _knee_radius(robot: RobotParams) -> float:
    """m, radius of the knee's disc of (3b): the thigh plus the knee clearance."""
    return robot.links.thigh + robot.workspace.knee_clearance


def workspace_rows(robot: RobotParams, px, pz, c, s, sqrt, atan2) -> list:
    """The six slacks of (3a)–(3d) (m, or rad·m for the angle rows) at p = (px, pz), the CoM
    relative to the foot on a surface of tangent (c, s) = (cos, sin of its slope): the one
    formula, with ``sqrt`` and ``atan2`` passed in (numpy's for :func:`workspace_margin`,
    CasADi's for :mod:`planners.nlp`, whose slope is a variable). Positive means inside Ω."""
    ws = robot.workspace
    along, normal = px * c + pz * s, px * -s + pz * c  # p in the surface's frame
    r = sqrt(px * px + pz * pz)
    k = _knee_centre_along(robot)
    knee_clear = sqrt((px - k * c) ** 2 + (pz - k * s) ** 2) - _knee_radius(robot)  # (3b)
    ang = atan2(normal, along)  # arg p measured from the surface
    off = math.radians(ws.theta_offset_deg)
    return [
        normal,  # (3a)
        knee_clear,  # (3b)
        r - ws.r_min,  # (3c) lower
        ws.r_max - r,  # (3c) upper
        r * (ang - off),  # (3d) lower, scaled to metres
        r * (math.pi - off - ang),  # (3d) upper
    ]


def workspace_margin(robot: RobotParams, p: np.ndarray, slope_rad: float) -> np.ndarray:
    """Smallest slack (m, or rad·m for the angle rows) of the paper's (3a)–(3d) at ``p``
    (:func:`workspace_rows`).

    ``p`` is the CoM relative to the foot on a surface inclined by ``slope_rad``. Positive means
    inside Ω. (3d) is used symmetrically, ``θ_ter + θ_off ≤ arg p ≤ θ_ter + π - θ_off``: the
    printed ``+π`` upper bound would be implied by (3a) and leave the backward lean unbounded.
    """
    p = np.asarray(p, dtype=float)
    c, s = math.cos(slope_rad), math.sin(slope_rad)
    rows = workspace_rows(robot, p[..., 0], p[..., 1], c, s, np.sqrt, np.arctan2)
    return np.min(np.stack(rows, axis=-1), axis=-1)


def in_workspace(robot: RobotParams, p: np.ndarray, slope_rad: float) -> np.ndarray:
    """True where ``p`` (CoM relative to the foot, m) lies in Ω for that slope."""
    return workspace_margin(robot, p, slope_rad) >= 0
