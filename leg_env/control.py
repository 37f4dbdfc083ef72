"""The jump controller: stance GRF (feedforward and feedback), swing PD, touchdown, failures.

It talks only to an :class:`leg_env.backend.IOBackend`, so the simulator and the rig run the
same code. Per tick it uses scalar ``math`` and preallocated lists: no numpy, no objects beyond
the backend's ``Sensors`` tuple.

Phases of one jump (docs/design.md "One env step is one jump"):

* **stance** for ``robot.stance_time``: τ = Jᵀ(q)·F(t) (:mod:`leg_env.torques`) with F(t)
  the action's Bézier GRF sampled at each tick's midpoint, plus the torques the leg's own
  inertia takes (:mod:`leg_env.leg_dynamics`, ``stance_inverse_dynamics``), clamped to the
  limits (the count of clamped ticks is reported); with stance gains, plus bounded PD on the
  whole-robot CoM's error from the trajectory that GRF implies from the touchdown reading
  (:meth:`JumpController.stance_reference`) — the paper's stance is feedforward, and a
  landing's transient, the soft contact and a robot unlike its model make the real CoM drift
  from that point-mass trajectory;
* **flight**: PD on the foot position relative to the base along a swing path that lifts the
  foot and ends at ``foot_target`` (:mod:`leg_env.swing`);
* **touchdown**: the first contact after ``min_flight_time`` without one.

Failures are one enum, :class:`Failure`; ``None`` means the jump went as commanded.
"""

from __future__ import annotations

import enum
import math
from dataclasses import dataclass

import numpy as np

from leg_env import bezier
from leg_env.action import JumpAction
from leg_env.backend import IOBackend, Sensors, lumped_mass
from leg_env.env_config import ControllerConfig
from leg_env.ground import Ground
from leg_env.leg_dynamics import inertial_torques, leg_inertia
from leg_env.robot import GRAVITY, RobotParams, com_offset_scalar, foot_state_scalar, rolling_offset
from leg_env.swing import plan_swing, swing_target
from leg_env.terrain import Terrain
from leg_env.torques import clamp_torques, feedback_share, scale_torques, stance_torques

MIN_STANCE_TICKS = 10
"""Fewest control ticks a stance may last: fewer cannot follow a 5th-order GRF profile."""


class Failure(enum.Enum):
    """Why a jump (or the settle on the goal) failed; the value is ``info["failure"]``."""

    BASE_CONTACT = "base_contact"
    KNEE_CONTACT = "knee_contact"
    FELL_IN_GAP = "fell_in_gap"
    HIT_WALL = "hit_wall"
    OFF_TERRAIN = "off_terrain"
    NO_TOUCHDOWN = "no_touchdown"
    OVEREXTENDED = "overextended"
    SLIP = "slip"
    FELL = "fell"
    # past the robot's landing_limits, with the env's enforce_landing_limits:
    HARD_LANDING = "hard_landing"
    # raised by a backend (leg_env.backend.BackendStop), the robot already stopped:
    LINK_LOST = "link_lost"
    RIG_FAULT = "rig_fault"
    JOINT_LIMIT = "joint_limit"
    BOOM_LIMIT = "boom_limit"


class Phase(enum.IntEnum):
    """Phase code stored per tick in a :class:`Trajectory`."""

    STANCE = 0
    FLIGHT = 1
    STAND = 2


@dataclass(frozen=True)
class Trajectory:
    """Per-tick record of a jump (arrays of equal length; SI units, world frame).

    ``tau`` is the applied torque, ``grf`` the force of the ground on the foot measured by the
    backend (NaN where the backend cannot measure it), ``grf_cmd`` the commanded stance GRF.
    """

    t: np.ndarray
    base: np.ndarray  # (n, 2) x, z
    base_vel: np.ndarray  # (n, 2)
    q: np.ndarray  # (n, 2)
    tau: np.ndarray  # (n, 2)
    grf: np.ndarray  # (n, 2)
    grf_cmd: np.ndarray  # (n, 2)
    phase: np.ndarray  # (n,) Phase codes

    @staticmethod
    def concatenate(parts: list[Trajectory]) -> Trajectory:
        return Trajectory(
            *(np.concatenate([getattr(p, f) for p in parts]) for f in Trajectory.__annotations__)
        )


