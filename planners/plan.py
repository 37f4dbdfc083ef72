"""The planner's result (:class:`Plan`), its JSON (docs/design.md), and the motion a plan
describes: the stance integrated from its GRF with :mod:`leg_env.bezier` (the env's integrator)
and the flights in closed form (the ballistic one plus each jump's ``flight_shift``).
:mod:`planners.plan_check` re-verifies a plan from them.
"""

from __future__ import annotations

import dataclasses
import json
from dataclasses import dataclass, field, replace
from typing import Any

import numpy as np

from leg_env import bezier
from leg_env.action import JumpAction
from leg_env.bezier import GRF_ORDER
from leg_env.config import from_dict, to_dict
from leg_env.robot import (
    GRAVITY,
    RobotParams,
)
from leg_env.terrain import Terrain
from planners.status import NlpStatus, PlanStatus, SolveStatus

N_COEFFS = GRF_ORDER + 1
"""GRF Bézier coefficients per axis in a plan."""


def _vec(v: Any, where: str) -> tuple[float, float]:
    """``[x, z]``, two numbers (m or m/s), as a tuple."""
    if not isinstance(v, (list, tuple)) or len(v) != 2:
        raise ValueError(f"{where}: expected [x, z], found {v!r}")
    return (float(v[0]), float(v[1]))


def _status(v: Any) -> PlanStatus:
    """The plan status named ``v``."""
    try:
        return PlanStatus(v)
    except ValueError:
        names = [s.value for s in PlanStatus]
        raise ValueError(f"status must be one of {names}, found {v!r}") from None


def _floats(v: Any, n: int, where: str) -> tuple[float, ...]:
    """``n`` numbers as a tuple."""
    if not isinstance(v, (list, tuple)) or len(v) != n:
        raise ValueError(f"{where}: expected a list of {n} numbers, found {v!r}")
    return tuple(float(x) for x in v)


@dataclass(frozen=True)
class TouchdownState:
    """State at a touchdown, the start of a stance (world frame).

    Attributes:
        foothold: foot-centre position (m) on the terrain.
        segment: index of the terrain segment under the foot.
        com: CoM position (m).
        com_vel: CoM velocity (m/s).
    """

    foothold: tuple[float, float]
    segment: int
    com: tuple[float, float]
    com_vel: tuple[float, float]

    @classmethod
    def at_rest(cls, terrain: Terrain, standing_height: float) -> TouchdownState:
        """Standing still on ``terrain.start`` with the CoM ``standing_height`` (m) above."""
        x = terrain.start
        z = terrain.start_height
        return cls((x, z), terrain.segment_at(x), (x, z + standing_height), (0.0, 0.0))  # type: ignore[arg-type]


