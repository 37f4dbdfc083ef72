"""Torque ellipses (the paper's (9)–(11)): in each cell d the GRF F meets FᵀX_d F ≤ κ²,
where X_d ⪰ J Jᵀ/τ_max² over the cell (an SDP per cell, :mod:`planners.miqcp.torque`), so the
joint torques stay within τ_max anywhere in the cell.

``torque_model: quadratic`` writes the paper's quadratic rows (a MIQCP); ``polygon`` an
inscribed n-gon of each ellipse (a MILP, losing 1 − cos(π/n) of τ_max). Active with the
cell's binary H (big-M from the force box); κ (θ's ``kappa``) is lowered by the dense
refinement. Conservative: X_d bounds the torque over the whole cell."""

from __future__ import annotations

import numpy as np

from planners.miqcp.groups.cells import box_corners, is_candidate, sample_points
from planners.miqcp.groups.context import ModelContext, Place


def torque(ctx: ModelContext) -> None:
    """Each exact sample's cells' torque rows, active with the cell's H."""
    f, w = ctx.bounds.f_max, ctx.robot.weight
    fbox = box_corners(np.array([-f, 0.0]), np.array([f, max(f, w)]))
    kappa = ctx.layout.index("kappa")
    for idx, pt, grp, _ in sample_points(ctx):
        if is_candidate(ctx, pt):
            continue
        force, h, group = ctx.x["F"][idx], ctx.cells[idx, grp], ctx.slope_groups[grp]
        for d, xd in enumerate(group.x):
            if ctx.cfg.torque_model == "polygon":
                c_mat, c0 = group.polygons[d]
                m_f = np.maximum((fbox @ c_mat.T).max(axis=0), 0.0)
                ns = len(c_mat)
                ctx.asm.add(
                    (Place.SAMPLES, idx, grp, d, 1),
                    [(np.repeat(force[None, :], ns, 0), c_mat), (np.full(ns, h[d]), m_f)],
                    m_f,
                    [(np.full(ns, kappa[idx]), c0)],
                )
            else:
                m_q = float(max(c @ xd @ c for c in fbox))
                ctx.quad.append((force, np.linalg.cholesky(xd).T, h[d], m_q, kappa[idx]))
