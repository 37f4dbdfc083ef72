"""Flights that are not ballistic in the planar coordinates, and plans that agree with them.

The program's flight is ballistic (:mod:`.groups.flight`). On the boom rig it is not: in
x = R·ψ the yaw rate grows as the boom pitches up (the yaw inertia goes as cos² of the pitch),
so a jump up onto a high platform lands decimetres past its ballistic landing. A backend with
such a robot gives a :class:`FlightModel`; the planner then plans each jump with its landing
(and the CoM height at the clearance fractions) shifted by a constant, θ's ``flight_shift``:
what the model adds to the ballistic flight from the jump's take-off for its flight time.

The shift depends on the take-off the plan chooses, so the plan is solved again with the
shifts at the last one until they agree within ``flight_model_tolerance``
(:meth:`planners.miqcp.MiqcpPlanner.plan`), at the first plan's flight times. A shift forward
makes the planner take off slower, which shrinks the shift, so a plain fixed-point step
oscillates; the next shift solves the secant model of the last two, per entry.
"""

from __future__ import annotations

from typing import Protocol

import numpy as np

from planners.plan import Plan, ballistic_arc

SECANT_MIN_STEP = 1e-3
"""m, m/s: an entry that moved less than this between the last two plans takes a plain
fixed-point step (a slope across a smaller move is mostly the solver's noise)."""
SLOPE_CLAMP = (-3.0, 0.5)
"""Range kept of the secant's slope of shift → next shift (0: a plain fixed-point step): a
step at most 1/(1 − 0.5) = 2× and at least 1/4 of the plain one, so that a slope estimated
across a change of foothold or flight time cannot throw the shifts far off."""


class FlightModel(Protocol):
    """A robot's flight in the planar coordinates the planner plans in."""

    def __call__(
        self, com: tuple[float, float], vel: tuple[float, float], times: np.ndarray
    ) -> tuple[np.ndarray, np.ndarray]:
        """CoM positions (n, 2) (m) and velocities (n, 2) (m/s) at ``times`` (s, increasing,
        >= 0) after a take-off at ``com`` with ``vel``."""
        ...


def plan_shift(plan: Plan, model: FlightModel, fractions: tuple[float, ...]) -> np.ndarray:
    """θ's ``flight_shift`` that ``model`` gives at ``plan``'s take-offs and flight times
    (jumps × (4 + len(fractions))): the landing's Δx, Δz over the ballistic flight, Δv left 0,
    then Δz at each clearance ``fraction`` of the flight.

    The landing velocity stays the ballistic one: the next stance is replanned from the
    measured touchdown, and the final landing's speed bound (``final_landing_speed``, set for
    the planar robot's x) would turn down the landings on paper-2's platform that the rig
    makes and holds (R·ψ̇ 2 m/s there, at 45° of pitch, is 1.4 m/s of the base)."""
    rows = []
    for jump in plan.jumps:
        tf = jump.flight_time
        times = np.array([*(a * tf for a in fractions), tf])
        pos, _ = model(jump.com_takeoff, jump.vel_takeoff, times)
        d = pos - ballistic_arc(jump.com_takeoff, jump.vel_takeoff, times)
        rows.append([*d[-1], 0.0, 0.0, *d[:-1, 1]])
    return np.array(rows)


def next_shift(tried: list[np.ndarray], flown: list[np.ndarray]) -> np.ndarray:
    """The shifts to plan with next, from the shifts ``tried`` and what the model gave at each
    one's plan (``flown``, same order): per entry, the fixed point of the line through the
    last two (tried, flown) pairs, its slope clamped to :data:`SLOPE_CLAMP`; after one pair,
    the model's."""
    s, f = tried[-1], flown[-1]
    if len(tried) < 2:
        return f.copy()
    ds, df = s - tried[-2], f - flown[-2]
    moved = np.abs(ds) > SECANT_MIN_STEP
    slope = np.where(moved, df / np.where(moved, ds, 1.0), 0.0)
    slope = np.clip(slope, *SLOPE_CLAMP)
    return (f - slope * s) / (1.0 - slope)