@dataclass(frozen=True, kw_only=True)
class JumpResult:
    """Outcome of one jump.

    Attributes:
        failure: None, or why the jump failed.
        sensors: the reading at touchdown (or at the failure).
        foothold: foot centre (x, z), world (m), at touchdown (or at the failure).
        takeoff: the reading when the foot left the ground (None if it never did).
        flight_time: s from take-off to touchdown (0 if no take-off).
        max_torque_ratio: max over stance ticks of max_i |τ_cmd,i| / τ_max,i (before clamping).
        clamped_fraction: fraction of stance ticks in which a torque was clamped.
        trajectory: the per-tick record, if asked for.
        peak_force: the largest normal ground force (N) the backend's ``ground_force`` read
            during the stance (which begins at the previous touchdown, so it holds that
            landing's impact); None on a backend without one (the rig has a contact switch).
    """

    failure: Failure | None
    sensors: Sensors
    foothold: tuple[float, float]
    takeoff: Sensors | None
    flight_time: float
    max_torque_ratio: float
    clamped_fraction: float
    trajectory: Trajectory | None
    peak_force: float | None = None


class _Peak:
    """The largest normal ground force (N) read so far from the backend's ``ground_force``
    (None on a backend that does not measure it): one call per contact tick, no allocation."""

    __slots__ = ("_read", "value")

    def __init__(self, io: IOBackend) -> None:
        self._read = io.ground_force
        self.value = self._read()

    def update(self) -> None:
        if self.value is not None:
            f = self._read()
            if f > self.value:
                self.value = f


class _Recorder:
    """Collects per-tick rows; only used when a trajectory is requested."""

    def __init__(self, io: IOBackend) -> None:
        self.rows: list[tuple[float, ...]] = []
        self._io = io

    def add(self, s: Sensors, tau: tuple[float, float], cmd: tuple[float, float], phase: Phase):
        force = self._io.contact_force()
        fx, fz = force if force is not None else (math.nan, math.nan)
        self.rows.append(
            (s.time, s.x, s.z, s.vx, s.vz, s.q_hip, s.q_knee, *tau, fx, fz, *cmd, float(phase))
        )

    def trajectory(self) -> Trajectory:
        a = np.array(self.rows, dtype=float).reshape(-1, 14)
        return Trajectory(
            a[:, 0],
            a[:, 1:3],
            a[:, 3:5],
            a[:, 5:7],
            a[:, 7:9],
            a[:, 9:11],
            a[:, 11:13],
            a[:, 13].astype(int),
        )


