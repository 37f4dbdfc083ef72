"""Workspace Ω of the paper's (3a)–(3d) split into convex cells (the paper's ω_d, Sec. II-B1).

Cells are quadrilaterals, not triangles: an annular-sector piece between two rays and two arcs
is covered best by the quadrilateral of its corners, so N_d = N_r·N_θ cells (the count the paper
gives) cover more of Ω per binary than 2·N_r·N_θ triangles would. Arcs become chords, so the
inner radius is pushed out to r_min / cos(Δθ/2) to keep the innermost chords outside r_min.
Cells that would cut into the knee-clearance disc (3b) are clipped by the tangent to the disc
(then they may have five vertices). Every cell lies inside Ω (tested by dense sampling).

Coordinates: p = CoM relative to the foot (m), world frame, on a surface of slope θ_ter.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
from scipy.spatial import ConvexHull

from leg_env.robot import RobotParams, knee_disc

_MIN_CELL_AREA = 1e-5
"""m²; a clipped cell smaller than this (a sliver against the knee disc) is dropped."""


@dataclass(frozen=True)
class Cell:
    """One convex cell: vertices (counter-clockwise, m) and rows ``A p <= b``."""

    vertices: np.ndarray
    a: np.ndarray
    b: np.ndarray

    def contains(self, p: np.ndarray, tol: float = 1e-9) -> np.ndarray:
        p = np.asarray(p, dtype=float)
        return np.all(p @ self.a.T - self.b <= tol, axis=-1)

    @property
    def area(self) -> float:
        x, z = self.vertices.T
        return 0.5 * abs(float(np.dot(x, np.roll(z, -1)) - np.dot(z, np.roll(x, -1))))


@dataclass(frozen=True)
class Workspace:
    """The cells of Ω for one slope, and the convex hull of their union.

    Attributes:
        slope_rad: terrain inclination θ_ter (rad).
        cells: the convex cells ω_d.
        hull_a, hull_b: rows of the convex hull of all cells (``hull_a p <= hull_b``), the
            relaxation used before the exact cell disjunction is restored.
    """

    slope_rad: float
    cells: tuple[Cell, ...]
    hull_a: np.ndarray
    hull_b: np.ndarray

    @property
    def vertices(self) -> np.ndarray:
        return np.concatenate([c.vertices for c in self.cells])

    def cell_of(self, p: np.ndarray, tol: float = 1e-7) -> list[int]:
        """Indices of the cells containing ``p``."""
        return [d for d, c in enumerate(self.cells) if bool(c.contains(p, tol))]


def _rows(vertices: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Outward rows of a counter-clockwise convex polygon, normalised to unit normals."""
    edges = np.roll(vertices, -1, axis=0) - vertices
    normals = np.stack([edges[:, 1], -edges[:, 0]], axis=1)
    normals /= np.linalg.norm(normals, axis=1, keepdims=True)
    return normals, np.einsum("ij,ij->i", normals, vertices)


def _clip(vertices: np.ndarray, normal: np.ndarray, offset: float) -> np.ndarray:
    """Sutherland–Hodgman: keep the part of the polygon with ``normal·p >= offset``."""
    out = []
    n = len(vertices)
    for i in range(n):
        a, b = vertices[i], vertices[(i + 1) % n]
        da, db = normal @ a - offset, normal @ b - offset
        if da >= 0:
            out.append(a)
        if da * db < 0:
            out.append(a + (b - a) * da / (da - db))
    return np.array(out)


def build_workspace(robot: RobotParams, slope_rad: float, n_r: int, n_theta: int) -> Workspace:
    """Split Ω for a surface of inclination ``slope_rad`` into ``n_r × n_theta`` cells."""
    ws = robot.workspace
    off = math.radians(ws.theta_offset_deg)
    d_theta = (math.pi - 2 * off) / n_theta
    rho = np.linspace(ws.r_min / math.cos(d_theta / 2), ws.r_max * 1.0, n_r + 1)
    if rho[0] >= ws.r_max:
        raise ValueError(
            f"n_theta={n_theta} too small: the chords of the inner arc need r_min/cos(Δθ/2) = "
            f"{rho[0]:.3f} m < r_max = {ws.r_max} m"
        )
    angles = slope_rad + off + d_theta * np.arange(n_theta + 1)
    p_c, radius = knee_disc(robot, slope_rad)
    cells = []
    for i in range(n_r):
        for j in range(n_theta):
            ray = [np.array([math.cos(a), math.sin(a)]) for a in angles[j : j + 2]]
            verts = np.array(
                [rho[i] * ray[0], rho[i + 1] * ray[0], rho[i + 1] * ray[1], rho[i] * ray[1]]
            )
            # vertices in counter-clockwise order: inner-right, outer-right, outer-left, inner-left
            verts = verts[[0, 1, 2, 3]] if _ccw(verts) else verts[::-1]
            centre = verts.mean(axis=0)
            if _min_dist_to_polygon(p_c, verts) < radius:
                u = (centre - p_c) / np.linalg.norm(centre - p_c)
                # 1e-9 keeps the clipped edge strictly outside the disc against round-off
                verts = _clip(verts, u, u @ p_c + radius + 1e-9)
            if len(verts) < 3:
                continue
            a, b = _rows(verts)
            cell = Cell(verts, a, b)
            if cell.area >= _MIN_CELL_AREA:
                cells.append(cell)
    allv = np.concatenate([cl.vertices for cl in cells])
    hull = ConvexHull(allv)
    hull_a = hull.equations[:, :2]
    hull_b = -hull.equations[:, 2]
    return Workspace(slope_rad, tuple(cells), hull_a, hull_b)


