"""Flight (the paper's (12)): ballistic from take-off to landing, exact on a flight-time grid.

The flight time is chosen from the grid t_1 < … < t_K with binaries λ_k (Σλ = 1, switched
off by θ's ``flight_off``), and the take-off velocity is disaggregated, v = Σ v_k with
λ_k v_lo ≤ v_k ≤ λ_k v_hi, so that v·T = Σ t_k v_k and T² = Σ t_k² λ_k are linear: the
McCormick envelope of v·T on the (v box × grid point) cells, where it is exact. The landing
state is exact and the optimum is the global one over the grid's flight times; it differs
from the continuous-T optimum by at most what a ``flight_time_step`` shift of T costs
(:mod:`planners.miqcp.flight`).

θ's ``flight_shift`` adds a constant to each jump's landing position and velocity: a robot
whose flight is not ballistic in the planar coordinates (the boom rig) is planned with the
shift its flight model gives at the last plan's take-off (:mod:`planners.miqcp.flight_model`).
"""

from __future__ import annotations

import numpy as np

from leg_env.robot import GRAVITY
from planners.miqcp.groups.context import ModelContext, Place


def flight(ctx: ModelContext) -> None:
    """λ and the disaggregated take-off velocity of each jump, and its landing CoM position
    and velocity."""
    asm, n, cfg, g, t_grid = ctx.asm, ctx.n, ctx.cfg, GRAVITY, ctx.t_grid
    n_k = len(t_grid)
    x = ctx.x
    com_to, vel_to, land, vland = x["com_takeoff"], x["vel_takeoff"], x["land"], x["vland"]
    v_lo = np.array([cfg.takeoff_vx[0], cfg.takeoff_vz[0]])
    v_hi = np.array([cfg.takeoff_vx[1], cfg.takeoff_vz[1]])
    lam = x["lambda"] = asm.var((n, n_k), 0.0, 1.0, binary=True)
    vk = x["vk"] = asm.var(
        (n, 2, n_k), np.minimum(v_lo, 0)[None, :, None], np.maximum(v_hi, 0)[None, :, None]
    )
    flight_off = ctx.layout.index("flight_off").reshape(n, n_k)
    shift = ctx.layout.shift_index()  # Δx, Δz, Δvx, Δvz of each landing
    at = (Place.FLIGHT,)
    for j in range(n):
        asm.add(at, [(lam[j][None, :], 1.0)], np.ones(1), eq=True)
        asm.add(at, [(lam[j], 1.0)], np.ones(n_k), [(flight_off[j], -1.0)])
        for a in range(2):
            asm.add(at, [(vk[j, a][None, :], 1.0), (vel_to[j, a : a + 1], -1.0)], [0.0], eq=True)
            asm.add(at, [(vk[j, a], -1.0), (lam[j], v_lo[a])], np.zeros(n_k))
            asm.add(at, [(vk[j, a], 1.0), (lam[j], -v_hi[a])], np.zeros(n_k))
        # landing = take-off + Σ t_k v_k - [0, g/2 Σ t_k² λ_k] + shift
        asm.add(
            at,
            [(land[j, 0:1], 1.0), (com_to[j, 0:1], -1.0), (vk[j, 0][None, :], -t_grid[None, :])],
            [0.0],
            [(shift[j, 0:1], 1.0)],
            eq=True,
        )
        asm.add(
            at,
            [
                (land[j, 1:2], 1.0),
                (com_to[j, 1:2], -1.0),
                (vk[j, 1][None, :], -t_grid[None, :]),
                (lam[j][None, :], g / 2 * t_grid[None, :] ** 2),
            ],
            [0.0],
            [(shift[j, 1:2], 1.0)],
            eq=True,
        )
        asm.add(
            at,
            [(vland[j, 0:1], 1.0), (vel_to[j, 0:1], -1.0)],
            [0.0],
            [(shift[j, 2:3], 1.0)],
            eq=True,
        )
        asm.add(
            at,
            [(vland[j, 1:2], 1.0), (vel_to[j, 1:2], -1.0), (lam[j][None, :], g * t_grid[None, :])],
            [0.0],
            [(shift[j, 3:4], 1.0)],
            eq=True,
        )
