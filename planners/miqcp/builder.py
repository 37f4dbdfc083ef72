"""Assembles the MIQCP of the paper (Sec. II) as one matrix model per structure.

Structure = (number of jumps, slope group of the start segment). The rows are assembled in
numpy (sparse COO blocks, no per-row cvxpy expressions) and handed to cvxpy as a handful of
vectorised constraints, ``A x <= b0 + B θ`` and ``A_eq x == b0_eq + B_eq θ`` (plus, for the
quadratic torque model, one vectorised ``Σ (L_d F)² <= ...`` block), so the cvxpy compile takes
tens of milliseconds and a new touchdown state or a relax-and-check round only re-solves. The
same matrices (:class:`ProgramData`) go to HiGHS directly (:mod:`planners.miqcp.highs`).

Everything that changes between solves of one structure is in ONE parameter vector θ (DPP
compile time grows with the number of parameters), and θ enters only right-hand sides:

* ``start_com``, ``start_vel``, ``start_foot`` (6): the touchdown state of jump 0;
* ``hull_off`` (per sample point): 1 switches the sample's workspace rows off (refinement
  candidates that are not yet used);
* ``exact_off`` (per sample point): 1 fixes the sample's cell binaries H at 0, leaving only the
  convex hull of the cells (relax-and-check, issue 3 lesson a); 0 restores the exact cell
  disjunction with its torque rows (the paper's ``n_t`` samples and the final touchdown; the
  refinement candidates have no cells: the planner adds rows of the true Ω and torque there);
* ``kappa`` (per sample point): torque bound scale κ (1 = τ_max; the quadratic model reads it
  as κ²), lowered only by the dense refinement;
* ``shrink`` (per sample point, m): the sample's cells shrink by this much (their rows have
  unit normals), set only by the dense refinement where Ω is left between two exact samples;
* ``start_segment`` (one-hot per terrain segment): the segment of the start's foothold;
* ``segment_off`` (per intermediate foothold and candidate segment): 1 forbids that segment
  (Ξ fixed at 0), so the planner can solve one foothold-segment sequence at a time;
* ``flight_off`` (per jump and flight-time grid point): 1 forbids that flight time (λ fixed at
  0), so the planner can re-solve a round at the flight times it chose (a cheap repair).

Flight (the paper's (12), Sec. II-C): the flight time is chosen from a grid t_1 < … < t_K with
binaries λ_k (Σλ = 1, T = Σλ_k t_k), and the take-off velocity is disaggregated, v = Σ v_k with
λ_k v_lo ≤ v_k ≤ λ_k v_hi, so that v·T = Σ t_k v_k and T² = Σ t_k² λ_k. This is the McCormick
envelope of v·T on the (v box × T grid) cells with T restricted to the grid points, where the
envelope is exact: the landing state is exact and the MILP optimum is the global optimum over
flight times on the grid (no polish stage; see :mod:`planners.miqcp.flight`).

Footholds (the paper's (13)–(14)): Ξ picks the segment; the foothold is disaggregated per
segment (convex hull of the union of the segments, tighter than big-M). The friction cone (15)
of the chosen segment's slope is imposed on the free GRF coefficients with a per-row big-M.

Objective: least GRF impulse, Σ_j (T_st/6)·Σ_i (|a_x,i| + a_z,i) (N s) over the free Bézier
coefficients, linear so the polygon variant is a MILP.

Sample points: per stance, ``n_candidates`` phases (the ``n_t`` samples of the paper and the
refinement candidates between), and the final touchdown. At each point p = CoM - foothold must
lie in Ω of the foothold's slope; F is the GRF there.
"""

from __future__ import annotations

import dataclasses
from dataclasses import dataclass, field
from typing import TYPE_CHECKING

import cvxpy as cp
import numpy as np
import scipy.sparse as sp

from leg_env.action import ActionBounds
from leg_env.robot import GRAVITY, RobotParams
from leg_env.terrain import Terrain
from planners.miqcp.config import PlannerConfig
from planners.miqcp.flight import flight_grid
from planners.miqcp.footholds import friction_rows, standable
from planners.miqcp.stance import stance_matrices
from planners.miqcp.torque import bounding_matrices, polygon_rows
from planners.miqcp.workspace import Workspace, build_workspace

if TYPE_CHECKING:
    from planners.miqcp.highs import HighsProgram

SLOPE_DECIMALS = 9
"""Slopes equal to this many decimals (rad) share cells and torque matrices."""
N_START = 6
"""θ[0:6] = start_com, start_vel, start_foot."""
START_SAMPLE = 0
"""Index of the first stance's touchdown among the sample points: its CoM offset and GRF
(m g up, the fixed first coefficient) are the start's, so it has no cell rows."""
STEP_HEIGHT = 0.02
"""m: ground behind a segment this much higher than its start makes a step down."""


@dataclass(frozen=True)
class SlopeGroup:
    """Cells, torque matrices and friction rows of one distinct terrain slope; ``polygons[d]``
    = (C, c) of the n-gon ``C F <= c`` inscribed in cell d's torque ellipse (polygon model)."""

    slope_rad: float
    workspace: Workspace
    x: np.ndarray
    friction: np.ndarray
    polygons: tuple[tuple[np.ndarray, float], ...]


