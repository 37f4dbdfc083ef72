"""What a built model is: the program in matrix form, its sample points, slope groups and
column indices. Built once per structure (jumps, start slope, to the goal or not) by
:mod:`planners.miqcp.builder` and never changed afterwards; the solver's state (θ, the last
solution) lives in :class:`planners.miqcp.session.SolverSession`.

The program is ``min c·x`` s.t. ``A x <= r + B θ``, ``A_eq x == r_eq + B_eq θ`` (and, for the
quadratic torque model, ``Σ (L x)² + H x <= m + K θ`` per torque row), over ``x = [binaries,
continuous]``; θ (:mod:`planners.miqcp.theta`) enters only right-hand sides.
"""

from __future__ import annotations

import dataclasses
from dataclasses import dataclass, field

import cvxpy as cp
import numpy as np
import scipy.sparse as sp

from leg_env.robot import RobotParams
from leg_env.terrain import Terrain
from planners.miqcp.config import PlannerConfig
from planners.miqcp.footholds import friction_rows
from planners.miqcp.theta import ThetaLayout
from planners.miqcp.torque import bounding_matrices, polygon_rows
from planners.miqcp.workspace import Workspace, build_workspace

SLOPE_DECIMALS = 9
"""Slopes equal to this many decimals (rad) share cells and torque matrices."""
START_SAMPLE = 0
"""Index of the first stance's touchdown among the sample points: its CoM offset and GRF
(m g up, the fixed first coefficient) are the start's, so it has no cell rows."""


@dataclass(frozen=True)
class SlopeGroup:
    """Cells, torque matrices and friction rows of one distinct terrain slope; ``polygons[d]``
    = (C, c) of the n-gon ``C F <= c`` inscribed in cell d's torque ellipse (polygon model)."""

    slope_rad: float
    workspace: Workspace
    x: np.ndarray
    friction: np.ndarray
    polygons: tuple[tuple[np.ndarray, float], ...]


def slope_index(terrain: Terrain) -> dict[float, int]:
    """Rounded slope (rad) → slope-group index, over the terrain's segments in order."""
    out: dict[float, int] = {}
    for seg in terrain.segments:
        out.setdefault(round(seg.angle, SLOPE_DECIMALS), len(out))
    return out


def make_slope_groups(robot: RobotParams, terrain: Terrain, cfg: PlannerConfig) -> list[SlopeGroup]:
    """The cells (Ω split by ``n_r`` × ``n_theta``), torque ellipses and friction rows of each
    distinct slope of ``terrain``, in :func:`slope_index`'s order."""
    groups = []
    for slope in slope_index(terrain):
        ws = build_workspace(robot, slope, cfg.n_r, cfg.n_theta)
        x = bounding_matrices(robot, ws, cfg.n_r, cfg.n_theta, cfg.sdp_points)
        polygons = tuple(polygon_rows(xd, cfg.polygon_sides) for xd in x)
        groups.append(SlopeGroup(slope, ws, x, friction_rows(slope, robot.friction), polygons))
    return groups


@dataclass(frozen=True)
class Point:
    """A sample point: stance ``jump`` (``n`` = final touchdown), phase, candidate index, and
    the slope groups its foothold may have."""

    jump: int
    phase: float
    candidate: int
    slope_groups: tuple[int, ...]

    def is_candidate(self, n_jumps: int, refinement: int) -> bool:
        """Whether this is a refinement candidate (no cells; rows of the true model are added
        where it is used), not one of the paper's samples: a stance phase between every
        ``refinement``-th."""
        return self.jump < n_jumps and self.candidate % refinement != 0


@dataclass(frozen=True)
class ProgramData:
    """The assembled program (see the module docstring).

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

    @property
    def n_columns(self) -> int:
        return self.n_binaries + len(self.lb)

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

    def without_rows(self, ineq: np.ndarray, eq: np.ndarray) -> ProgramData:
        """This program without the inequality rows ``ineq`` and equality rows ``eq``."""

        def keep(block, drop):
            mask = np.ones(block[0].shape[0], bool)
            mask[drop] = False
            return tuple(part[mask] for part in block)

        return dataclasses.replace(self, ineq=keep(self.ineq, ineq), eq=keep(self.eq, eq))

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


@dataclass(frozen=True)
class BuiltModel:
    """A built structure.

    ``cols[name]`` are indices into the stacked ``x = [binaries, continuous]`` of the named
    variables; ``cells[sample, group]`` those of the sample's cell binaries H for the cells of
    that slope group (in the group's cell order); ``rows[group]`` the (inequality, equality)
    row indices each constraint group added, so a diagnosis can name the group.
    """

    data: ProgramData
    n_jumps: int
    to_goal: bool
    points: list[Point]
    slope_groups: list[SlopeGroup]
    layout: ThetaLayout
    cols: dict[str, np.ndarray | None]
    cells: dict[tuple[int, int], np.ndarray]
    segment_ids: list[int]
    flight_times: np.ndarray
    rows: dict[str, tuple[np.ndarray, np.ndarray]] = field(default_factory=dict)
    stats: dict[str, int] = field(default_factory=dict)

    @property
    def name(self) -> str:
        """The model, for the log: "2 jump(s)", or "take-off"."""
        return f"{self.n_jumps} jump(s)" if self.to_goal else "take-off"
