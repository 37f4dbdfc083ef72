"""Stance dynamics of the point mass (the paper's Sec. II-A, (1)–(2)) as sample matrices.

GRF F(t) is a 5th-order Bézier with coefficients c (6 per axis). With p̈ = F/m - g and the
integration of :mod:`leg_env.bezier` (the env uses the same functions), the CoM at phase s is

    com(s) = com_0 + v_0·T·s + Q(s)·c / m - [0, g·T²s²/2],

and the velocity at take-off is v_0 + (T/6)·Σc/m - [0, g·T]. Both are linear in c, so sampling
at fixed phases gives constant matrices. Exact (no approximation).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from leg_env import bezier
from leg_env.bezier import GRF_ORDER


@dataclass(frozen=True)
class StanceMatrices:
    """Linear maps from GRF coefficients to samples, for phases ``s`` in [0, 1].

    Attributes:
        phases: sample phases (t / T_stance).
        force: (n, 6) Bernstein basis: F(s) = force @ c.
        position: (n, 6) Q(s) (s²·m/N… i.e. m per N/kg): com(s) = ... + position @ c / m.
        velocity_end: (6,) take-off velocity gain: v_1 = v_0 + velocity_end @ c / m - g·T.
        duration: stance time T (s).
    """

    phases: np.ndarray
    force: np.ndarray
    position: np.ndarray
    velocity_end: np.ndarray
    duration: float


def stance_matrices(duration: float, phases: np.ndarray) -> StanceMatrices:
    """Matrices of the stance of length ``duration`` (s) sampled at ``phases``."""
    phases = np.asarray(phases, dtype=float)
    eye = np.eye(GRF_ORDER + 1)
    vel = bezier.integrate(eye, duration, np.zeros(GRF_ORDER + 1))  # (6, 7) per unit coeff
    pos = bezier.integrate(vel, duration, np.zeros(GRF_ORDER + 1))  # (6, 8)
    position = bezier.bernstein(GRF_ORDER + 2, phases) @ pos.T
    return StanceMatrices(
        phases=phases,
        force=bezier.bernstein(GRF_ORDER, phases),
        position=position,
        velocity_end=vel[:, -1],
        duration=duration,
    )