@dataclass(frozen=True, kw_only=True)
class PlanJump:
    """One jump: stance on ``foothold`` then flight (docs/design.md "Plan JSON" field names).

    ``flight_shift`` (m, m/s; not in docs/design.md's plan, written only when nonzero): how far the
    landing CoM position and velocity (Δx, Δz, Δvx, Δvz) lie from the ballistic flight's, for a
    robot whose flight is not ballistic in the planar coordinates (the boom rig: x = R·ψ runs
    ahead as the boom pitches up; :class:`planners.miqcp.flight_model.FlightModel`). Zero in
    the planar sim."""

    segment: int
    foothold: tuple[float, float]
    stance_time: float
    com_touchdown: tuple[float, float]
    vel_touchdown: tuple[float, float]
    grf_x: tuple[float, ...]
    grf_z: tuple[float, ...]
    com_takeoff: tuple[float, float]
    vel_takeoff: tuple[float, float]
    flight_time: float
    com_landing: tuple[float, float]
    flight_shift: tuple[float, float, float, float] = (0.0, 0.0, 0.0, 0.0)

    @property
    def impulse(self) -> float:
        """N s, the jump's term of the planner's objective: T_st/6 · Σ (|a_x,i| + a_z,i) over the
        free coefficients (i = 1…4; the fixed ends, 0 and m·g, are the same for every plan)."""
        free = zip(self.grf_x[1:5], self.grf_z[1:5], strict=True)
        return self.stance_time / 6.0 * sum(abs(a) + b for a, b in free)

    def to_dict(self) -> dict[str, Any]:
        d = {
            "segment": self.segment,
            "foothold": list(self.foothold),
            "stance_time": self.stance_time,
            "com_touchdown": list(self.com_touchdown),
            "vel_touchdown": list(self.vel_touchdown),
            "grf_x": list(self.grf_x),
            "grf_z": list(self.grf_z),
            "com_takeoff": list(self.com_takeoff),
            "vel_takeoff": list(self.vel_takeoff),
            "flight_time": self.flight_time,
            "com_landing": list(self.com_landing),
        }
        if any(self.flight_shift):
            d["flight_shift"] = list(self.flight_shift)
        return d

    @classmethod
    def from_dict(cls, d: dict[str, Any], where: str = "jump") -> PlanJump:
        """A jump of the plan JSON; ``where`` (``jumps[i]``) prefixes a malformed value's error."""
        if not isinstance(d, dict):
            raise ValueError(f"{where}: expected an object, found {d!r}")
        return cls(
            segment=int(d["segment"]),
            foothold=_vec(d["foothold"], f"{where}.foothold"),
            stance_time=float(d["stance_time"]),
            com_touchdown=_vec(d["com_touchdown"], f"{where}.com_touchdown"),
            vel_touchdown=_vec(d["vel_touchdown"], f"{where}.vel_touchdown"),
            grf_x=_floats(d["grf_x"], N_COEFFS, f"{where}.grf_x"),
            grf_z=_floats(d["grf_z"], N_COEFFS, f"{where}.grf_z"),
            com_takeoff=_vec(d["com_takeoff"], f"{where}.com_takeoff"),
            vel_takeoff=_vec(d["vel_takeoff"], f"{where}.vel_takeoff"),
            flight_time=float(d["flight_time"]),
            com_landing=_vec(d["com_landing"], f"{where}.com_landing"),
            flight_shift=_floats(d.get("flight_shift", (0.0,) * 4), 4, f"{where}.flight_shift"),
        )

    def landing_state(self) -> tuple[np.ndarray, np.ndarray]:
        """CoM position (m) and velocity (m/s) at the end of the flight: the ballistic flight
        from the take-off plus ``flight_shift``."""
        tf, shift = self.flight_time, np.asarray(self.flight_shift)
        pos = ballistic_arc(self.com_takeoff, self.vel_takeoff, [tf])[0] + shift[:2]
        vel = np.asarray(self.vel_takeoff) + shift[2:]
        vel[1] -= GRAVITY * tf
        return pos, vel


@dataclass(frozen=True, kw_only=True)
class WholeCourseCount:
    """One jump count the whole-course mode tried (:mod:`planners.miqcp.whole_course`): the
    oracle's one MILP on it, its ``status`` and ``solve_time_s`` (s)."""

    jumps: int
    status: SolveStatus
    solve_time_s: float


