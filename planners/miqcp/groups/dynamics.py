"""Stance dynamics (the paper's (1)–(2)): the CoM under a Bézier GRF, at the take-off and at
every sample point, and the final touchdown's sample.

The GRF of each stance is a 5th-order Bézier whose first coefficient is fixed (m g up at
touchdown, none in x) and whose last is 0 (take-off); the four between are columns. The CoM
and velocity are exact linear maps of them (:mod:`planners.miqcp.stance`), so the take-off
state and each sample's CoM offset p = CoM − foothold and GRF F are equalities. Exact."""

from __future__ import annotations

import numpy as np

from leg_env.robot import GRAVITY
from planners.miqcp.groups.context import ModelContext, Place


def dynamics(ctx: ModelContext) -> None:
    """Per stance: take-off CoM and velocity, and every sample's p and F, from the touchdown
    state (θ's start for the first stance, the previous landing for the others); then the
    final touchdown's p = landing − foothold and F = (0, m g)."""
    asm, robot, st, x = ctx.asm, ctx.robot, ctx.st, ctx.x
    m, w, g, ts = robot.mass, robot.weight, GRAVITY, robot.stance_time
    ax, az, com_to, vel_to = x["grf_x"], x["grf_z"], x["com_takeoff"], x["vel_takeoff"]
    land, vland, feet, pts, frc = x["land"], x["vland"], x["feet"], x["p"], x["F"]
    pe, ve = st.position[-1], st.velocity_end
    at = (Place.STANCE,)
    for j in range(ctx.n):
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
            asm.add(at, xt, [rhs], tt, eq=True)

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
            for idx, pt in enumerate(ctx.points):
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
                    at,
                    [(frc[idx, a : a + 1], 1.0), (coef_free[a][None, :], -st.force[None, k, 1:5])],
                    [st.force[k, 0] * c0],
                    eq=True,
                )
    fin, n = len(ctx.points) - 1, ctx.n
    at = (Place.FINAL_TOUCHDOWN,)
    for a in range(2):
        asm.add(
            at,
            [
                (pts[fin, a : a + 1], 1.0),
                (land[n - 1, a : a + 1], -1.0),
                (feet[n - 1, a : a + 1], 1.0),
            ],
            [0.0],
            eq=True,
        )
    asm.add(at, [(frc[fin], 1.0)], np.array([0.0, w]), eq=True)
