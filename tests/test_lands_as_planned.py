"""The planner policy's check that the env's controller lands a planned jump where the plan
does (``PlannerPolicy.lands_as_planned``), on a hand-made flight over a platform."""

from __future__ import annotations

import gymnasium as gym
import pytest

from agents.suites import load_suite
from leg_env.env import LegJumpEnv
from leg_env.episode import run_episode
from leg_env.robot import GRAVITY
from leg_env.terrain import Segment, Terrain
from planners.plan import Plan, PlanJump
from planners.policy import PlannerPolicy
from planners.rollout import summary_lines
from planners.status import PlanStatus

TAKEOFF = (0.05, 0.32)  # CoM (m) at take-off
VEL = (2.0, 2.18)  # m/s
T = 0.45  # s of flight
FOOTHOLD = (1.05, 0.0)  # the plan's landing, 0.1 m ahead of and 0.3 m under the CoM


def _terrain(platform_end: float, top: float) -> Terrain:
    """A start, a platform of height ``top`` from x = 0.45 to ``platform_end``, and a lower
    landing segment from 1.0 m."""
    return Terrain(
        "over-a-platform",
        (
            Segment(-0.3, 0.0, 0.3, 0.0),
            Segment(0.45, top, platform_end, top),
            Segment(1.0, 0.0, 1.6, 0.0),
        ),
        (1.1, 1.4),
        0.0,
    )


def _plan() -> Plan:
    landing = (
        TAKEOFF[0] + VEL[0] * T,
        TAKEOFF[1] + VEL[1] * T - 0.5 * GRAVITY * T * T,
    )
    jump = PlanJump(
        segment=0,
        foothold=(0.0, 0.0),
        stance_time=0.15,
        com_touchdown=(0.0, 0.25),
        vel_touchdown=(0.0, 0.0),
        grf_x=(0.0,) * 6,
        grf_z=(0.0,) * 6,
        com_takeoff=TAKEOFF,
        vel_takeoff=VEL,
        flight_time=T,
        com_landing=landing,
    )
    return Plan(
        status=PlanStatus.OPTIMAL,
        solver="HIGHS",
        solve_time_s=0.0,
        build_time_s=0.0,
        objective=0.0,
        robot={},
        terrain={},
        jumps=(jump,),
        final={"segment": 2, "foothold": list(FOOTHOLD)},
    )


def _policy(terrain: Terrain) -> PlannerPolicy:
    env = gym.make("LegJump-v3", terrain=terrain)
    env.reset(seed=0)
    return PlannerPolicy(env, mode="replan")


def test_a_flight_whose_held_foot_clears_a_short_platform_lands_as_planned():
    """The held foot (0.3 m under the CoM) passes 0.23 m high over a 0.22 m platform that
    ends at 0.75 m, then comes down at the foothold."""
    assert _policy(_terrain(0.75, 0.22)).lands_as_planned(_plan())


def test_a_flight_whose_held_foot_comes_down_on_a_platform_does_not():
    """The same flight over the platform extended to 0.9 m: the held foot comes down onto
    its top at x = 0.78 m, where the controller would land, 0.27 m before the plan."""
    assert not _policy(_terrain(0.9, 0.22)).lands_as_planned(_plan())


def test_a_flight_through_a_platform_it_never_tops_lands_as_planned():
    """Under the top of a 0.3 m platform all along (the controller's foot is tucked there and
    the held path is never above it), the held foot first comes down at the foothold."""
    assert _policy(_terrain(0.9, 0.3)).lands_as_planned(_plan())


@pytest.mark.slow
def test_a_course_the_controller_once_landed_short_on_a_platform_now_succeeds():
    """long-023 in closed loop (planner policy, replanning): without the check its fourth jump
    flew the tucked foot over a 0.35 m platform toward a landing 0.25 m lower, the controller
    came down on the platform 0.59 m short and the leg overextended in the next stance (so at
    15df176). With it every landing is within the planner's ``edge_margin`` of its plan."""
    suite = load_suite("long")
    env = LegJumpEnv(terrain=suite.terrain(23))
    policy = PlannerPolicy(env, mode="replan")
    result = run_episode(env, policy, seed=23)
    env.close()
    assert result.success, "\n".join(summary_lines(result))
    errors = [j.landing_error_m for j in result.jumps if j.landing_error_m is not None]
    assert max(errors) <= policy.config.edge_margin