@dataclass(frozen=True, kw_only=True)
class PlanStats:
    """How a plan was obtained, its solve statistics: the plan JSON's ``stats`` (with
    :attr:`Plan.message` beside them). Each planner sets the fields it knows: the MIQCP's model
    and search (:mod:`planners.miqcp`), the whole-course mode (:mod:`planners.miqcp.whole_course`),
    the receding chain (:meth:`planners.policy.PlannerPolicy.plan_course`), the NLP
    (:mod:`planners.nlp.planner`). A field left None is not written (:meth:`to_dict`), so a
    plan's JSON holds the keys its planner set."""

    n_variables: int | None = None
    """MIQCP: columns of the program solved."""
    n_binaries: int | None = None
    """MIQCP: of them, binaries."""
    n_constraints: int | None = None
    """MIQCP: rows (linear and quadratic)."""
    n_nonzeros: int | None = None
    """MIQCP: nonzeros of the linear rows."""
    mip_gap_tol: float | None = None
    """MIQCP: the relative MIP gap the solver stops at."""
    rounds: int | None = None
    """MIQCP: solver calls."""
    n_jumps: int | None = None
    """MIQCP, NLP: the jump count planned."""
    worst_torque_ratio: float | None = None
    """MIQCP, NLP: ``check_plan``'s max |τ_i|/τ_max,i over the stances."""
    refinement_rows: int | None = None
    """MIQCP: rows of the true torque and Ω the refinement added to the plan's sequence."""
    check_violations: tuple[str, ...] | None = None
    """MIQCP (the samples' program), NLP: ``check_plan``'s violations, where there are some."""
    repairs: int | None = None
    """MIQCP: of the rounds, solves at fixed flight times."""
    sequences: int | None = None
    """MIQCP: foothold-segment sequences searched."""
    pruned: int | None = None
    """MIQCP: of them, cut off by the incumbent's bound."""
    closed_beside: int | None = None
    """MIQCP: of them, closed by a free worker beside a batch
    (:func:`planners.miqcp.parallel.dominated`)."""
    workers: int | None = None
    """MIQCP: solver sessions searching in parallel."""
    program: str | None = None
    """MIQCP: ``samples`` where the search added no refinement row, else ``refined``
    (docs/planner.md "What optimal means")."""
    flight_model_iterations: int | None = None
    """MIQCP with a flight model: plans solved until the model's shifts agreed."""
    flight_model_residual: float | None = None
    """MIQCP with a flight model: how far (m) the last plan's shifts were from the model's."""
    decisions: int | None = None
    """Receding chain: the decisions chained."""
    whole_course: tuple[WholeCourseCount, ...] | None = None
    """Whole course: the jump counts tried."""
    samples_objective: float | None = None
    """Whole course: the samples' optimum (N s), a lower bound on every plan of the count."""
    oracle_time_s: float | None = None
    """Whole course: the oracle's time (s) over all counts."""
    refine_time_s: float | None = None
    """Whole course: the refinement's time (s)."""
    refinement_gap: float | None = None
    """Whole course: the refined objective over ``samples_objective``, minus one."""
    init: str | None = None
    """NLP: its initial guess (``zeros``, ``heuristic``, ``miqcp``)."""
    ipopt_status: str | None = None
    """NLP: IPOPT's return status."""
    iterations: int | None = None
    """NLP: IPOPT's iterations."""
    cost: float | None = None
    """NLP: its cost (N s), the impulse plus the edge penalty."""
    edge_penalty: float | None = None
    """NLP: the edge-penalty part of ``cost`` (N s)."""
    nlp_status: NlpStatus | None = None
    """NLP: how it ended."""
    init_time_s: float | None = None
    """NLP from ``miqcp``: the time (s) of the MIQCP plan it started from."""
    init_objective: float | None = None
    """NLP from ``miqcp``: that plan's objective (N s)."""

    def to_dict(self) -> dict[str, Any]:
        """The fields set (not None), in declaration order, as JSON values."""
        return {
            f.name: to_dict(getattr(self, f.name))
            for f in dataclasses.fields(self)
            if getattr(self, f.name) is not None
        }

    @classmethod
    def from_dict(cls, d: Any, where: str = "stats") -> PlanStats:
        """The plan JSON's ``stats`` without its ``message``; an unknown key or a value of the
        wrong kind raises ValueError naming it."""
        return from_dict(cls, d, where)


