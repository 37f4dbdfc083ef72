"""Assembles the MIQCP of the paper (Sec. II) as one cvxpy problem per structure.

Structure = (number of jumps, slope of the start segment, model kind). Everything that changes
between calls of the same structure is a ``cp.Parameter`` (DPP), so a re-plan from a new
touchdown state, a relax-and-check round or a torque tightening only re-solves:

* ``start_com``, ``start_vel``, ``start_foot``: the touchdown state of jump 0;
* ``hull_on[k]``, ``exact_on[k]``: per sample point, whether the hull of the cells or the exact
  cell disjunction with its torque rows is enforced (big-M switched by the parameter);
* ``kappa``: torque bound scale (1 = τ_max), lowered only by the dense refinement;
* ``flight_time`` (polish model only): T_flt per jump, which makes the flight exact.

Kinds: ``search`` (McCormick grid for v·T, piecewise T²) and ``polish`` (T fixed at the search
optimum). Objective: least GRF impulse, Σ_j (T_st/6)·Σ_i (|a_x,i| + a_z,i) (N s), linear so the
polygon variant is a MILP.

Sample points: per stance, ``n_candidates`` phases (the ``n_t`` samples of the paper and the
refinement ones between), and the final touchdown. At each point p = CoM - foothold must lie in
Ω of the foothold's slope; F is the GRF there.
"""

from __future__ import annotations

from dataclasses import dataclass, field

import cvxpy as cp
import numpy as np

from leg_env.action import ActionBounds
from leg_env.robot import GRAVITY, RobotParams
from leg_env.terrain import Terrain
from planners.miqcp.config import PlannerConfig
from planners.miqcp.flight import flight_search
from planners.miqcp.footholds import foothold_rows, friction_rows, standable
from planners.miqcp.stance import stance_matrices
from planners.miqcp.torque import bounding_matrices, polygon_rows
from planners.miqcp.workspace import Workspace, build_workspace

SLOPE_DECIMALS = 9
"""Slopes equal to this many decimals (rad) share cells and torque matrices."""


@dataclass(frozen=True)
class SlopeGroup:
    """Cells, torque matrices and friction rows of one distinct terrain slope."""

    slope_rad: float
    workspace: Workspace
    x: np.ndarray
    friction: np.ndarray


@dataclass(frozen=True)
class Point:
    """A sample point: stance ``jump`` (``n`` = final touchdown), phase, candidate index."""

    jump: int
    phase: float
    candidate: int
    groups: tuple[int, ...]


@dataclass
class BuiltModel:
    """A compiled structure and handles to its variables and parameters."""

    problem: cp.Problem
    kind: str
    n_jumps: int
    points: list[Point]
    groups: list[SlopeGroup]
    params: dict[str, cp.Parameter]
    vars: dict[str, object]
    n_binaries: int
    segment_ids: list[int]
    build_time_s: float = 0.0
    stats: dict[str, int] = field(default_factory=dict)


def slope_groups(robot: RobotParams, terrain: Terrain, cfg: PlannerConfig) -> dict[float, int]:
    """Map rounded slope → group index over the terrain's segments."""
    out: dict[float, int] = {}
    for seg in terrain.segments:
        key = round(seg.angle, SLOPE_DECIMALS)
        out.setdefault(key, len(out))
    return out


def make_groups(robot: RobotParams, terrain: Terrain, cfg: PlannerConfig) -> list[SlopeGroup]:
    groups = []
    for slope in slope_groups(robot, terrain, cfg):
        ws = build_workspace(robot, slope, cfg.n_r, cfg.n_theta)
        x = bounding_matrices(robot, ws, cfg.n_r, cfg.n_theta, cfg.sdp_points)
        groups.append(SlopeGroup(slope, ws, x, friction_rows(slope, robot.friction)))
    return groups


def _box_corners(lo: np.ndarray, hi: np.ndarray) -> np.ndarray:
    return np.array([[a, b] for a in (lo[0], hi[0]) for b in (lo[1], hi[1])])