@dataclass(frozen=True)
class Point:
    """A sample point: stance ``jump`` (``n`` = final touchdown), phase, candidate index."""

    jump: int
    phase: float
    candidate: int
    groups: tuple[int, ...]


@dataclass(frozen=True)
class ProgramData:
    """The assembled program ``min c·x`` s.t. ``A x <= r + B θ``, ``A_eq x == r_eq + B_eq θ``
    (and, for the quadratic torque model, ``Σ (L x)² + H x <= m + K θ`` per torque row) over
    ``x = [binaries, continuous]``: what each copy of a structure's cvxpy problem is made of.

    Attributes:
        n_binaries: leading binary columns of x.
        lb, ub: bounds of the continuous columns.
        c: objective (N s per unit of each column).
        ineq, eq: (A, B, r) of the inequality and equality rows.
        quad: (L, H, m, K) of the quadratic torque rows, or None.
        n_theta: length of θ.
    """

    n_binaries: int
    lb: np.ndarray
    ub: np.ndarray
    c: np.ndarray
    ineq: tuple[sp.csr_matrix, sp.csr_matrix, np.ndarray]
    eq: tuple[sp.csr_matrix, sp.csr_matrix, np.ndarray]
    quad: tuple[sp.csr_matrix, sp.csr_matrix, np.ndarray, sp.csr_matrix] | None
    n_theta: int

    def satisfies(
        self, x: np.ndarray, theta: np.ndarray, extra: tuple[sp.csr_matrix, np.ndarray], tol: float
    ) -> bool:
        """Whether ``x`` meets every row at ``θ`` and the ``extra`` rows (A, u), ``A x <= u``,
        within ``tol`` (x's bounds and integrality are the solver's, unchanged by θ)."""
        (a_in, b_in, r_in), (a_eq, b_eq, r_eq) = self.ineq, self.eq
        ok = np.all(a_in @ x <= r_in + b_in @ theta + tol)
        ok &= np.all(np.abs(a_eq @ x - r_eq - b_eq @ theta) <= tol)
        ok &= np.all(extra[0] @ x <= extra[1] + tol)
        if self.quad is not None:
            lmap, hm, m_q, km = self.quad
            u = (lmap @ x).reshape(len(m_q), 2)
            ok &= np.all((u**2).sum(axis=1) + hm @ x <= m_q + km @ theta + tol)
        return bool(ok)

    def problem(self) -> tuple[cp.Problem, cp.Parameter, cp.Variable, cp.Variable]:
        """A new cvxpy problem of this program (uncompiled), its θ and its x blocks."""
        x_bin = cp.Variable(self.n_binaries, boolean=True, name="binaries")
        x_cont = cp.Variable(len(self.lb), name="continuous", bounds=[self.lb, self.ub])
        x = cp.hstack([x_bin, x_cont])
        theta = cp.Parameter(self.n_theta, name="theta")
        (a_in, b_in, r_in), (a_eq, b_eq, r_eq) = self.ineq, self.eq
        cons = [a_in @ x <= r_in + b_in @ theta, a_eq @ x == r_eq + b_eq @ theta]
        if self.quad is not None:
            lmap, hm, m_q, km = self.quad
            u = cp.reshape(lmap @ x, (len(m_q), 2), order="C")
            cons.append(cp.sum(cp.square(u), axis=1) + hm @ x <= m_q + km @ theta)
        prob = cp.Problem(cp.Minimize(self.c @ x), cons)
        if not prob.is_dcp(dpp=True):
            raise RuntimeError("planner model is not DPP; it would be recompiled on every solve")
        return prob, theta, x_bin, x_cont


@dataclass
class BuiltModel:
    """A built structure: its program, the cvxpy problem, θ, and column indices of the named
    variables.

    ``cols[name]`` are indices into the stacked vector ``x = [binaries, continuous]`` whose
    value after a solve is :meth:`values`; ``cells[sample, group]`` those of the sample's cell
    binaries H for the cells of that slope group (in the group's cell order).
    """

    problem: cp.Problem
    n_jumps: int
    to_goal: bool
    points: list[Point]
    groups: list[SlopeGroup]
    theta: cp.Parameter
    theta_slices: dict[str, slice]
    cols: dict[str, np.ndarray]
    cells: dict[tuple[int, int], np.ndarray]
    x_bin: cp.Variable
    x_cont: cp.Variable
    segment_ids: list[int]
    flight_times: np.ndarray
    n_binaries: int
    data: ProgramData
    build_time_s: float = 0.0
    stats: dict[str, int] = field(default_factory=dict)
    highs: HighsProgram | None = None
    objective: float | None = None
    solution: np.ndarray | None = None

    def copy(self) -> BuiltModel:
        """Another problem of the same program (for a parallel worker: a model holds one θ
        and one solution), without assembling it again."""
        prob, theta, x_bin, x_cont = self.data.problem()
        return dataclasses.replace(
            self, problem=prob, theta=theta, x_bin=x_bin, x_cont=x_cont, highs=None,
            objective=None, solution=None,
        )  # fmt: skip

    def values(self) -> np.ndarray:
        """The stacked solution vector of the last solve (see :func:`solvers.solve`)."""
        if self.solution is None:
            raise RuntimeError("the model has no solution")
        return self.solution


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
        polygons = tuple(polygon_rows(xd, cfg.polygon_sides) for xd in x)
        groups.append(SlopeGroup(slope, ws, x, friction_rows(slope, robot.friction), polygons))
    return groups