@dataclass(frozen=True, kw_only=True)
class Plan:
    """A jump plan and how it was obtained.

    Attributes:
        status: how it was obtained; ``infeasible`` plans have no jumps.
        solver: solver name (``HIGHS``, ``SCIP``, ...).
        solve_time_s: wall time (s) of the search: all solver rounds and their checks.
        build_time_s: wall time (s) building and compiling models (0 when reused).
        objective: GRF impulse Σ (T/6)(|a_x| + a_z) (N s), or None.
        robot: the robot parameters as a dict (file-edge form).
        terrain: the terrain as a dict.
        jumps: the jumps in order.
        final: ``{"segment": i, "foothold": [x, z]}`` of the last landing, or None.
        message: why there is no plan (or why it failed ``check_plan``), when known; empty
            for a plan. The JSON holds it in ``stats`` (``stats["message"]``).
        stats: how it was obtained: the solve statistics (:class:`PlanStats`).
    """

    status: PlanStatus
    solver: str
    solve_time_s: float
    build_time_s: float
    objective: float | None
    robot: dict[str, Any]
    terrain: dict[str, Any]
    jumps: tuple[PlanJump, ...] = ()
    final: dict[str, Any] | None = None
    message: str = ""
    stats: PlanStats = field(default_factory=PlanStats)

    def __post_init__(self) -> None:
        if not isinstance(self.status, PlanStatus):
            names = [s.value for s in PlanStatus]
            raise ValueError(f"status must be a PlanStatus, one of {names}, found {self.status!r}")
        if not isinstance(self.stats, PlanStats):
            raise ValueError(f"stats must be a PlanStats, found {self.stats!r}")

    @classmethod
    def without_jumps(
        cls,
        *,
        solver: str,
        robot: dict[str, Any],
        terrain: dict[str, Any],
        message: str,
        status: PlanStatus = PlanStatus.INFEASIBLE,
        solve_time_s: float = 0.0,
        stats: PlanStats | None = None,
    ) -> Plan:
        """The answer of a planner that has no plan: ``status``, and why (``message``)."""
        return cls(
            status=status,
            solver=solver,
            solve_time_s=solve_time_s,
            build_time_s=0.0,
            objective=None,
            robot=robot,
            terrain=terrain,
            message=message,
            stats=stats or PlanStats(),
        )

    @property
    def feasible(self) -> bool:
        return self.status.feasible

    def to_dict(self) -> dict[str, Any]:
        return {
            "status": self.status,
            "solver": self.solver,
            "solve_time_s": self.solve_time_s,
            "build_time_s": self.build_time_s,
            "objective": self.objective,
            "robot": self.robot,
            "terrain": self.terrain,
            "jumps": [j.to_dict() for j in self.jumps],
            "final": self.final,
            "stats": {**self.stats.to_dict(), "message": self.message},
        }

    def to_json(self, indent: int | None = None) -> str:
        return json.dumps(self.to_dict(), indent=indent)

    @classmethod
    def from_json(cls, text: str) -> Plan:
        """Parse the plan JSON (docs/design.md).

        Raises:
            ValueError: on invalid JSON, a missing key or a value of the wrong kind (a terrain
                or robot that does not load, a vector that is not ``[x, z]``, no final landing
                after the jumps), naming it.
        """
        d = json.loads(text)
        if not isinstance(d, dict):
            raise ValueError(f"plan JSON: expected an object, found {type(d).__name__}")
        try:
            stats = d.get("stats", {})
            if not isinstance(stats, dict):
                raise ValueError(f"stats: expected an object, found {stats!r}")
            stats = dict(stats)
            message = stats.pop("message", "")
            if not isinstance(message, str):
                raise ValueError(f"stats.message: expected a string, found {message!r}")
            plan = cls(
                status=_status(d["status"]),
                solver=d["solver"],
                solve_time_s=float(d["solve_time_s"]),
                build_time_s=float(d["build_time_s"]),
                objective=None if d["objective"] is None else float(d["objective"]),
                robot=d["robot"],
                terrain=d["terrain"],
                jumps=tuple(PlanJump.from_dict(j, f"jumps[{i}]") for i, j in enumerate(d["jumps"])),
                final=d.get("final"),
                message=message,
                stats=PlanStats.from_dict(stats),
            )
            if plan.final is not None:
                foothold = _vec(plan.final["foothold"], "final.foothold")
                final = {"segment": int(plan.final["segment"]), "foothold": list(foothold)}
                plan = replace(plan, final=final)
            elif plan.jumps:
                raise ValueError("final: the last landing is null after jumps")
            Terrain.from_dict(plan.terrain, "terrain")
            from_dict(RobotParams, plan.robot, "robot")
            return plan
        except KeyError as exc:
            raise ValueError(f"plan JSON: missing key {exc.args[0]!r}") from exc
        except (TypeError, ValueError) as exc:
            raise ValueError(f"plan JSON: malformed value ({exc})") from exc

    def actions(self) -> list[JumpAction]:
        """Per-jump env actions; foot_target = next foothold - planned landing CoM."""
        out = []
        for i, j in enumerate(self.jumps):
            nxt = self.jumps[i + 1].foothold if i + 1 < len(self.jumps) else self.final["foothold"]  # type: ignore[index]
            target = (nxt[0] - j.com_landing[0], nxt[1] - j.com_landing[1])
            out.append(JumpAction(tuple(j.grf_x[1:5]), tuple(j.grf_z[1:5]), target))  # type: ignore[arg-type]
        return out


# --- the plan's motion ----------------------------------------------------------------------