def boundary_rows(
    robot: RobotParams, slope_rad: float, p: np.ndarray, inset: float
) -> tuple[np.ndarray, np.ndarray]:
    """Rows ``A q <= b`` that keep q ``inset`` (m) inside each row of Ω that ``p`` violates
    (its value below 0; the rows of :func:`leg_env.robot.workspace_margin`):
    the half-plane through the row's boundary, tangent where the row is a circle, at the point
    nearest to ``p``. Exact for the straight rows (3a) and (3d); inside Ω near that point for
    the discs q must stay out of ((3b), (3c) lower); for the reach circle (3c) upper, the
    tangent holds the chord within √(2 r_max inset) of the tangent point. Empty inside Ω."""
    p = np.asarray(p, dtype=float)
    ws = robot.workspace
    off = math.radians(ws.theta_offset_deg)
    p_c, radius = knee_disc(robot, slope_rad)

    def unit(v: np.ndarray) -> np.ndarray:
        return v / max(float(np.linalg.norm(v)), 1e-12)

    def ray_normal(angle: float) -> np.ndarray:  # left of the ray at ``angle``
        return np.array([-math.sin(angle), math.cos(angle)])

    u, w = unit(p), unit(p - p_c)
    # (inward normal n, offset c): the row is n·q >= c, its value n·p - c (m)
    rows = [
        (ray_normal(slope_rad), 0.0),  # (3a): above the surface
        (w, w @ p_c + radius),  # (3b): outside the knee disc
        (u, ws.r_min),  # (3c) lower
        (-u, -ws.r_max),  # (3c) upper
        (ray_normal(slope_rad + off), 0.0),  # (3d) lower
        (-ray_normal(slope_rad + math.pi - off), 0.0),  # (3d) upper
    ]
    out = [(-n, -(c + inset)) for n, c in rows if n @ p - c < 0]
    if not out:
        return np.zeros((0, 2)), np.zeros(0)
    return np.array([a for a, _ in out]), np.array([b for _, b in out])


def _ccw(verts: np.ndarray) -> bool:
    x, z = verts.T
    return float(np.dot(x, np.roll(z, -1)) - np.dot(z, np.roll(x, -1))) > 0


def _min_dist_to_polygon(point: np.ndarray, verts: np.ndarray) -> float:
    """Distance (m) from ``point`` to a convex polygon (0 inside)."""
    a, b = _rows(verts)
    if np.all(a @ point - b <= 0):
        return 0.0
    best = math.inf
    for i in range(len(verts)):
        p0, p1 = verts[i], verts[(i + 1) % len(verts)]
        e = p1 - p0
        t = float(np.clip((point - p0) @ e / (e @ e), 0.0, 1.0))
        best = min(best, float(np.linalg.norm(point - (p0 + t * e))))
    return best


def sample_cell(cell: Cell, n: int) -> np.ndarray:
    """The vertices (``n <= len(vertices)``), or the vertices and ``n - len(vertices)`` interior
    points: the edge midpoints, then rings of vertices and midpoints shrunk towards the centroid,
    so the same ``n`` always gives the same points, all inside the (convex) cell."""
    v = cell.vertices
    if n <= len(v):
        return v
    centre = v.mean(axis=0)
    ring = np.concatenate([v, 0.5 * (v + np.roll(v, -1, axis=0))])
    extra = [ring[len(v) :]]
    for lam in (0.66, 0.33, 0.85, 0.5, 0.15):
        extra.append(centre + lam * (ring - centre))
    extra.append(centre[None])
    pts = np.concatenate(extra)[: n - len(v)]
    return np.concatenate([v, pts])
