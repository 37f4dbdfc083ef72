"""Assembles the MIQCP of the paper (Sec. II) as one matrix model per structure.

Structure = (number of jumps, slope group of the start segment, to the goal or a take-off
model). The columns every group shares are made here; each constraint group the config lists
(:mod:`planners.miqcp.groups`) then adds its own columns and rows. The rows are sparse numpy
blocks (no per-row cvxpy expressions), so a model builds in tens of milliseconds, and
everything that changes between solves is in θ (:mod:`planners.miqcp.theta`).

Objective: least GRF impulse, Σ_j (T_st/6)·Σ_i (|a_x,i| + a_z,i) (N s) over the free Bézier
coefficients, linear (|a_x| by its epigraph u ≥ ±a_x), so the polygon variant is a MILP.

Sample points: per stance, ``n_candidates`` phases (the ``n_t`` samples of the paper and the
refinement candidates between), and the final touchdown. At each point p = CoM − foothold
must lie in Ω of the foothold's slope; F is the GRF there.
"""

from __future__ import annotations

import numpy as np
import scipy.sparse as sp

from leg_env.action import ActionBounds
from leg_env.robot import RobotParams
from leg_env.terrain import Terrain
from planners.miqcp.config import PlannerConfig
from planners.miqcp.flight import flight_grid
from planners.miqcp.footholds import standable
from planners.miqcp.groups import GROUPS, ModelContext
from planners.miqcp.groups.context import Place
from planners.miqcp.model import (
    SLOPE_DECIMALS,
    BuiltModel,
    Point,
    ProgramData,
    SlopeGroup,
    slope_index,
)
from planners.miqcp.stance import stance_matrices
from planners.miqcp.theta import ThetaLayout


def build_model(
    robot: RobotParams,
    terrain: Terrain,
    cfg: PlannerConfig,
    bounds: ActionBounds,
    slope_groups: list[SlopeGroup],
    n_jumps: int,
    start_group: int,
    to_goal: bool = True,
) -> BuiltModel:
    """Build the program for ``n_jumps`` jumps from a segment of ``start_group``'s slope.

    ``to_goal=False`` builds the **take-off model** (one jump only): the first stance and its
    flight with every row of the landing left out (goal, landing speed, clearance, the final
    touchdown's Ω), so the first jump of any plan from the same start is a point of it. When
    it has none, no number of jumps has a plan from that start."""
    if not to_goal and n_jumps != 1:
        raise ValueError(f"n_jumps: a take-off model has 1 jump, found {n_jumps}")
    ctx = _context(robot, terrain, cfg, bounds, slope_groups, n_jumps, start_group, to_goal)
    _shared_columns(ctx)
    for name, group in GROUPS.items():
        if name in ctx.enabled:
            ctx.asm.group = name
            group.rows(ctx)
    return _finish(ctx)


def _context(robot, terrain, cfg, bounds, slope_groups, n, start_group, to_goal) -> ModelContext:
    """The model's data before any column: candidate segments, sample points, θ's layout."""
    st = stance_matrices(robot.stance_time, np.linspace(0, 1, cfg.n_candidates(n)))
    key = slope_index(terrain)
    # a plan never passes its goal's segment to come back: the ground beyond is only flown over
    segs = [
        i
        for i, s in enumerate(terrain.segments[: terrain.goal_segment + 1])
        if standable(s, robot.friction, robot.weight) and s.x1 - s.x0 > 2 * cfg.edge_margin
    ]
    seg_group = {i: key[round(terrain.segments[i].angle, SLOPE_DECIMALS)] for i in segs}
    goal_seg = terrain.goal_segment
    mid_groups = tuple(sorted(set(seg_group.values())))
    points = [
        Point(j, float(s), k, (start_group,) if j == 0 else mid_groups)
        for j in range(n)
        for k, s in enumerate(st.phases)
    ]
    goal_group = key[round(terrain.segments[goal_seg].angle, SLOPE_DECIMALS)]
    points.append(Point(n, 0.0, 0, (goal_group,)))
    t_grid = flight_grid(cfg)
    layout = ThetaLayout(
        n_points=len(points),
        n_segments=len(terrain.segments),
        n_choices=len(segs),
        n_jumps=n,
        n_flight=len(t_grid),
        n_fractions=len(cfg.clearance_fractions),
    )
    return ModelContext(
        robot=robot,
        terrain=terrain,
        cfg=cfg,
        bounds=bounds,
        slope_groups=slope_groups,
        layout=layout,
        n=n,
        to_goal=to_goal,
        start_group=start_group,
        enabled=frozenset(cfg.groups),
        points=points,
        segs=segs,
        seg_group=seg_group,
        mid_groups=mid_groups,
        goal_seg=goal_seg,
        goal_group=goal_group,
        st=st,
        t_grid=t_grid,
    )