def build_model(
    robot: RobotParams,
    terrain: Terrain,
    cfg: PlannerConfig,
    bounds: ActionBounds,
    groups: list[SlopeGroup],
    n_jumps: int,
    start_group: int,
    kind: str,
) -> BuiltModel:
    """Build (and compile once) the problem for ``n_jumps`` jumps from a segment of
    ``start_group``'s slope. ``kind`` is ``search`` or ``polish``."""
    if kind not in ("search", "polish"):
        raise ValueError(f"kind must be 'search' or 'polish', found {kind!r}")
    n = n_jumps
    m, w = robot.mass, robot.weight
    st = stance_matrices(robot.stance_time, np.linspace(0, 1, cfg.n_candidates))
    seg_key = slope_groups(robot, terrain, cfg)
    segs = [
        i
        for i, s in enumerate(terrain.segments)
        if standable(s, robot.friction, w) and s.x1 - s.x0 > 2 * cfg.edge_margin
    ]
    seg_group = {i: seg_key[round(terrain.segments[i].angle, SLOPE_DECIMALS)] for i in segs}
    goal_seg = terrain.goal_segment
    goal_group = seg_key[round(terrain.segments[goal_seg].angle, SLOPE_DECIMALS)]
    mid_groups = tuple(sorted(set(seg_group.values())))

    points: list[Point] = []
    for j in range(n):
        gs = (start_group,) if j == 0 else mid_groups
        for k, s in enumerate(st.phases):
            points.append(Point(j, float(s), k, gs))
    points.append(Point(n, 0.0, 0, (goal_group,)))
    n_pts = len(points)

    params = {
        "start_com": cp.Parameter(2, name="start_com"),
        "start_vel": cp.Parameter(2, name="start_vel"),
        "start_foot": cp.Parameter(2, name="start_foot"),
        "hull_on": cp.Parameter(n_pts, nonneg=True, name="hull_on"),
        "exact_on": cp.Parameter(n_pts, nonneg=True, name="exact_on"),
        "kappa": cp.Parameter(nonneg=True, name="kappa"),
        "kappa_sq": cp.Parameter(nonneg=True, name="kappa_sq"),
    }
    if kind == "polish":
        params["flight_time"] = cp.Parameter(n, nonneg=True, name="flight_time")
        params["flight_time_sq"] = cp.Parameter(n, nonneg=True, name="flight_time_sq")

    f = bounds.f_max
    ax = cp.Variable((n, 4), name="grf_x", bounds=[-f, f])
    az = cp.Variable((n, 4), name="grf_z", bounds=[0.0, f])
    ux = cp.Variable((n, 4), name="grf_x_abs", nonneg=True)
    x_lo, x_hi = terrain.x_range
    z_lo, z_hi = terrain.z_range
    feet = cp.Variable((n, 2), name="foothold")  # feet[j] = foothold of jump j+1 (landing j)
    com_to = cp.Variable((n, 2), name="com_takeoff")
    vel_to = cp.Variable(
        (n, 2),
        name="vel_takeoff",
        bounds=[
            np.array([[cfg.takeoff_vx[0], cfg.takeoff_vz[0]]] * n),
            np.array([[cfg.takeoff_vx[1], cfg.takeoff_vz[1]]] * n),
        ],
    )
    r = robot.workspace.r_max
    pts = cp.Variable((n_pts, 2), name="p", bounds=[-r, r])
    frc = cp.Variable((n_pts, 2), name="F")
    cons: list[cp.Constraint] = [ux >= ax, ux >= -ax]
    cons += [feet[:, 0] >= x_lo, feet[:, 0] <= x_hi, feet[:, 1] >= z_lo, feet[:, 1] <= z_hi]
    xi = cp.Variable((max(n - 1, 1), len(segs)), boolean=True, name="xi") if n > 1 else None
    n_bin = xi.size if xi is not None else 0

    if kind == "search":
        t = cp.Variable(n, name="flight_time", bounds=[cfg.flight_time[0], cfg.flight_time[1]])
    else:
        t = params["flight_time"]
    t_breaks = np.linspace(*cfg.flight_time, cfg.mccormick_t + 1)
    v_breaks = (
        np.linspace(*cfg.takeoff_vx, cfg.mccormick_v + 1),
        np.linspace(*cfg.takeoff_vz, cfg.mccormick_v + 1),
    )

    def stance_start(j: int):
        if j == 0:
            return params["start_com"], params["start_vel"], params["start_foot"]
        return land[j - 1], vland[j - 1], feet[j - 1]

    land, vland = [], []
    for j in range(n):
        com0, v0, foot = stance_start(j)
        cx = cp.hstack([0.0, ax[j], 0.0])
        cz = cp.hstack([w, az[j], 0.0])
        # take-off state (phase 1), exact
        ts = st.duration
        pe = st.position[-1]
        cons += [
            com_to[j, 0] == com0[0] + v0[0] * ts + pe @ cx / m,
            com_to[j, 1] == com0[1] + v0[1] * ts + pe @ cz / m - GRAVITY * ts**2 / 2,
            vel_to[j, 0] == v0[0] + st.velocity_end @ cx / m,
            vel_to[j, 1] == v0[1] + st.velocity_end @ cz / m - GRAVITY * ts,
        ]
        if kind == "search":
            wx, wz, sq, rows = flight_search(vel_to[j], t[j], v_breaks, t_breaks, f"jump{j}")
            cons += rows
            n_bin += 2 * cfg.mccormick_t * cfg.mccormick_v
        else:
            wx, wz, sq = vel_to[j, 0] * t[j], vel_to[j, 1] * t[j], params["flight_time_sq"][j]
        land.append(cp.hstack([com_to[j, 0] + wx, com_to[j, 1] + wz - GRAVITY / 2 * sq]))
        vland.append(cp.hstack([vel_to[j, 0], vel_to[j, 1] - GRAVITY * t[j]]))
        # friction on the free coefficients (the fixed ones are checked by `standable`)
        coeff = cp.vstack([ax[j], az[j]])  # (2, 4)
        if j == 0:
            cons.append(groups[start_group].friction @ coeff <= 0)
        else:
            for g in mid_groups:
                sel = cp.sum(xi[j - 1, [i for i, s in enumerate(segs) if seg_group[s] == g]])
                rr = groups[g].friction
                big = np.max(np.abs(rr) @ np.array([f, f]))
                cons.append(rr @ coeff <= big * (1 - sel))
        if j >= 1:
            cons += foothold_rows(
                feet[j - 1],
                xi[j - 1],
                [terrain.segments[i] for i in segs],
                cfg.edge_margin,
                terrain,
            )
        # sample points of this stance
        for idx, pt in enumerate(points):
            if pt.jump != j:
                continue
            k = pt.candidate
            cons += [
                pts[idx, 0] == com0[0] - foot[0] + v0[0] * ts * pt.phase + st.position[k] @ cx / m,
                pts[idx, 1]
                == com0[1]
                - foot[1]
                + v0[1] * ts * pt.phase
                + st.position[k] @ cz / m
                - GRAVITY * (ts * pt.phase) ** 2 / 2,
                frc[idx, 0] == st.force[k] @ cx,
                frc[idx, 1] == st.force[k] @ cz,
            ]
    # final touchdown: goal segment, p in Ω, F = (0, m g)
    goal = terrain.segments[goal_seg]
    fin = n_pts - 1
    cons += [
        feet[n - 1, 0] >= terrain.goal[0],
        feet[n - 1, 0] <= terrain.goal[1],
        feet[n - 1, 1] == goal.slope * feet[n - 1, 0] + goal.offset,
        pts[fin] == land[n - 1] - feet[n - 1],
        frc[fin] == np.array([0.0, w]),
    ]
    # touchdown p (phase 0 of stances 1..n-1 and the final one) must be a valid foot target
    for idx, pt in enumerate(points):
        if pt.jump >= 1 and pt.candidate == 0:
            cons += [
                -pts[idx, 0] >= bounds.foot_target_x[0],
                -pts[idx, 0] <= bounds.foot_target_x[1],
                -pts[idx, 1] >= bounds.foot_target_z[0],
                -pts[idx, 1] <= bounds.foot_target_z[1],
            ]
    cell_rows, h_count = _cell_rows(
        robot, cfg, groups, points, pts, frc, xi, segs, seg_group, start_group, params, f
    )
    cons += cell_rows
    n_bin += h_count
    impulse = robot.stance_time / 6 * (cp.sum(ux) + cp.sum(az))
    prob = cp.Problem(cp.Minimize(impulse), cons)
    if not prob.is_dcp(dpp=True):
        raise RuntimeError("planner model is not DPP; it would be recompiled on every solve")
    return BuiltModel(
        problem=prob,
        kind=kind,
        n_jumps=n,
        points=points,
        groups=groups,
        params=params,
        vars={
            "grf_x": ax,
            "grf_z": az,
            "feet": feet,
            "com_takeoff": com_to,
            "vel_takeoff": vel_to,
            "flight_time": t,
            "p": pts,
            "F": frc,
            "xi": xi,
        },
        n_binaries=n_bin,
        segment_ids=segs,
    )


