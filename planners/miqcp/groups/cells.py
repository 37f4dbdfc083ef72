"""Workspace cells (the paper's (5)–(6)): at every sample point the CoM offset p lies in the
workspace Ω of its foothold's slope, as the disjunction of Ω's cells (binaries H).

Each sample's rows are switched by θ: ``hull_off`` turns its convex-hull rows off (a
refinement candidate not yet used), ``exact_off`` fixes its H at 0, leaving the hull of the
cells (relax-and-check: exact once the check restores the disjunction where a sample fails),
and ``shrink`` moves its cells in (m). The refinement candidates get no cells: the planner
adds rows of the true Ω and torque there (:mod:`planners.miqcp.refinement`). The cells are
polygons inside Ω: conservative where Ω's boundary is curved. Big-M values are per row, from
the union of the slopes' cells and the offset box."""

from __future__ import annotations

import numpy as np

from planners.miqcp.groups.context import ModelContext, Place
from planners.miqcp.model import START_SAMPLE


def box_corners(lo: np.ndarray, hi: np.ndarray) -> np.ndarray:
    """The four corners of the box [lo, hi] (2-D)."""
    return np.array([[a, b] for a in (lo[0], hi[0]) for b in (lo[1], hi[1])])


def sample_points(ctx: ModelContext):
    """(index, point, slope group, Ξ selection) of every sample point that has cell rows: not
    the start's (its p and F are θ's: the planner checks them) nor a take-off model's
    landing; candidates included (their hull rows)."""
    fin = len(ctx.points) - 1
    for idx, pt in enumerate(ctx.points):
        if idx == START_SAMPLE or (idx == fin and not ctx.to_goal):
            continue
        for grp in pt.slope_groups:
            yield idx, pt, grp, ctx.selection(pt.jump, grp) if pt.jump < ctx.n else None


def is_candidate(ctx: ModelContext, pt) -> bool:
    """Whether ``pt`` is a refinement candidate (no cells), not one of the paper's samples."""
    return pt.is_candidate(ctx.n, ctx.cfg.refinement(ctx.n))


def cells(ctx: ModelContext) -> None:
    """Hull rows at every sample; H, Σ H = 1 (or the selected slope's Ξ) and each cell's
    rows at the paper's samples and the final touchdown."""
    asm, x, layout = ctx.asm, ctx.x, ctx.layout
    hull_off, exact_off, shrink = (layout.index(k) for k in ("hull_off", "exact_off", "shrink"))
    r = ctx.robot.workspace.r_max
    union = np.concatenate([gr.workspace.vertices for gr in ctx.slope_groups])
    box = box_corners(np.array([-r, -r]), np.array([r, r]))
    for idx, pt, grp, sel in sample_points(ctx):
        at = (Place.SAMPLES, idx, grp, -1)
        p = x["p"][idx]
        ws = ctx.slope_groups[grp].workspace
        a_h, b_h = ws.hull_a, ws.hull_b
        m_u = np.maximum((union @ a_h.T - b_h).max(axis=0), 0.0)
        m_box = np.maximum((box @ a_h.T - b_h).max(axis=0), 0.0)
        nh = len(b_h)
        terms = [(np.repeat(p[None, :], nh, 0), a_h)]
        rhs = b_h.copy()
        if sel is not None:
            terms.append((np.repeat(sel[None, :], nh, 0), m_u[:, None]))
            rhs = rhs + m_u
        asm.add(at, terms, rhs, [(np.full(nh, hull_off[idx]), m_box)])
        if is_candidate(ctx, pt):
            continue
        nd = len(ws.cells)
        h = ctx.cells[idx, grp] = asm.var(nd, 0.0, 1.0, binary=True)
        asm.add(at, [(h, 1.0)], np.ones(nd), [(np.full(nd, exact_off[idx]), -1.0)])
        s_terms = [(h[None, :], 1.0)]
        if sel is not None:
            s_terms.append((sel[None, :], -1.0))
            s_rhs = 0.0
        else:
            s_rhs = 1.0
        asm.add(at, s_terms, [s_rhs])
        asm.add(at, [(c, -v) for c, v in s_terms], [-s_rhs], [(exact_off[idx : idx + 1], 1.0)])
        for d, cell in enumerate(ws.cells):
            nr = len(cell.b)
            m_in = np.maximum((union @ cell.a.T - cell.b).max(axis=0), 0.0)
            m_bx = np.maximum((box @ cell.a.T - cell.b).max(axis=0), 0.0)
            asm.add(
                (Place.SAMPLES, idx, grp, d, 0),
                [(np.repeat(p[None, :], nr, 0), cell.a), (np.full(nr, h[d]), m_in)],
                cell.b + m_in,
                [
                    (np.full(nr, hull_off[idx]), np.maximum(m_bx - m_in, 0.0)),
                    (np.full(nr, shrink[idx]), -1.0),
                ],
            )