def stance_profile(
    robot: RobotParams, jump: PlanJump, times: np.ndarray
) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """CoM (n, 2), velocity (n, 2) and GRF (n, 2) at ``times`` (s) of the stance, integrated
    with :mod:`leg_env.bezier` from the plan's touchdown state."""
    t_st = jump.stance_time
    grf = np.stack([np.asarray(jump.grf_x), np.asarray(jump.grf_z)])
    com, v0 = np.asarray(jump.com_touchdown), np.asarray(jump.vel_touchdown)
    pos, vel = bezier.com_curves(grf, robot.mass, com, v0, t_st, GRAVITY)
    f = np.stack([bezier.evaluate(c, times, t_st) for c in (jump.grf_x, jump.grf_z)], -1)
    v = np.stack([bezier.evaluate(c, times, t_st) for c in vel], -1)
    p = np.stack([bezier.evaluate(c, times, t_st) for c in pos], -1)
    return p, v, f


def integrate_jumps(
    robot: RobotParams,
    start: TouchdownState,
    segments,
    footholds,
    grf_x,
    grf_z,
    flight_times,
    shifts=None,
) -> tuple[PlanJump, ...]:
    """The jumps of a solution, integrated forward from ``start``: per jump its stance
    ``segments[j]`` and ``footholds[j]`` (m), its full GRF coefficients ``grf_x[j]``,
    ``grf_z[j]`` (N, 6 each), flight time (s) and ``flight_shift`` (default none). The states
    are the dynamics' (:func:`stance_profile`, :meth:`PlanJump.landing_state`), not a solver's
    columns, so a plan from any planner is rebuilt the same way."""
    com, vel = np.array(start.com), np.array(start.com_vel)
    ts, jumps = robot.stance_time, []
    for j, t_flt in enumerate(flight_times):
        shift = (0.0,) * 4 if shifts is None else tuple(shifts[j])
        stance = {
            "segment": segments[j],
            "foothold": tuple(map(float, footholds[j])),
            "stance_time": ts,
            "com_touchdown": tuple(map(float, com)),
            "vel_touchdown": tuple(map(float, vel)),
            "grf_x": tuple(grf_x[j]),
            "grf_z": tuple(grf_z[j]),
        }
        unflown = PlanJump(
            **stance,
            com_takeoff=(0.0, 0.0),
            vel_takeoff=(0.0, 0.0),
            flight_time=0.0,
            com_landing=(0.0, 0.0),
        )
        p, v, _ = stance_profile(robot, unflown, np.array([ts]))
        flown = dataclasses.replace(
            unflown,
            com_takeoff=tuple(map(float, p[0])),
            vel_takeoff=tuple(map(float, v[0])),
            flight_time=float(t_flt),
            flight_shift=shift,
        )
        com, vel = flown.landing_state()
        jumps.append(dataclasses.replace(flown, com_landing=tuple(map(float, com))))
    return tuple(jumps)


def ballistic_arc(com, vel, times: np.ndarray) -> np.ndarray:
    """CoM (n, 2) (m) at ``times`` (s) after leaving ``com`` (m) with ``vel`` (m/s) under
    gravity alone."""
    t = np.asarray(times, dtype=float)
    arc = np.asarray(com, dtype=float) + np.outer(t, vel)
    arc[:, 1] -= GRAVITY * t**2 / 2
    return arc


def flight_arc(jump: PlanJump, times: np.ndarray) -> np.ndarray:
    """Planned CoM (n, 2) at ``times`` (s) after take-off: the ballistic flight, plus the cubic
    in t that grows from 0 (with zero slope) at the take-off to the jump's ``flight_shift`` in
    position and velocity at the landing."""
    t = np.asarray(times, dtype=float)
    arc = ballistic_arc(jump.com_takeoff, jump.vel_takeoff, t)
    if any(jump.flight_shift):
        tf, shift = jump.flight_time, np.asarray(jump.flight_shift)
        dp, dv = shift[:2], shift[2:]
        a = (3 * dp - dv * tf) / tf**2  # Δp(t) = a t² + b t³: Δp(tf) = dp, Δp'(tf) = dv
        b = (dv * tf - 2 * dp) / tf**3
        arc += np.outer(t**2, a) + np.outer(t**3, b)
    return arc