class JumpController:
    """Runs jumps and stands on an IO backend, with failure checks against the terrain.

    Args:
        robot: geometry, mass, torque limits, stance time.
        terrain: the ground, for the base/knee clearance and foothold checks.
        config: gains and failure bounds.
        timestep: control period (s), equal to the backend's.
    """

    def __init__(
        self, robot: RobotParams, terrain: Terrain, config: ControllerConfig, timestep: float
    ) -> None:
        self.robot = robot
        self.terrain = terrain
        self.cfg = config
        self.dt = timestep
        self.n_stance = round(robot.stance_time / timestep)
        # Bernstein basis at each stance tick's midpoint phase: the GRF profile is one matmul
        self._stance_basis = bezier.bernstein(
            bezier.GRF_ORDER, (np.arange(self.n_stance) + 0.5) / self.n_stance
        )
        self._ground = Ground(terrain, robot.base_size[0] + robot.links.thigh)
        self._lim = (robot.torque_limit.hip, robot.torque_limit.knee)
        self._max_len_sq = (config.overextension * (robot.links.thigh + robot.links.shank)) ** 2
        self._l1 = robot.links.thigh
        self._l2 = robot.links.shank
        self._masses = robot.com_masses
        self._leg = leg_inertia(robot) if config.stance_inverse_dynamics else None
        self._hx, _, self._hz = robot.base_size
        # Bernstein bases of the CoM's velocity and position curves at each tick's start
        start = np.arange(self.n_stance) / self.n_stance
        self._ref_basis_v = bezier.bernstein(bezier.GRF_ORDER + 1, start)
        self._ref_basis_p = bezier.bernstein(bezier.GRF_ORDER + 2, start)

    def _body_failure(self, s: Sensors) -> Failure | None:
        """Base box or knee below the ground (the paper's (3a)–(3b), checked on the robot)."""
        l1 = self._l1
        kz = s.z - l1 * math.cos(s.q_hip)
        bottom = s.z - self._hz
        top = self._ground.top_near(s.x)
        if bottom > top and kz > top:
            return None  # the fast path: well above all ground within reach
        hx = self._hx
        for x in (s.x - hx, s.x + hx):
            g = self._ground.height(x)
            if g is not None and bottom < g:
                return Failure.BASE_CONTACT
        g = self._ground.height(s.x + l1 * math.sin(s.q_hip))
        if g is not None and kz < g:
            return Failure.KNEE_CONTACT
        return None

    def rolling(self, foothold: tuple[float, float]) -> tuple[float, float]:
        """r·t (m) of the surface under ``foothold``: see :func:`stance_torques`."""
        i = self.terrain.segment_at(foothold[0])
        rx, rz = rolling_offset(self.robot, self.terrain.slope_angle(i) if i is not None else 0.0)
        return float(rx), float(rz)

    def foot_position(self, s: Sensors) -> tuple[float, float]:
        """Foot centre, world frame (m)."""
        fx, fz = foot_state_scalar(
            self.robot.links.thigh, self.robot.links.shank, s.q_hip, s.q_knee
        )[:2]
        return s.x + fx, s.z + fz

    # -- phases ---------------------------------------------------------------------------

    def stance_profile(self, action: JumpAction) -> tuple[list[float], list[float]]:
        """The commanded GRF (N) at the midpoint of each stance tick."""
        fx = self._stance_basis @ np.array(action.grf_x_coeffs())
        fz = self._stance_basis @ np.array(action.grf_z_coeffs(self.robot.weight))
        return fx.tolist(), fz.tolist()

    def jump(
        self,
        io: IOBackend,
        action: JumpAction,
        foothold: tuple[float, float],
        record: bool = False,
        mass: float | None = None,
    ) -> JumpResult:
        """Run one jump from a touchdown (or standing) state with the foot at ``foothold``;
        ``mass``: kg of the stance reference (the env's ``effective_mass`` setting, resolved by
        :func:`leg_env.backend.lumped_mass`; None: the backend's, as its default ``"backend"``)."""
        rec = _Recorder(io) if record else None
        fxs, fzs = self.stance_profile(action)
        roll = self.rolling(foothold)
        clamped = 0
        peak = 0.0
        s = io.sense()
        force = _Peak(io)
        if mass is None:
            mass = lumped_mass("backend", io, self.robot.mass)
        ref = None
        if self.cfg.stance_kp or self.cfg.stance_kd:
            ref = self.stance_reference(action, s, mass)
        failure, kin = self._stance_check(s, foothold)
        for k in range(self.n_stance):
            if failure is not None:
                return self._result(failure, s, foothold, None, 0.0, peak, clamped, rec, force)
            fx, fz = fxs[k], fzs[k]
            if ref is not None:
                fx, fz = self._stance_feedback(s, kin, fx, fz, roll, ref, k, mass)
            s, failure, kin, ratio, was_clamped = self._stance_tick(
                io, s, kin, fx, fz, roll, foothold, rec, Phase.STANCE, mass
            )
            force.update()
            if ratio > peak:
                peak = ratio
            clamped += was_clamped
        if failure is not None:
            return self._result(failure, s, foothold, None, 0.0, peak, clamped, rec, force)
        return self._flight(io, action, s, peak, clamped, rec, force)

    def stance_reference(
        self, action: JumpAction, s: Sensors, mass: float
    ) -> tuple[list[float], ...]:
        """The whole-robot CoM (m) and velocity (m/s), (x, z, vx, vz), at the start of each
        stance tick that the action's GRF implies from the reading ``s`` for a point mass of
        ``mass`` (kg): the planner's model (:func:`leg_env.bezier.com_curves`), with the mass
        the planner policy plans with (the env's ``effective_mass`` setting)."""
        ox, oz, ovx, ovz = com_offset_scalar(
            self._l1, self._l2, self._masses, s.q_hip, s.q_knee, s.dq_hip, s.dq_knee
        )
        grf = np.array([action.grf_x_coeffs(), action.grf_z_coeffs(self.robot.weight)])
        pos, vel = bezier.com_curves(
            grf,
            mass,
            np.array([s.x + ox, s.z + oz]),
            np.array([s.vx + ovx, s.vz + ovz]),
            self.robot.stance_time,
            GRAVITY,
        )
        p = self._ref_basis_p @ pos.T
        v = self._ref_basis_v @ vel.T
        return p[:, 0].tolist(), p[:, 1].tolist(), v[:, 0].tolist(), v[:, 1].tolist()

    def _stance_feedback(self, s, kin, fx, fz, roll, ref, k, mass) -> tuple[float, float]:
        """The GRF (N) of stance tick ``k``: the feedforward ``(fx, fz)`` plus PD on the CoM's
        error from ``ref`` (:meth:`stance_reference`), each axis bounded by
        ``stance_max_correction``, and scaled down (:func:`feedback_share`) so that it leads
        neither out of the friction cone (``stand_friction`` of it) nor past a torque limit
        that the feedforward keeps (with the leg's inertia, :meth:`_joint_torques`, for a CoM of
        ``mass`` kg)."""
        cfg = self.cfg
        ox, oz, ovx, ovz = com_offset_scalar(
            self._l1, self._l2, self._masses, s.q_hip, s.q_knee, s.dq_hip, s.dq_knee
        )
        px, pz, vx, vz = ref
        dx = cfg.stance_kp * (px[k] - s.x - ox) + cfg.stance_kd * (vx[k] - s.vx - ovx)
        dz = cfg.stance_kp * (pz[k] - s.z - oz) + cfg.stance_kd * (vz[k] - s.vz - ovz)
        bound = cfg.stance_max_correction
        dx = min(max(dx, -bound), bound)
        dz = min(max(dz, -bound), bound)
        mu = cfg.stand_friction * self.robot.friction
        th, tk = self._joint_torques(s, kin, fx, fz, roll, mass)
        dth, dtk = stance_torques(kin, dx, dz, roll)
        lim_h, lim_k = self._lim
        share = feedback_share(
            (
                (mu * fz - fx, mu * dz - dx),
                (mu * fz + fx, mu * dz + dx),
                (lim_h - th, -dth),
                (lim_h + th, dth),
                (lim_k - tk, -dtk),
                (lim_k + tk, dtk),
            )
        )
        return fx + share * dx, fz + share * dz

    def _joint_torques(self, s, kin, fx, fz, roll, mass) -> tuple[float, float]:
        """τ (N m) for the GRF ``(fx, fz)`` (N): Jᵀ F, the compensation of the joints' viscous
        friction and, with ``stance_inverse_dynamics`` and a ``mass`` (kg) whose CoM follows F,
        the torques the leg's own inertia takes (:mod:`leg_env.leg_dynamics`)."""
        damping = self.robot.joint_damping
        th, tk = stance_torques(kin, fx, fz, roll)
        th += damping * s.dq_hip
        tk += damping * s.dq_knee
        if self._leg is not None and mass is not None:
            ih, ik = inertial_torques(
                self._leg, s.q_hip, s.q_knee, s.dq_hip, s.dq_knee, fx / mass, fz / mass - GRAVITY
            )
            th += ih
            tk += ik
        return th, tk

    def _stance_tick(self, io, s, kin, fx, fz, roll, foothold, rec, phase, mass=None):
        """One tick with the foot on the ground: :meth:`_joint_torques` for the GRF
        ``(fx, fz)`` (N), clamped to the limits, applied. Returns the next reading, its
        :meth:`_stance_check`, the torque ratio before the clamp and whether it clamped."""
        lim_h, lim_k = self._lim
        th, tk = self._joint_torques(s, kin, fx, fz, roll, mass)
        ratio = abs(th) / lim_h
        r2 = abs(tk) / lim_k
        if r2 > ratio:
            ratio = r2
        th, tk, was_clamped = clamp_torques(th, tk, lim_h, lim_k)
        applied = io.actuate(th, tk)
        if rec is not None:
            rec.add(s, applied, (fx, fz), phase)
        io.advance()
        s = io.sense()
        failure, kin = self._stance_check(s, foothold)
        return s, failure, kin, ratio, was_clamped

    def _stance_check(
        self, s: Sensors, foothold: tuple[float, float]
    ) -> tuple[Failure | None, tuple[float, ...]]:
        """Leg beyond its length bound, foot sliding, or the body on the ground; also returns
        the foot kinematics (x, z, j11, j12, j21, j22) so each tick computes them once."""
        kin = foot_state_scalar(self.robot.links.thigh, self.robot.links.shank, s.q_hip, s.q_knee)
        fx, fz = kin[0], kin[1]
        if fx * fx + fz * fz > self._max_len_sq:
            return Failure.OVEREXTENDED, kin
        if s.contact and abs(s.x + fx - foothold[0]) > self.cfg.slip_limit:
            return Failure.SLIP, kin
        return self._body_failure(s), kin

    def _flight(self, io, action, s, peak, clamped, rec, force) -> JumpResult:
        cfg = self.cfg
        l1, l2 = self.robot.links.thigh, self.robot.links.shank
        lim_h, lim_k = self._lim
        kp, kd = cfg.swing_kp, cfg.swing_kd
        start = foot_state_scalar(l1, l2, s.q_hip, s.q_knee)[:2]
        t_end = s.time + cfg.max_flight_time
        t_swing0 = s.time
        swing = plan_swing(self._ground, self.robot, cfg, s, start, action.foot_target)
        tuck, times, lift_vx, target = swing.via, swing.times, swing.drift, swing.target
        sweep, t_land = swing.sweep, swing.t_land
        takeoff: Sensors | None = None
        while True:
            if takeoff is None and not s.contact:
                takeoff = s
            elif takeoff is not None and s.contact and s.time - takeoff.time >= cfg.min_flight_time:
                return self._touchdown(s, takeoff, peak, clamped, rec, force)
            if s.time > t_end:
                foot = self.foot_position(s)
                return self._result(
                    Failure.NO_TOUCHDOWN, s, foot, takeoff, 0.0, peak, clamped, rec, force
                )
            t_sw = s.time - t_swing0
            tx, tz = swing_target(start, tuck, target, t_sw, times, lift_vx, sweep, t_land)
            # the set-point's velocity (one tick ahead): damping against the foot's motion
            # relative to it, not to the base, so the foot keeps up and is at the target when
            # it lands (with -kd·v alone it trails by kd/kp · its speed, centimetres)
            nx, nz = swing_target(
                start, tuck, target, t_sw + self.dt, times, lift_vx, sweep, t_land
            )
            fx, fz, j11, j12, j21, j22 = foot_state_scalar(l1, l2, s.q_hip, s.q_knee)
            vx = j11 * s.dq_hip + j12 * s.dq_knee - (nx - tx) / self.dt
            vz = j21 * s.dq_hip + j22 * s.dq_knee - (nz - tz) / self.dt
            ux = kp * (tx - fx) - kd * vx
            uz = kp * (tz - fz) - kd * vz
            th, tk = scale_torques(j11 * ux + j21 * uz, j12 * ux + j22 * uz, lim_h, lim_k)
            applied = io.actuate(th, tk)
            if rec is not None:
                rec.add(s, applied, (0.0, 0.0), Phase.FLIGHT)
            io.advance()
            s = io.sense()
            failure = self._body_failure(s)
            if failure is not None:
                foot = self.foot_position(s)
                if self._ground.height(foot[0]) is None:  # the body hit the ground: foot went in
                    failure = Failure.FELL_IN_GAP
                return self._result(failure, s, foot, takeoff, 0.0, peak, clamped, rec, force)

    def _touchdown(self, s, takeoff, peak, clamped, rec, force) -> JumpResult:
        foot = self.foot_position(s)
        x_lo, x_hi = self.terrain.x_range
        g = self._ground.height(foot[0])
        if not x_lo <= foot[0] <= x_hi:
            failure = Failure.OFF_TERRAIN
        elif g is None:
            failure = Failure.FELL_IN_GAP
        elif abs(foot[1] - g) > self.cfg.wall_tolerance:  # against a wall, not on the top
            failure = Failure.HIT_WALL
        else:
            failure = None
        flight = s.time - takeoff.time
        return self._result(failure, s, foot, takeoff, flight, peak, clamped, rec, force)

    def _result(
        self, failure, s, foot, takeoff, flight_time, peak, clamped, rec, force
    ) -> JumpResult:
        return JumpResult(
            failure=failure,
            sensors=s,
            foothold=foot,
            takeoff=takeoff,
            flight_time=flight_time,
            max_torque_ratio=peak,
            clamped_fraction=clamped / self.n_stance,
            trajectory=rec.trajectory() if rec is not None else None,
            peak_force=force.value,
        )

    def stand(
        self,
        io: IOBackend,
        foothold: tuple[float, float],
        height: float,
        duration: float,
        record: bool = False,
    ) -> tuple[Failure | None, Sensors, Trajectory | None, float | None]:
        """Hold the CoM ``height`` (m) above the foot for ``duration`` (s): virtual-force PD
        plus weight compensation, τ = Jᵀ F. Fails on body contact, slip, or a fall.

        Returns the failure (None), the last reading, the trajectory (if ``record``) and the
        largest normal ground force (N) read meanwhile (None on a backend without
        ``ground_force``)."""
        cfg = self.cfg
        weight = self.robot.mass * GRAVITY
        friction = cfg.stand_friction * self.robot.friction
        roll = self.rolling(foothold)
        rec = _Recorder(io) if record else None
        s = io.sense()
        force = _Peak(io)
        failure, kin = self._stance_check(s, foothold)
        for _ in range(round(duration / self.dt)):
            if failure is None:
                g = self._ground.height(s.x)
                if g is not None and s.z - g < cfg.fall_height:
                    failure = Failure.FELL
            if failure is not None:
                return failure, s, rec.trajectory() if rec is not None else None, force.value
            fx = -cfg.stand_kp_x * (s.x - foothold[0]) - cfg.stand_kd_x * s.vx
            fz = weight + cfg.stand_kp_z * (height - s.z + foothold[1]) - cfg.stand_kd_z * s.vz
            if fz < 0.0:
                fz = 0.0
            limit = friction * fz  # stay inside the friction cone: braking, not slipping
            if fx > limit:
                fx = limit
            elif fx < -limit:
                fx = -limit
            s, failure, kin, _, _ = self._stance_tick(
                io, s, kin, fx, fz, roll, foothold, rec, Phase.STAND
            )
            force.update()
        return failure, s, rec.trajectory() if rec is not None else None, force.value