def _box_corners(lo: np.ndarray, hi: np.ndarray) -> np.ndarray:
    return np.array([[a, b] for a in (lo[0], hi[0]) for b in (lo[1], hi[1])])


class _Assembly:
    """Columns (bounds, integrality) and sparse rows ``A x (<=|==) b0 + B θ``."""

    def __init__(self) -> None:
        self.lb: list[np.ndarray] = []
        self.ub: list[np.ndarray] = []
        self.binary: list[np.ndarray] = []
        self.n = 0
        # per sense (eq?): row/col/coef of A, row/col/coef of B, row count; and the rhs pieces
        self.rows = {True: [[], [], [], [], [], [], 0], False: [[], [], [], [], [], [], 0]}
        self.rhs: dict[bool, list[np.ndarray]] = {True: [], False: []}

    def var(self, shape, lb=-np.inf, ub=np.inf, binary: bool = False) -> np.ndarray:
        shape = (shape,) if isinstance(shape, int) else tuple(shape)
        size = int(np.prod(shape))
        idx = np.arange(self.n, self.n + size).reshape(shape)
        self.n += size
        self.lb.append(np.broadcast_to(np.asarray(lb, float), shape).ravel().copy())
        self.ub.append(np.broadcast_to(np.asarray(ub, float), shape).ravel().copy())
        self.binary.append(np.full(size, binary))
        return idx

    def add(self, terms, rhs, theta_terms=(), eq: bool = False) -> None:
        """Rows r = 0..R-1: Σ coef[r]·x[col[r]] (<= or ==) rhs[r] + Σ coef[r]·θ[idx[r]].

        ``terms`` and ``theta_terms`` are (indices, coefficients) pairs, each of shape (R,) or
        (R, K) (coefficients broadcast against indices).
        """
        rhs = np.atleast_1d(np.asarray(rhs, float))
        block = self.rows[eq]
        r0 = block[6]
        n_rows = len(rhs)
        for k, items in ((0, terms), (3, theta_terms)):
            for cols, coef in items:
                cols = np.asarray(cols)
                if cols.ndim == 1:
                    cols = cols[:, None]
                coef = np.asarray(coef, float)
                coef = np.broadcast_to(coef[:, None] if coef.ndim == 1 else coef, cols.shape)
                rr = np.broadcast_to(np.arange(r0, r0 + n_rows)[:, None], cols.shape)
                block[k].append(rr.ravel())
                block[k + 1].append(cols.ravel())
                block[k + 2].append(coef.ravel())
        block[6] = r0 + n_rows
        self.rhs[eq].append(rhs)

    def matrices(self, eq: bool, n_theta: int, perm: np.ndarray):
        block = self.rows[eq]
        m = block[6]
        cat = lambda a: np.concatenate(a) if a else np.zeros(0)  # noqa: E731
        a = sp.csr_matrix(
            (cat(block[2]), (cat(block[0]).astype(int), perm[cat(block[1]).astype(int)])),
            shape=(m, self.n),
        )
        b = sp.csr_matrix(
            (cat(block[5]), (cat(block[3]).astype(int), cat(block[4]).astype(int))),
            shape=(m, n_theta),
        )
        rhs = cat(self.rhs[eq])
        return a, b, rhs


def _step_down(terrain: Terrain, index: int, cfg: PlannerConfig) -> bool:
    """Whether higher ground lies within ``step_margin`` behind segment ``index``'s start."""
    seg = terrain.segments[index]
    near = [s for s in terrain.segments[:index] if s.x1 > seg.x0 - cfg.step_margin]
    return any(max(s.z0, s.z1) > seg.z0 + STEP_HEIGHT for s in near)


def _step_up(terrain: Terrain, index: int) -> bool:
    """Whether segment ``index + 1`` starts where segment ``index`` ends, with a wall up."""
    segs = terrain.segments
    if not 0 <= index < len(segs) - 1:
        return False
    low, high = segs[index], segs[index + 1]
    return low.x1 == high.x0 and high.z0 > low.z1 + STEP_HEIGHT


def _landing_lower_x(terrain: Terrain, index: int, cfg: PlannerConfig) -> float:
    """Smallest foothold x on segment ``index``: ``edge_margin`` past its start, or
    ``step_margin`` where higher ground lies just behind it (a step down: the knee, which
    trails the foot, lands clear of the edge), or ``step_up_margin`` where it starts with a
    wall up from the segment it touches (the swinging foot clears the corner)."""
    seg = terrain.segments[index]
    if _step_down(terrain, index, cfg):
        return seg.x0 + cfg.step_margin
    if _step_up(terrain, index - 1):
        return seg.x0 + cfg.step_up_margin
    return seg.x0 + cfg.edge_margin


