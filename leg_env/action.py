"""The jump action shared by the planner, the learned agents and the hardware.

One env step is one jump; its action (docs/design.md) is, as a flat vector of 10:

=====  ============  ====  =====================================================================
index  part          unit  meaning
=====  ============  ====  =====================================================================
0–3    grf_x[1:5]    N     free Bézier coefficients of the horizontal GRF; coefficients 0, 5 = 0
4–7    grf_z[1:5]    N     free Bézier coefficients of the vertical GRF; coefficient 0 = m·g, 5 = 0
8–9    foot_target   m     foot (x, z) relative to the base held during flight
=====  ============  ====  =====================================================================

The GRF is the force of the ground on the robot, in the world frame, over the stance time.
"""

from __future__ import annotations

import functools
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from leg_env.bezier import GRF_ORDER
from leg_env.config import config_dir, from_dict, load_yaml

ACTION_SIZE = 10
N_FREE = GRF_ORDER - 1
"""Free coefficients per GRF axis: all but the first and last (fixed by the stance's ends)."""

_FIELDS = (
    [f"grf_x[{i + 1}]" for i in range(N_FREE)]
    + [f"grf_z[{i + 1}]" for i in range(N_FREE)]
    + ["foot_target[x]", "foot_target[z]"]
)


@dataclass(frozen=True)
class ActionBounds:
    """Box of valid actions (from ``configs/env/action.yaml``).

    Attributes:
        f_max: bound on GRF coefficients (N): grf_x in [-f_max, f_max], grf_z in [0, f_max].
        foot_target_x: range (m) of the swing target's x relative to the base.
        foot_target_z: range (m) of the swing target's z relative to the base.
    """

    f_max: float
    foot_target_x: tuple[float, float]
    foot_target_z: tuple[float, float]

    def __post_init__(self) -> None:
        if self.f_max <= 0:
            raise ValueError(f"f_max must be > 0 N, found {self.f_max}")
        for name in ("foot_target_x", "foot_target_z"):
            lo, hi = getattr(self, name)
            if not lo < hi:
                raise ValueError(f"{name} needs lower < upper, found [{lo}, {hi}]")

    @functools.cached_property
    def low(self) -> np.ndarray:
        f = self.f_max
        return np.array(
            [-f] * N_FREE + [0.0] * N_FREE + [self.foot_target_x[0], self.foot_target_z[0]]
        )

    @functools.cached_property
    def high(self) -> np.ndarray:
        f = self.f_max
        return np.array([f] * (2 * N_FREE) + [self.foot_target_x[1], self.foot_target_z[1]])


def load_action_bounds(path: str | Path | None = None) -> ActionBounds:
    """Load ``configs/env/action.yaml`` (or the given file)."""
    path = Path(path) if path is not None else config_dir() / "env" / "action.yaml"
    return from_dict(ActionBounds, load_yaml(path), str(path))


@dataclass(frozen=True)
class JumpAction:
    """One jump: the stance GRF profile's free coefficients and the swing foot target."""

    grf_x: tuple[float, float, float, float]
    grf_z: tuple[float, float, float, float]
    foot_target: tuple[float, float]

    def to_array(self) -> np.ndarray:
        return np.array([*self.grf_x, *self.grf_z, *self.foot_target], dtype=np.float64)

    def grf_x_coeffs(self) -> tuple[float, ...]:
        """All 6 Bézier coefficients of F_x (N)."""
        return (0.0, *self.grf_x, 0.0)

    def grf_z_coeffs(self, weight: float) -> tuple[float, ...]:
        """All 6 Bézier coefficients of F_z (N); ``weight`` = m·g starts the stance."""
        return (weight, *self.grf_z, 0.0)

    @classmethod
    def from_array(cls, action: np.ndarray, bounds: ActionBounds | None = None) -> JumpAction:
        """Validate a flat action and build a :class:`JumpAction`.

        Raises:
            ValueError: wrong shape, a non-finite entry, or (with ``bounds``) an entry outside
                the box; the message names the field and the value. Nothing is clipped.
        """
        a = np.asarray(action, dtype=np.float64)
        if a.shape != (ACTION_SIZE,):
            raise ValueError(
                f"action: expected shape ({ACTION_SIZE},), found {a.shape}; layout "
                f"grf_x[1:5], grf_z[1:5], foot_target (docs/design.md)"
            )
        finite = np.isfinite(a)
        if not finite.all():
            i = int(np.flatnonzero(~finite)[0])
            raise ValueError(f"action[{i}] ({_FIELDS[i]}) is not finite: {a[i]}")
        if bounds is not None:
            low, high = bounds.low, bounds.high
            # float32 round-off of a valid float64 action is tolerated, nothing more
            tol = 1e-6 * np.maximum(1.0, np.abs(high - low))
            outside = (a < low - tol) | (a > high + tol)
            if outside.any():
                i = int(np.flatnonzero(outside)[0])
                raise ValueError(
                    f"action[{i}] ({_FIELDS[i]}) = {a[i]} outside [{low[i]}, {high[i]}]"
                )
        v = a.tolist()
        return cls(tuple(v[0:4]), tuple(v[4:8]), (v[8], v[9]))  # type: ignore[arg-type]
