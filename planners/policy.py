"""The MIQCP planner as a policy for ``LegJump-v0``, with SB3's ``predict`` convention.

It is an *expert*: it reads the env's terrain and the robot's touchdown state directly (the
observation is ignored), plans with :class:`planners.miqcp.MiqcpPlanner`, and returns the
plan's next :class:`leg_env.action.JumpAction` as the flat action. Two modes:

* ``open_loop`` — plan the whole sequence at the episode start (fewest jumps), then play it;
* ``replan`` — re-solve from every actual touchdown state with the number of jumps the last
  plan had left, on the already built problem (only its Parameters change); where that has no
  solution it tries fewest-jumps again, and where nothing is found it plays on the last plan.
"""

from __future__ import annotations

import time
from typing import Any

import gymnasium as gym
import numpy as np

from leg_env.env import LegJumpEnv
from planners.miqcp import MiqcpPlanner, load_planner_config
from planners.plan import Plan, TouchdownState

MODES = ("replan", "open_loop")


class PlannerPolicy:
    """Expert policy around the MIQCP planner.

    Args:
        env: the env made by ``gym.make("LegJump-v0", ...)`` (wrappers allowed; the planner
            acts in physical units, so give it the env without ``normalize_action``).
        mode: ``replan`` or ``open_loop``.
        **planner_options: overrides of ``configs/planner/miqcp.yaml`` (e.g. ``solver="SCIP"``).

    Attributes:
        no_plan: True when no plan was found at the episode start (nothing to play).
        plan: the plan the last action came from.
        initial_plan: the plan made at the episode start.
        planned_foothold: where the plan expects the current jump to land (world, m).
        decision_times_s: wall time (s) of each ``predict`` in this episode.
        plans: every plan of the episode, in order.
    """

    def __init__(self, env: gym.Env, mode: str = "replan", **planner_options: Any) -> None:
        if mode not in MODES:
            raise ValueError(f"mode: expected one of {list(MODES)}, found {mode!r}")
        base = env.unwrapped
        if not isinstance(base, LegJumpEnv):
            raise TypeError(f"PlannerPolicy needs a LegJump-v0 env, found {type(base).__name__}")
        self.env: LegJumpEnv = base
        self.mode = mode
        self.config = load_planner_config(overrides=planner_options or None)
        self._planner: MiqcpPlanner | None = None
        self._reset_episode()

    def _reset_episode(self) -> None:
        self.no_plan = False
        self.plan: Plan | None = None
        self.initial_plan: Plan | None = None
        self.planned_foothold: tuple[float, float] | None = None
        self.decision_times_s: list[float] = []
        self.plans: list[Plan] = []
        self._step_in_plan = 0

    def planner(self) -> MiqcpPlanner:
        """The planner of the env's current terrain (built once per terrain)."""
        env = self.env
        if self._planner is None or self._planner.terrain != env.terrain:
            self._planner = MiqcpPlanner(env.robot, env.terrain, self.config, env.bounds)
        return self._planner

    def touchdown_state(self) -> TouchdownState:
        """The env's state at the current touchdown, as the planner's start."""
        env = self.env
        s = env.sensors
        segment = (
            env.segment if env.segment is not None else env.terrain.segment_at(env.foothold[0])
        )
        return TouchdownState(tuple(env.foothold), segment, (s.x, s.z), (s.vx, s.vz))

    def predict(
        self,
        observation: np.ndarray,
        state: Any = None,
        episode_start: np.ndarray | None = None,
        deterministic: bool = True,
    ) -> tuple[np.ndarray, Any]:
        """Next jump action (physical units, float32). ``observation`` is not used."""
        t0 = time.perf_counter()
        if self.env.jumps == 0:
            self._reset_episode()
        action = self._decide()
        self.decision_times_s.append(time.perf_counter() - t0)
        return action, state

    def _decide(self) -> np.ndarray:
        planner = self.planner()
        fresh = self.plan is None
        if fresh or self.mode == "replan":
            start = self.touchdown_state()
            left = None if fresh else max(1, len(self.plan.jumps) - self._step_in_plan)
            plan = planner.plan(start, left)
            if not plan.feasible and left is not None:
                plan = planner.plan(start)
            if plan.feasible:
                self.plan, self._step_in_plan = plan, 0
                self.plans.append(plan)
                if fresh:
                    self.initial_plan = plan
            elif fresh:
                self.no_plan = True
                self.planned_foothold = None
                return self._idle_action()
        if self._step_in_plan >= len(self.plan.jumps):
            # the last plan is played out but the episode goes on: plan anew (fewest jumps)
            plan = planner.plan(self.touchdown_state())
            if not plan.feasible:
                self.planned_foothold = None
                return self._idle_action()
            self.plan, self._step_in_plan = plan, 0
            self.plans.append(plan)
        k = self._step_in_plan
        actions = self.plan.actions()
        jumps = self.plan.jumps
        self.planned_foothold = (
            tuple(jumps[k + 1].foothold)
            if k + 1 < len(jumps)
            else tuple(self.plan.final["foothold"])
        )
        self._step_in_plan += 1
        return actions[k].to_array().astype(np.float32)

    def _idle_action(self) -> np.ndarray:
        """A small in-place hop, returned only when there is no plan to follow."""
        low = self.env.action_space.low
        high = self.env.action_space.high
        a = np.zeros(10, np.float32)
        a[4:8] = self.env.robot.weight
        a[8] = 0.0
        a[9] = 0.5 * (low[9] + high[9])
        return np.clip(a, low, high)