def _landing_upper_x(terrain: Terrain, index: int, cfg: PlannerConfig) -> float:
    """Largest intermediate foothold x on segment ``index``: ``edge_margin`` before its end,
    or ``riser_margin`` where a step up starts there (the next jump's foot lifts clear of its
    wall before swinging forward)."""
    seg = terrain.segments[index]
    return seg.x1 - (cfg.riser_margin if _step_up(terrain, index) else cfg.edge_margin)


def goal_footholds(terrain: Terrain, cfg: PlannerConfig) -> tuple[float, float]:
    """The x interval (m) of the goal where a plan's last foothold may go: the goal interval
    from the smallest foothold x of its segment on (past a step down that is ``step_margin``,
    so this part can be much shorter than the goal). Empty (lower > upper) when none may."""
    return (
        max(terrain.goal[0], _landing_lower_x(terrain, terrain.goal_segment, cfg)),
        terrain.goal[1],
    )


def _between_height(terrain: Terrain, a: int, b: int) -> float | None:
    """Highest ground a flight from segment ``a`` to a later segment ``b`` passes over: the
    far end of ``a`` (the trailing knee leaves over it), the segments strictly between and
    the near end of ``b``; None when ``b`` is not after ``a``."""
    if b <= a:
        return None
    segs = terrain.segments
    zs = [segs[a].z1] + [max(segs[i].z0, segs[i].z1) for i in range(a + 1, b)] + [segs[b].z0]
    return max(zs)


def _flight_clearance(asm, terrain, cfg, segs, last, n, xi, lam, vk, com_to, t_grid, start_th):
    """CoM height at the clearance fractions α of flight j ≥ (ground flown over) + clearance.

    z(αT) = z_to + α Σ t_k v_z,k − (g α²/2) Σ t_k² λ_k is linear in the disaggregated flight
    variables, so each (take-off segment a, landing segment b) pair is one big-M row per α,
    active when Ξ (or, for the first jump, the start segment in θ) picks a and b. M is the
    largest violation any state in the variable boxes can have. ``last``: the segments the last
    flight may land on (the goal's; none for a take-off model).
    """
    if not cfg.flight_clearance:
        return
    g = GRAVITY
    z_lo = terrain.z_range[0]
    t_max = cfg.flight_time[1]
    z_floor = z_lo - 2 * (abs(cfg.takeoff_vz[0]) * t_max + g * t_max**2 / 2)
    n_all = len(terrain.segments)
    for j in range(n):
        lands = list(last) if j == n - 1 else list(segs)
        takes = list(range(n_all)) if j == 0 else list(segs)
        for a in takes:
            for b in lands:
                height = _between_height(terrain, a, b)
                if height is None:
                    continue
                for alpha, h in zip(cfg.clearance_fractions, cfg.flight_clearance, strict=True):
                    big = height + h - z_floor
                    terms = [
                        (com_to[j, 1:2], -1.0),
                        (vk[j, 1][None, :], -alpha * t_grid[None, :]),
                        (lam[j][None, :], g * alpha**2 / 2 * t_grid[None, :] ** 2),
                    ]
                    rhs = -(height + h)
                    theta_terms = []
                    if j == 0:
                        rhs += big
                        theta_terms.append((start_th[a : a + 1], -big))
                    else:
                        terms.append((xi[j - 1, segs.index(a) : segs.index(a) + 1], big))
                        rhs += big
                    if j < n - 1:
                        terms.append((xi[j, segs.index(b) : segs.index(b) + 1], big))
                        rhs += big
                    asm.add(terms, [rhs], theta_terms)


