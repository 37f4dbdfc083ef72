"""The NLP's three initial guesses, as in the paper's Fig. 9: ``zeros``, ``heuristic`` and
``miqcp`` (the MIQCP's plan as a warm start; :class:`planners.nlp.planner.NlpPlanner` solves
it)."""

from __future__ import annotations

import numpy as np

from leg_env.action import ActionBounds
from leg_env.robot import GRAVITY, RobotParams
from planners.miqcp.stance import stance_matrices
from planners.nlp.config import NlpConfig
from planners.nlp.program import Guess
from planners.nlp.terrain import SmoothTerrain
from planners.plan import Plan, TouchdownState, integrate_jumps

INITS = ("zeros", "heuristic", "miqcp")
"""The initializations of the paper's comparison."""


def zeros_guess(n_jumps: int) -> Guess:
    """Every variable 0 (IPOPT moves the flight times, whose range excludes 0, and the last
    foothold, bounded to the goal, inside their bounds)."""
    z = np.zeros((n_jumps, 4))
    return Guess(z, z.copy(), np.zeros(n_jumps), np.zeros(n_jumps))


def heuristic_guess(
    robot: RobotParams,
    ground: SmoothTerrain,
    config: NlpConfig,
    bounds: ActionBounds,
    start: TouchdownState,
    n_jumps: int,
) -> Guess:
    """A designer's straight-line guess toward the goal.

    The landing footholds are spaced evenly on x from the start's foothold to the goal's centre
    (on the smooth ground). Each jump flies ``heuristic_flight_time`` and lands with the CoM
    where the start has it above its foot; its stance pushes with one constant value on the
    four free coefficients of each axis, the one that makes that flight land there (the
    landing is affine in it: solved exactly per axis, then clipped to the action box). The
    stances are integrated forward from ``start``, so each jump starts where the last landed.
    """
    ts, tf, m = robot.stance_time, config.heuristic_flight_time, robot.mass
    end = stance_matrices(ts, np.array([1.0]))
    q_end, v_end = end.position[0], end.velocity_end  # take-off position and velocity gains
    inner = np.array([0.0, 1.0, 1.0, 1.0, 1.0, 0.0])
    first = np.array([1.0, 0.0, 0.0, 0.0, 0.0, 0.0])
    x0 = start.foothold[0]
    xs = x0 + (np.mean(ground.terrain.goal) - x0) * np.arange(1, n_jumps + 1) / n_jumps
    offset = np.subtract(start.com, start.foothold)
    gx, gz = np.zeros((n_jumps, 4)), np.zeros((n_jumps, 4))
    com, vel = np.array(start.com), np.array(start.com_vel)
    for j, x in enumerate(xs):
        target = np.array([x, float(ground.at(x)[0])]) + offset
        # landing = com + v·(ts + tf) + (q_end + tf·v_end)·c / m − g-terms, affine in c's value
        gain = (q_end + tf * v_end) @ inner / m
        cx = (target[0] - com[0] - vel[0] * (ts + tf)) / gain
        fixed_z = (q_end + tf * v_end) @ first * robot.weight / m
        drop = GRAVITY * (ts**2 / 2 + ts * tf + tf**2 / 2)
        cz = (target[1] - com[1] - vel[1] * (ts + tf) - fixed_z + drop) / gain
        gx[j] = np.clip(cx, -bounds.f_max, bounds.f_max)
        gz[j] = np.clip(cz, 0.0, bounds.f_max)
        jump = integrate_jumps(
            robot,
            TouchdownState(start.foothold, start.segment, tuple(com), tuple(vel)),
            [start.segment],
            [start.foothold],
            [(0.0, *gx[j], 0.0)],
            [(robot.weight, *gz[j], 0.0)],
            [tf],
        )[0]
        com, vel = jump.landing_state()
    return Guess(gx, gz, np.full(n_jumps, tf), xs)


def plan_guess(plan: Plan) -> Guess:
    """The point of a feasible plan (the MIQCP's): its free coefficients, flight times and
    landing footholds."""
    feet = [j.foothold[0] for j in plan.jumps[1:]] + [plan.final["foothold"][0]]  # type: ignore[index]
    return Guess(
        np.array([j.grf_x[1:5] for j in plan.jumps]),
        np.array([j.grf_z[1:5] for j in plan.jumps]),
        np.array([j.flight_time for j in plan.jumps]),
        np.array(feet),
    )
