"""θ, the one parameter vector of a built model: what changes between solves of one structure.

θ enters only right-hand sides, so a new touchdown state, a search round's switches or a
repair's fixed flight times re-solve the same program. Its parts, in order:

* ``start`` (6): CoM (m), CoM velocity (m/s) and foothold (m) of the first touchdown;
* ``hull_off`` (per sample point): 1 switches the sample's workspace rows off (refinement
  candidates not yet used);
* ``exact_off`` (per sample point): 1 fixes the sample's cell binaries at 0, leaving the convex
  hull of the cells (relax-and-check); 0 is the exact cell disjunction with its torque rows;
* ``kappa`` (per sample point): torque bound scale κ (1 = τ_max; the quadratic model reads
  κ²), lowered only by the dense refinement;
* ``shrink`` (per sample point, m): the sample's cells move in by this much;
* ``start_segment`` (one-hot per terrain segment): the segment of the start's foothold;
* ``segment_off`` (per intermediate foothold and candidate segment): 1 forbids that segment,
  so one foothold-segment sequence is solved at a time;
* ``flight_off`` (per jump and flight-time grid point): 1 forbids that flight time (a repair
  solves at the flight times of the last solution);
* ``flight_shift`` (per jump: Δx, Δz, Δvx, Δvz, then Δz at each clearance fraction; m, m/s):
  what a non-ballistic flight adds to the ballistic one (:mod:`..flight_model`); 0 in the sim.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

START_SIZE = 6
"""θ[0:6] = start CoM, start CoM velocity, start foothold."""


@dataclass(frozen=True, kw_only=True)
class ThetaLayout:
    """Where each part of θ lies, from the model's sizes.

    Attributes:
        n_points: sample points (every stance's candidates and the final touchdown).
        n_segments: terrain segments.
        n_choices: candidate segments of each intermediate foothold.
        n_jumps: jumps.
        n_flight: flight-time grid points.
        n_fractions: clearance fractions of a flight (``clearance_fractions``).
    """

    n_points: int
    n_segments: int
    n_choices: int
    n_jumps: int
    n_flight: int
    n_fractions: int

    def _sizes(self) -> dict[str, int]:
        return {
            "start": START_SIZE,
            "hull_off": self.n_points,
            "exact_off": self.n_points,
            "kappa": self.n_points,
            "shrink": self.n_points,
            "start_segment": self.n_segments,
            "segment_off": (self.n_jumps - 1) * self.n_choices,
            "flight_off": self.n_jumps * self.n_flight,
            "flight_shift": self.n_jumps * self.shift_width,
        }

    @property
    def shift_width(self) -> int:
        """Entries of one jump's ``flight_shift``: the landing's 4, one per clearance fraction."""
        return 4 + self.n_fractions

    def shift_index(self) -> np.ndarray:
        """θ indices of ``flight_shift``, shaped (jumps, :attr:`shift_width`)."""
        return self.index("flight_shift").reshape(self.n_jumps, self.shift_width)

    def slice(self, name: str) -> slice:
        """The part ``name`` of θ."""
        start = 0
        for key, size in self._sizes().items():
            if key == name:
                return slice(start, start + size)
            start += size
        raise KeyError(name)

    def index(self, name: str) -> np.ndarray:
        """θ indices of part ``name`` (for the rows that read it)."""
        sl = self.slice(name)
        return np.arange(sl.start, sl.stop)

    @property
    def size(self) -> int:
        return sum(self._sizes().values())

    def at_start(
        self,
        com: tuple[float, float],
        com_vel: tuple[float, float],
        foothold,
        segment: int,
        shift: np.ndarray | None = None,
        flights: np.ndarray | None = None,
    ) -> np.ndarray:
        """θ of a start state with every switch at 0 (every row on, every choice allowed) but
        the flights': ``shift`` (jumps × :attr:`shift_width`; None: ballistic flights) and
        ``flights`` (each jump's flight-time grid index, the only one allowed; None: all)."""
        theta = np.zeros(self.size)
        theta[:START_SIZE] = [*com, *com_vel, *foothold]
        theta[self.slice("start_segment")] = np.eye(self.n_segments)[segment]
        if shift is not None:
            theta[self.slice("flight_shift")] = np.asarray(shift, float).ravel()
        if flights is not None:
            off = np.ones((self.n_jumps, self.n_flight))
            off[np.arange(self.n_jumps), flights] = 0.0
            theta[self.slice("flight_off")] = off.ravel()
        return theta

    def flight_shift(self, theta: np.ndarray) -> np.ndarray:
        """The flights' shift in ``theta`` (jumps × :attr:`shift_width`)."""
        return theta[self.shift_index()]

    def for_round(
        self,
        base: np.ndarray,
        hull: np.ndarray,
        exact: np.ndarray,
        kappa: np.ndarray,
        shrink: np.ndarray,
        segments: tuple[int, ...] | None,
        flights: np.ndarray | None = None,
    ) -> np.ndarray:
        """θ of one search round: ``base`` (the start, and any flight times it forbids) with the
        sample levels ``hull`` and ``exact`` (1 = on), torque scales ``kappa`` (as the rows read
        them), ``shrink`` (m), the intermediate footholds' ``segments`` (indices among the
        candidates; None: every candidate allowed, Ξ free), and, for a repair, each jump's
        flight-time grid index ``flights``."""
        theta = base.copy()
        theta[self.slice("hull_off")] = 1.0 - hull
        theta[self.slice("exact_off")] = 1.0 - exact
        theta[self.slice("kappa")] = kappa
        theta[self.slice("shrink")] = shrink
        off = np.ones((self.n_jumps - 1, self.n_choices))
        if segments is None:
            off[:] = 0.0
        else:
            off[np.arange(self.n_jumps - 1), list(segments)] = 0.0
        theta[self.slice("segment_off")] = off.ravel()
        lam_off = base[self.slice("flight_off")].reshape(self.n_jumps, self.n_flight).copy()
        if flights is not None:
            lam_off[:] = 1.0
            lam_off[np.arange(self.n_jumps), flights] = 0.0
        theta[self.slice("flight_off")] = lam_off.ravel()
        return theta

    def flights_only(self, theta: np.ndarray, upto: int, above: bool) -> np.ndarray:
        """``theta`` with the first jump's flight times restricted to grid indices above
        ``upto`` (``above``) or up to it (a proof round split in two halves)."""
        out = theta.copy()
        sl = self.slice("flight_off")
        if above:
            out[sl.start : sl.start + upto + 1] = 1.0
        else:
            out[sl.start + upto + 1 : sl.start + self.n_flight] = 1.0
        return out
