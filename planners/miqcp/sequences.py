"""The search state of one foothold-segment sequence, and the rows the refinement gave it."""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from planners.miqcp.model import START_SAMPLE, BuiltModel


@dataclass(frozen=True)
class Cut:
    """Rows ``a x <= b`` (κ b − CUT_SLACK for torque rows) on one sample's CoM offset p (m)
    or GRF F (N), added to every solve of the sequence that found them: the refinement's rows
    of the true model at that sample (torque by IK and Jᵀ F, Ω by its boundary)."""

    sample: int
    column: str  # "p" or "F"
    a: np.ndarray
    b: np.ndarray


@dataclass
class FootholdSequence:
    """Search state of one foothold-segment sequence (indices into the model's candidate
    segments): its sample levels (``hull``, ``exact``: 1 = on), torque scales κ, cell shrinks
    (m), true-model rows, rounds solved and a lower bound on its final optimum (N s: the last
    round's optimum; rounds only add rows).

    The sequence fixes the footholds' segments, so the slope of each sample, and with it
    each of its cuts, is fixed too."""

    segments: tuple[int, ...] | None  # None: Ξ free (every candidate segment allowed)
    hull: np.ndarray
    exact: np.ndarray
    kappa: np.ndarray
    shrink: np.ndarray
    cuts: list[Cut] = field(default_factory=list)
    rounds: int = 0
    bound: float = -np.inf

    def theta(
        self, mdl: BuiltModel, base: np.ndarray, polygon: bool, flights: np.ndarray | None = None
    ) -> np.ndarray:
        """θ of this sequence's next round on ``mdl`` from ``base`` (the start's θ); κ as the
        rows read it (κ² for the quadratic torque model); ``flights`` for a repair."""
        kappa = self.kappa if polygon else self.kappa**2
        return mdl.layout.for_round(
            base, self.hull, self.exact, kappa, self.shrink, self.segments, flights
        )

    def refined(self, mdl: BuiltModel, refinement: int) -> bool:
        """Whether the dense refinement gave this sequence rows beyond the samples' program:
        a candidate switched on, a true-model row, a lowered κ or a shrunk cell."""
        candidates = [
            i for i, p in enumerate(mdl.points) if p.is_candidate(mdl.n_jumps, refinement)
        ]
        return bool(
            self.cuts
            or self.hull[candidates].any()
            or (self.kappa < 1).any()
            or (self.shrink > 0).any()
        )

    def label(self, mdl: BuiltModel) -> list[int]:
        """The terrain segments of this sequence's intermediate footholds, for the log
        (``["free"]``: Ξ is free, :mod:`.whole_course`)."""
        if self.segments is None:
            return ["free"]
        return [mdl.segment_ids[i] for i in self.segments]


def start_levels(mdl: BuiltModel, refinement: int, relaxed: bool) -> tuple[np.ndarray, np.ndarray]:
    """The sample levels every sequence of ``mdl`` starts from: the cell hull at the ``n_t``
    samples (every ``refinement``-th candidate); the exact cells there too unless
    ``relaxed`` (relax-and-check), and at the final touchdown from the start (F = m g there,
    so only its kinematic cells matter; it was the sample failing the first check on every
    bundled terrain). The start's sample has neither (its state is θ's), nor the take-off
    model's landing."""
    hull = np.array([1.0 if p.candidate % refinement == 0 else 0.0 for p in mdl.points])
    exact = np.zeros(len(mdl.points)) if relaxed else hull.copy()
    exact[-1] = 1.0
    if not mdl.to_goal:
        hull[-1] = exact[-1] = 0.0
    hull[START_SAMPLE] = exact[START_SAMPLE] = 0.0
    return hull, exact


def next_sequence(
    open_: list[FootholdSequence], taken: list[FootholdSequence], window: float
) -> FootholdSequence | None:
    """Of the open sequences not ``taken`` that are unsolved or whose bound is within
    ``window`` (a share) of the lowest bound, the one with the fewest rounds (so unsolved ones
    first), then the lowest bound. None when there is none."""
    bounds = [q.bound for q in open_ if q.rounds > 0]
    lowest = min(bounds, default=np.inf)
    near = [
        q
        for q in open_
        if all(q is not b for b in taken)
        and (q.rounds == 0 or q.bound <= lowest + abs(lowest) * window)
    ]
    return min(near, key=lambda q: (q.rounds, q.bound), default=None)