def build_model(
    robot: RobotParams,
    terrain: Terrain,
    cfg: PlannerConfig,
    bounds: ActionBounds,
    groups: list[SlopeGroup],
    n_jumps: int,
    start_group: int,
    to_goal: bool = True,
) -> BuiltModel:
    """Build the program (and its cvxpy problem) for ``n_jumps`` jumps from a segment of
    ``start_group``'s slope.

    ``to_goal=False`` builds the **take-off model** (one jump only): the first stance and its
    flight with every row of the landing left out (goal, landing speed, clearance, the final
    touchdown's Ω), so the first jump of any plan from the same start is a point of it. When
    it has none, no number of jumps has a plan from that start."""
    if not to_goal and n_jumps != 1:
        raise ValueError(f"n_jumps: a take-off model has 1 jump, found {n_jumps}")
    n = n_jumps
    m, w, g = robot.mass, robot.weight, GRAVITY
    ts = robot.stance_time
    st = stance_matrices(ts, np.linspace(0, 1, cfg.n_candidates(n)))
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
    th_sl = {
        "start": slice(0, N_START),
        "hull_off": slice(N_START, N_START + n_pts),
        "exact_off": slice(N_START + n_pts, N_START + 2 * n_pts),
        "kappa": slice(N_START + 2 * n_pts, N_START + 3 * n_pts),
        "shrink": slice(N_START + 3 * n_pts, N_START + 4 * n_pts),
    }
    n_theta = N_START + 4 * n_pts
    t_grid = flight_grid(cfg)
    n_k = len(t_grid)
    n_seg = len(terrain.segments)
    th_sl["start_segment"] = slice(n_theta, n_theta + n_seg)  # one-hot: the start's segment
    n_theta += n_seg
    n_off = (n - 1) * len(segs)
    th_sl["segment_off"] = slice(n_theta, n_theta + n_off)  # 1 forbids Ξ[j, s]
    n_theta += n_off
    th_sl["flight_off"] = slice(n_theta, n_theta + n * n_k)  # 1 forbids λ[j, k]
    flight_off = np.arange(n_theta, n_theta + n * n_k).reshape(n, n_k)
    n_theta += n * n_k
    hull_off = np.arange(n_theta)[th_sl["hull_off"]]
    exact_off = np.arange(n_theta)[th_sl["exact_off"]]
    kappa = np.arange(n_theta)[th_sl["kappa"]]
    shrink = np.arange(n_theta)[th_sl["shrink"]]

    asm = _Assembly()
    f = bounds.f_max
    ax = asm.var((n, 4), -f, f)
    az = asm.var((n, 4), 0.0, f)
    ux = asm.var((n, 4), 0.0, f)
    x_lo, x_hi = terrain.x_range
    z_lo, z_hi = terrain.z_range
    feet = asm.var((n, 2), [x_lo, z_lo], [x_hi, z_hi])  # feet[j]: foothold after flight j
    com_to = asm.var((n, 2))
    v_lo = np.array([cfg.takeoff_vx[0], cfg.takeoff_vz[0]])
    v_hi = np.array([cfg.takeoff_vx[1], cfg.takeoff_vz[1]])
    vel_to = asm.var((n, 2), v_lo, v_hi)
    land = asm.var((n, 2))
    vland = asm.var((n, 2))
    r = robot.workspace.r_max
    p_lo = np.full((n_pts, 2), -r)
    p_hi = np.full((n_pts, 2), r)
    for idx, pt in enumerate(points):  # touchdown p must be a valid foot target (action box)
        if pt.jump >= 1 and pt.candidate == 0:
            p_lo[idx] = np.maximum(p_lo[idx], [-bounds.foot_target_x[1], -bounds.foot_target_z[1]])
            p_hi[idx] = np.minimum(p_hi[idx], [-bounds.foot_target_x[0], -bounds.foot_target_z[0]])
    pts = asm.var((n_pts, 2), p_lo, p_hi)
    f_lo, f_hi = np.array([-f, 0.0]), np.array([f, max(f, w)])
    frc = asm.var((n_pts, 2), f_lo, f_hi)  # Bernstein weights sum to 1: F inside the coeff box

    one = np.ones(1)
    # |a_x|
    asm.add([(ax.ravel(), 1.0), (ux.ravel(), -1.0)], np.zeros(4 * n))
    asm.add([(ax.ravel(), -1.0), (ux.ravel(), -1.0)], np.zeros(4 * n))

    # flight-time grid with disaggregated take-off velocity (exact at the grid points)
    lam = asm.var((n, n_k), 0.0, 1.0, binary=True)
    vk = asm.var(
        (n, 2, n_k), np.minimum(v_lo, 0)[None, :, None], np.maximum(v_hi, 0)[None, :, None]
    )
    for j in range(n):
        asm.add([(lam[j][None, :], 1.0)], one, eq=True)
        asm.add([(lam[j], 1.0)], np.ones(n_k), [(flight_off[j], -1.0)])
        for a in range(2):
            asm.add([(vk[j, a][None, :], 1.0), (vel_to[j, a : a + 1], -1.0)], [0.0], eq=True)
            asm.add([(vk[j, a], -1.0), (lam[j], v_lo[a])], np.zeros(n_k))
            asm.add([(vk[j, a], 1.0), (lam[j], -v_hi[a])], np.zeros(n_k))
        # landing = take-off + Σ t_k v_k - [0, g/2 Σ t_k² λ_k]
        asm.add(
            [(land[j, 0:1], 1.0), (com_to[j, 0:1], -1.0), (vk[j, 0][None, :], -t_grid[None, :])],
            [0.0],
            eq=True,
        )
        asm.add(
            [
                (land[j, 1:2], 1.0),
                (com_to[j, 1:2], -1.0),
                (vk[j, 1][None, :], -t_grid[None, :]),
                (lam[j][None, :], g / 2 * t_grid[None, :] ** 2),
            ],
            [0.0],
            eq=True,
        )
        asm.add([(vland[j, 0:1], 1.0), (vel_to[j, 0:1], -1.0)], [0.0], eq=True)
        asm.add(
            [(vland[j, 1:2], 1.0), (vel_to[j, 1:2], -1.0), (lam[j][None, :], g * t_grid[None, :])],
            [0.0],
            eq=True,
        )

    # the swing: the foot moves from its take-off place to its landing place (relative to the
    # CoM) at most swing_speed·T_flt per axis, so a plan leaves the leg time to get there
    for j in range(n):
        for a in range(2):
            for sign in (1.0, -1.0):
                terms = [
                    (feet[j, a : a + 1], sign),
                    (land[j, a : a + 1], -sign),
                    (com_to[j, a : a + 1], sign),
                    (lam[j][None, :], -cfg.swing_speed * t_grid[None, :]),
                ]
                if j == 0:
                    asm.add(terms, [0.0], [(np.array([4 + a]), sign)])
                else:
                    asm.add([*terms, (feet[j - 1, a : a + 1], -sign)], [0.0])

    # foothold choice Ξ for the intermediate footholds, disaggregated per segment
    n_bin = n * n_k
    xi = None
    if n > 1:
        xi = asm.var((n - 1, len(segs)), 0.0, 1.0, binary=True)
        n_bin += xi.size
        fx = asm.var((n - 1, len(segs)), min(x_lo, 0.0), max(x_hi, 0.0))
        lo_s = np.array([_landing_lower_x(terrain, i, cfg) for i in segs])
        hi_s = np.array([_landing_upper_x(terrain, i, cfg) for i in segs])
        slope_s = np.array([terrain.segments[i].slope for i in segs])
        off_s = np.array([terrain.segments[i].offset for i in segs])
        seg_off = np.arange(n_theta)[th_sl["segment_off"]].reshape(n - 1, len(segs))
        for j in range(n - 1):
            asm.add([(xi[j][None, :], 1.0)], one, eq=True)
            asm.add([(xi[j], 1.0)], np.ones(len(segs)), [(seg_off[j], -1.0)])
            asm.add([(fx[j], -1.0), (xi[j], lo_s)], np.zeros(len(segs)))
            asm.add([(fx[j], 1.0), (xi[j], -hi_s)], np.zeros(len(segs)))
            asm.add([(feet[j, 0:1], 1.0), (fx[j][None, :], -1.0)], [0.0], eq=True)
            asm.add(
                [(feet[j, 1:2], 1.0), (fx[j][None, :], -slope_s[None, :]),
                 (xi[j][None, :], -off_s[None, :])],
                [0.0],
                eq=True,
            )  # fmt: skip
    if to_goal:  # last foothold: in the goal interval on the goal segment
        goal = terrain.segments[goal_seg]
        goal_lo, goal_hi = goal_footholds(terrain, cfg)
        asm.add([(feet[n - 1, 0:1], -1.0)], [-goal_lo])
        asm.add([(feet[n - 1, 0:1], 1.0)], [goal_hi])
        asm.add([(feet[n - 1, 1:2], 1.0), (feet[n - 1, 0:1], -goal.slope)], [goal.offset], eq=True)
    # touchdown onto a step-down segment: the CoM lands past the edge (big-M free: Ξ picks
    # one bound per intermediate landing; the lowest landing any state reaches elsewhere)
    lowest = x_lo - r

    def com_bound(i: int) -> float:
        seg = terrain.segments[i]
        return seg.x0 + cfg.step_down_com_margin if _step_down(terrain, i, cfg) else lowest

    for j in range(n - 1):
        b_s = np.array([com_bound(i) for i in segs])
        if (b_s > lowest).any():
            asm.add([(land[j, 0:1], -1.0), (xi[j][None, :], b_s[None, :])], [0.0])
    if to_goal:
        # every touchdown comes down onto the ground (see PlannerConfig.landing_descent)
        for j in range(n):
            asm.add([(vland[j, 1:2], 1.0)], [-cfg.landing_descent])
        if com_bound(goal_seg) > lowest:
            asm.add([(land[n - 1, 0:1], -1.0)], [-com_bound(goal_seg)])
        # the final landing must be one the robot can stand up from: bounded speed
        vx_max, vz_max = cfg.final_landing_speed
        asm.add([(vland[n - 1, 0:1], 1.0)], [vx_max])
        asm.add([(vland[n - 1, 0:1], -1.0)], [vx_max])
        asm.add([(vland[n - 1, 1:2], -1.0)], [vz_max])

    _flight_clearance(
        asm,
        terrain,
        cfg,
        segs,
        [goal_seg] if to_goal else [],
        n,
        xi,
        lam,
        vk,
        com_to,
        t_grid,
        np.arange(n_theta)[th_sl["start_segment"]],
    )

    def sel_terms(j: int, grp: int):
        """Σ Ξ over the segments of slope group ``grp`` at stance j (None: always 1)."""
        if j == 0 or len(mid_groups) == 1:
            return None
        cols = [xi[j - 1, i] for i, s in enumerate(segs) if seg_group[s] == grp]
        return np.array(cols)

    # stance dynamics (exact linear maps of the GRF coefficients)
    pe, ve = st.position[-1], st.velocity_end
    for j in range(n):
        if j == 0:
            com0 = ("th", np.array([0, 1]))
            v0 = ("th", np.array([2, 3]))
            foot = ("th", np.array([4, 5]))
        else:
            com0, v0, foot = ("x", land[j - 1]), ("x", vland[j - 1]), ("x", feet[j - 1])

        def row(lhs, src_terms, rhs, a):
            """lhs_terms + Σ sign·src[a] (moved to the side where it belongs) == rhs."""
            xt, tt = list(lhs), []
            for (kind, idx), coef in src_terms:
                if kind == "x":
                    xt.append((idx[a : a + 1], -coef))
                else:
                    tt.append((idx[a : a + 1], coef))
            asm.add(xt, [rhs], tt, eq=True)

        coef_free = (ax[j], az[j])
        for a in range(2):
            c0 = 0.0 if a == 0 else w
            grav = 0.0 if a == 0 else 1.0
            row(
                [(com_to[j, a : a + 1], 1.0), (coef_free[a][None, :], -pe[None, 1:5] / m)],
                [(com0, 1.0), (v0, ts)],
                pe[0] * c0 / m - grav * g * ts**2 / 2,
                a,
            )
            row(
                [(vel_to[j, a : a + 1], 1.0), (coef_free[a][None, :], -ve[None, 1:5] / m)],
                [(v0, 1.0)],
                ve[0] * c0 / m - grav * g * ts,
                a,
            )
            for idx, pt in enumerate(points):
                if pt.jump != j:
                    continue
                k, s = pt.candidate, pt.phase
                row(
                    [
                        (pts[idx, a : a + 1], 1.0),
                        (coef_free[a][None, :], -st.position[None, k, 1:5] / m),
                    ],
                    [(com0, 1.0), (foot, -1.0), (v0, ts * s)],
                    st.position[k, 0] * c0 / m - grav * g * (ts * s) ** 2 / 2,
                    a,
                )
                asm.add(
                    [(frc[idx, a : a + 1], 1.0), (coef_free[a][None, :], -st.force[None, k, 1:5])],
                    [st.force[k, 0] * c0],
                    eq=True,
                )
        # friction cone of the foothold's slope on the free coefficients (Bézier hull property)
        for grp in (start_group,) if j == 0 else mid_groups:
            rr = groups[grp].friction  # (3, 2)
            sel = sel_terms(j, grp)
            for i in range(4):
                t_i = [
                    (ax[j, i : i + 1].repeat(3), rr[:, 0]),
                    (az[j, i : i + 1].repeat(3), rr[:, 1]),
                ]
                # normal force ≥ min_normal_force on the inner coefficients (1–3): a GRF that
                # dips to zero mid-stance lets the foot lift off and slide before the push
                rhs = np.array([0.0, 0.0, -cfg.min_normal_force if i < 3 else 0.0])
                if sel is None:
                    asm.add(t_i, rhs)
                else:
                    big = np.abs(rr) @ np.array([f, f])
                    asm.add([*t_i, (np.repeat(sel[None, :], 3, 0), big[:, None])], big + rhs)
    # final touchdown: p = landing - foothold, F = (0, m g)
    fin = n_pts - 1
    for a in range(2):
        asm.add(
            [
                (pts[fin, a : a + 1], 1.0),
                (land[n - 1, a : a + 1], -1.0),
                (feet[n - 1, a : a + 1], 1.0),
            ],
            [0.0],
            eq=True,
        )
    asm.add([(frc[fin], 1.0)], np.array([0.0, w]), eq=True)

    # workspace cells and torque
    quad = []
    cells: dict[tuple[int, int], np.ndarray] = {}  # (sample, slope group) -> its binaries H
    union = np.concatenate([gr.workspace.vertices for gr in groups])
    box = _box_corners(np.array([-r, -r]), np.array([r, r]))
    fbox = _box_corners(f_lo, f_hi)
    refinement = cfg.refinement(n)
    for idx, pt in enumerate(points):
        if idx == START_SAMPLE:
            continue  # p and F are θ's start state: the planner checks them (Ω, true torque)
        if idx == fin and not to_goal:
            continue  # a take-off model's landing: no rows
        p, force = pts[idx], frc[idx]
        candidate = pt.jump < n and pt.candidate % refinement != 0
        for grp in pt.groups:
            sel = sel_terms(pt.jump, grp) if pt.jump < n else None
            ws = groups[grp].workspace
            a_h, b_h = ws.hull_a, ws.hull_b
            m_u = np.maximum((union @ a_h.T - b_h).max(axis=0), 0.0)
            m_box = np.maximum((box @ a_h.T - b_h).max(axis=0), 0.0)
            nh = len(b_h)
            terms = [(np.repeat(p[None, :], nh, 0), a_h)]
            rhs = b_h.copy()
            if sel is not None:
                terms.append((np.repeat(sel[None, :], nh, 0), m_u[:, None]))
                rhs = rhs + m_u
            asm.add(terms, rhs, [(np.full(nh, hull_off[idx]), m_box)])
            if candidate:
                continue  # Ω and torque: the planner's rows of the true model, added per solve
            # exact disjunction: H fixed at 0 while exact_off = 1
            nd = len(ws.cells)
            h = asm.var(nd, 0.0, 1.0, binary=True)
            cells[idx, grp] = h
            n_bin += nd
            asm.add([(h, 1.0)], np.ones(nd), [(np.full(nd, exact_off[idx]), -1.0)])
            s_terms = [(h[None, :], 1.0)]
            if sel is not None:
                s_terms.append((sel[None, :], -1.0))
                s_rhs = 0.0
            else:
                s_rhs = 1.0
            asm.add(s_terms, [s_rhs])
            asm.add([(c, -v) for c, v in s_terms], [-s_rhs], [(exact_off[idx : idx + 1], 1.0)])
            for d, cell in enumerate(ws.cells):
                nr = len(cell.b)
                m_in = np.maximum((union @ cell.a.T - cell.b).max(axis=0), 0.0)
                m_bx = np.maximum((box @ cell.a.T - cell.b).max(axis=0), 0.0)
                asm.add(
                    [(np.repeat(p[None, :], nr, 0), cell.a), (np.full(nr, h[d]), m_in)],
                    cell.b + m_in,
                    [
                        (np.full(nr, hull_off[idx]), np.maximum(m_bx - m_in, 0.0)),
                        (np.full(nr, shrink[idx]), -1.0),
                    ],
                )
                xd = groups[grp].x[d]
                if cfg.torque_model == "polygon":
                    c_mat, c0 = groups[grp].polygons[d]
                    m_f = np.maximum((fbox @ c_mat.T).max(axis=0), 0.0)
                    ns = len(c_mat)
                    asm.add(
                        [(np.repeat(force[None, :], ns, 0), c_mat), (np.full(ns, h[d]), m_f)],
                        m_f,
                        [(np.full(ns, kappa[idx]), c0)],
                    )
                else:
                    m_q = float(max(c @ xd @ c for c in fbox))
                    quad.append((force, np.linalg.cholesky(xd).T, h[d], m_q, kappa[idx]))

    # x = [binaries, continuous]
    binary = np.concatenate(asm.binary)
    lb, ub = np.concatenate(asm.lb), np.concatenate(asm.ub)
    order = np.concatenate([np.flatnonzero(binary), np.flatnonzero(~binary)])
    perm = np.empty(asm.n, dtype=int)
    perm[order] = np.arange(asm.n)
    nb = int(binary.sum())
    cont = order[nb:]
    a_in, b_in, r_in = asm.matrices(False, n_theta, perm)
    a_eq, b_eq, r_eq = asm.matrices(True, n_theta, perm)
    quad_rows = None
    if quad:
        n_q = len(quad)
        rows_f = np.array([perm[q[0]] for q in quad])  # (n_q, 2)
        lt = np.array([q[1] for q in quad])  # (n_q, 2, 2)
        # U[q] = Lᵀ F_q as one sparse map
        ri = np.repeat(np.arange(2 * n_q), 2)
        ci = np.repeat(rows_f, 2, axis=0).ravel()
        lmap = sp.csr_matrix((lt.reshape(-1), (ri, ci)), shape=(2 * n_q, asm.n))
        hm = sp.csr_matrix(
            ([q[3] for q in quad], (np.arange(n_q), [perm[q[2]] for q in quad])),
            shape=(n_q, asm.n),
        )
        km = sp.csr_matrix((np.ones(n_q), (np.arange(n_q), [q[4] for q in quad])), (n_q, n_theta))
        quad_rows = (lmap, hm, np.array([q[3] for q in quad]), km)
    c = np.zeros(asm.n)
    c[perm[ux.ravel()]] = ts / 6
    c[perm[az.ravel()]] = ts / 6
    data = ProgramData(
        nb, lb[cont], ub[cont], c, (a_in, b_in, r_in), (a_eq, b_eq, r_eq), quad_rows, n_theta
    )
    prob, theta, x_bin, x_cont = data.problem()
    cols = {
        "grf_x": ax, "grf_z": az, "feet": feet, "com_takeoff": com_to, "vel_takeoff": vel_to,
        "lambda": lam, "p": pts, "F": frc, "xi": xi,
    }  # fmt: skip
    cols = {k: (perm[v] if v is not None else None) for k, v in cols.items()}
    cells = {k: perm[v] for k, v in cells.items()}
    return BuiltModel(
        problem=prob,
        n_jumps=n,
        to_goal=to_goal,
        points=points,
        groups=groups,
        theta=theta,
        theta_slices=th_sl,
        cols=cols,
        cells=cells,
        x_bin=x_bin,
        x_cont=x_cont,
        segment_ids=segs,
        flight_times=t_grid,
        n_binaries=n_bin,
        data=data,
        stats={
            "n_variables": asm.n,
            "n_binaries": nb,
            "n_constraints": a_in.shape[0] + a_eq.shape[0] + len(quad),
            "n_nonzeros": a_in.nnz + a_eq.nnz,
        },
    )