def _shared_columns(ctx: ModelContext) -> None:
    """The columns several groups read: the free GRF coefficients (and |a_x|'s epigraph, the
    objective's rows), footholds, take-off and landing states, and each sample's p and F."""
    asm, n, x, bounds = ctx.asm, ctx.n, ctx.x, ctx.bounds
    f, w = bounds.f_max, ctx.robot.weight
    x["grf_x"] = ax = asm.var((n, 4), -f, f)
    x["grf_z"] = asm.var((n, 4), 0.0, f)
    x["abs_grf_x"] = ux = asm.var((n, 4), 0.0, f)
    x_lo, x_hi = ctx.terrain.x_range
    z_lo, z_hi = ctx.terrain.z_range
    x["feet"] = asm.var((n, 2), [x_lo, z_lo], [x_hi, z_hi])  # feet[j]: foothold after flight j
    x["com_takeoff"] = asm.var((n, 2))
    v_lo = np.array([ctx.cfg.takeoff_vx[0], ctx.cfg.takeoff_vz[0]])
    v_hi = np.array([ctx.cfg.takeoff_vx[1], ctx.cfg.takeoff_vz[1]])
    x["vel_takeoff"] = asm.var((n, 2), v_lo, v_hi)
    x["land"] = asm.var((n, 2))
    x["vland"] = asm.var((n, 2))
    r = ctx.robot.workspace.r_max
    n_pts = len(ctx.points)
    p_lo, p_hi = np.full((n_pts, 2), -r), np.full((n_pts, 2), r)
    for idx, pt in enumerate(ctx.points):  # touchdown p must be a valid foot target (action box)
        if pt.jump >= 1 and pt.candidate == 0:
            p_lo[idx] = np.maximum(p_lo[idx], [-bounds.foot_target_x[1], -bounds.foot_target_z[1]])
            p_hi[idx] = np.minimum(p_hi[idx], [-bounds.foot_target_x[0], -bounds.foot_target_z[0]])
    x["p"] = asm.var((n_pts, 2), p_lo, p_hi)
    # Bernstein weights sum to 1: F inside the coefficients' box
    x["F"] = asm.var((n_pts, 2), [-f, 0.0], [f, max(f, w)])
    asm.group = "objective"
    at = (Place.OBJECTIVE,)
    asm.add(at, [(ax.ravel(), 1.0), (ux.ravel(), -1.0)], np.zeros(4 * n))
    asm.add(at, [(ax.ravel(), -1.0), (ux.ravel(), -1.0)], np.zeros(4 * n))


def _quadratic_rows(ctx: ModelContext, perm: np.ndarray):
    """(L, H, m, K) of the quadratic torque rows over the permuted columns, or None."""
    quad, n_cols, n_theta = ctx.quad, ctx.asm.n, ctx.layout.size
    if not quad:
        return None
    n_q = len(quad)
    rows_f = np.array([perm[q[0]] for q in quad])  # (n_q, 2)
    lt = np.array([q[1] for q in quad])  # (n_q, 2, 2)
    # U[q] = Lᵀ F_q as one sparse map
    ri = np.repeat(np.arange(2 * n_q), 2)
    ci = np.repeat(rows_f, 2, axis=0).ravel()
    lmap = sp.csr_matrix((lt.reshape(-1), (ri, ci)), shape=(2 * n_q, n_cols))
    hm = sp.csr_matrix(
        ([q[3] for q in quad], (np.arange(n_q), [perm[q[2]] for q in quad])), shape=(n_q, n_cols)
    )
    km = sp.csr_matrix((np.ones(n_q), (np.arange(n_q), [q[4] for q in quad])), (n_q, n_theta))
    return lmap, hm, np.array([q[3] for q in quad]), km


def _finish(ctx: ModelContext) -> BuiltModel:
    """The program with x = [binaries, continuous], and the model's column indices."""
    asm, n_theta = ctx.asm, ctx.layout.size
    binary = np.concatenate(asm.binary)
    lb, ub = np.concatenate(asm.lb), np.concatenate(asm.ub)
    order = np.concatenate([np.flatnonzero(binary), np.flatnonzero(~binary)])
    perm = np.empty(asm.n, dtype=int)
    perm[order] = np.arange(asm.n)
    nb = int(binary.sum())
    cont = order[nb:]
    a_in, b_in, r_in = asm.matrices(False, n_theta, perm)
    a_eq, b_eq, r_eq = asm.matrices(True, n_theta, perm)
    quad_rows = _quadratic_rows(ctx, perm)
    ts = ctx.robot.stance_time
    c = np.zeros(asm.n)
    c[perm[ctx.x["abs_grf_x"].ravel()]] = ts / 6
    c[perm[ctx.x["grf_z"].ravel()]] = ts / 6
    data = ProgramData(
        nb, lb[cont], ub[cont], c, (a_in, b_in, r_in), (a_eq, b_eq, r_eq), quad_rows, n_theta
    )
    names = ("grf_x", "grf_z", "feet", "com_takeoff", "vel_takeoff", "lambda", "p", "F", "xi")
    cols = {k: (perm[ctx.x[k]] if ctx.x.get(k) is not None else None) for k in names}
    return BuiltModel(
        data=data,
        n_jumps=ctx.n,
        to_goal=ctx.to_goal,
        points=ctx.points,
        slope_groups=ctx.slope_groups,
        layout=ctx.layout,
        cols=cols,
        cells={k: perm[v] for k, v in ctx.cells.items()},
        segment_ids=ctx.segs,
        flight_times=ctx.t_grid,
        rows=asm.row_groups(),
        stats={
            "n_variables": asm.n,
            "n_binaries": nb,
            "n_constraints": a_in.shape[0] + a_eq.shape[0] + len(ctx.quad),
            "n_nonzeros": a_in.nnz + a_eq.nnz,
        },
    )