def _cell_rows(robot, cfg, groups, points, pts, frc, xi, segs, seg_group, start_group, params, f):
    """Hull rows (relaxation) and exact cell disjunction with torque rows, both switchable."""
    r = robot.workspace.r_max
    box = _box_corners(np.array([-r, -r]), np.array([r, r]))
    union = np.concatenate([g.workspace.vertices for g in groups])
    fbox = _box_corners(np.array([-f, 0.0]), np.array([f, max(f, robot.weight)]))
    rows: list[cp.Constraint] = []
    hull_on, exact_on, kappa = params["hull_on"], params["exact_on"], params["kappa"]
    n_h = 0
    for idx, pt in enumerate(points):
        p, force = pts[idx], frc[idx]
        sel = {}
        for g in pt.groups:
            if len(pt.groups) == 1:
                sel[g] = 1.0
            else:
                sel[g] = cp.sum(
                    xi[pt.jump - 1, [i for i, s in enumerate(segs) if seg_group[s] == g]]
                )
        for g in pt.groups:
            ws = groups[g].workspace
            a, b = ws.hull_a, ws.hull_b
            m_u = np.maximum((union @ a.T - b).max(axis=0), 0.0)
            m_box = np.maximum((box @ a.T - b).max(axis=0), 0.0)
            rows.append(a @ p <= b + m_u * (1 - sel[g]) + m_box * (1 - hull_on[idx]))
            nd = len(ws.cells)
            h = cp.Variable(nd, boolean=True, name=f"H_{idx}_{g}")
            n_h += nd
            rows.append(cp.sum(h) == sel[g])
            for d, cell in enumerate(ws.cells):
                m_d = np.maximum((box @ cell.a.T - cell.b).max(axis=0), 0.0)
                m_in = np.maximum((union @ cell.a.T - cell.b).max(axis=0), 0.0)
                rows.append(cell.a @ p <= cell.b + m_in * (1 - h[d]) + m_d * (1 - exact_on[idx]))
                xd = groups[g].x[d]
                if cfg.torque_model == "polygon":
                    c_mat, c0 = polygon_rows(xd, cfg.polygon_sides)
                    m_f = np.maximum((fbox @ c_mat.T).max(axis=0), 0.0)
                    rows.append(
                        c_mat @ force <= c0 * kappa + m_f * (1 - h[d]) + m_f * (1 - exact_on[idx])
                    )
                else:
                    lower = np.linalg.cholesky(xd)
                    m_q = float(max(c @ xd @ c for c in fbox))
                    rows.append(
                        cp.sum_squares(lower.T @ force)
                        <= params["kappa_sq"] + m_q * (1 - h[d]) + m_q * (1 - exact_on[idx])
                    )
    return rows, n_h
