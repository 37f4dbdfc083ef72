"""One episode of a policy in :class:`LegJumpEnv`: the loop that ``legjump demo`` and
``legjump evaluate`` share.

:func:`run_episode` resets the env, lets a policy with SB3's ``predict`` act until the episode
ends, and records each jump. A policy that also says where it expects each jump to land and
whether it has a plan at all (the planner, an :class:`Expert`) gets its landing errors
measured, and its episodes without a plan counted apart.
"""

from __future__ import annotations

import math
import time
from dataclasses import dataclass, field
from typing import Any, Protocol, runtime_checkable

import numpy as np

from leg_env.control import Trajectory
from leg_env.env import LegJumpEnv
from leg_env.terrain import Terrain


class PolicyPredictor(Protocol):
    """SB3's calling convention (``stable_baselines3.common.type_aliases.PolicyPredictor``)."""

    def predict(
        self,
        observation: np.ndarray,
        state: tuple[np.ndarray, ...] | None = None,
        episode_start: np.ndarray | None = None,
        deterministic: bool = False,
    ) -> tuple[np.ndarray, tuple[np.ndarray, ...] | None]: ...


@runtime_checkable
class Expert(Protocol):
    """What a planning policy answers beside its action, read after each ``predict``.

    Attributes:
        no_plan: True when the last ``predict`` found no plan at the episode start: the
            episode ends there, counted as ``no_plan`` (the policy has nothing to play).
        planned_foothold: where the plan expects the jump of the last action to land
            (world, m), or None when it has no expectation.
    """

    no_plan: bool
    planned_foothold: tuple[float, float] | None


@runtime_checkable
class Reseedable(Protocol):
    """A policy with its own random stream, reseeded with the episode's seed."""

    def reseed(self, seed: int) -> None: ...


@dataclass(frozen=True)
class JumpRecord:
    """One jump of an episode (world frame, SI units); the landing fields are the env's
    ``info`` keys of the same names (:class:`leg_env.env.LegJumpEnv`)."""

    index: int
    segment: int | None
    foothold: tuple[float, float]
    planned_foothold: tuple[float, float] | None
    landing_error_m: float | None
    decision_time_s: float
    max_torque_ratio: float
    clamped_fraction: float
    failure: str | None
    reward: float
    touchdown_speed: float | None = None
    touchdown_time: float | None = None
    stance_peak_force: float | None = None
    settle_peak_force: float | None = None
    landing_violations: tuple[str, ...] = ()


@dataclass(frozen=True)
class Episode:
    """One episode: its jumps and outcome, and (with ``record_trajectory``) the per-tick
    trajectory and video frames.

    Attributes:
        decision_times_s: wall time (s) of every ``predict``, including one that found no plan.
        start_time: backend time (s since reset) when the first jump began.
        failure: the env's failure, ``"no_plan"``, ``"out_of_jumps"`` (truncated), or None on
            success.
    """

    terrain: Terrain
    jumps: tuple[JumpRecord, ...]
    success: bool
    failure: str | None
    no_plan: bool
    decision_times_s: tuple[float, ...]
    start_foothold: tuple[float, float]
    trajectory: Trajectory | None = None
    frames: list[np.ndarray] = field(default_factory=list, repr=False)
    start_time: float = 0.0

    @property
    def landing_errors(self) -> list[float]:
        """m between each planned and simulated landing (jumps that did not fail)."""
        return [j.landing_error_m for j in self.jumps if j.landing_error_m is not None]

    @property
    def reward(self) -> float:
        """The episode's return (summed in jump order)."""
        return sum((j.reward for j in self.jumps), 0.0)


def run_episode(
    env: LegJumpEnv,
    policy: PolicyPredictor,
    seed: int = 0,
    terrain: Terrain | None = None,
    video_fps: int | None = None,
) -> Episode:
    """Reset ``env`` (on ``terrain``, default its own choice) and let ``policy`` act until
    the episode ends.

    Args:
        env: the env; built with ``record_trajectory=True``, the episode keeps the trajectory.
        policy: anything with SB3's ``predict``; an :class:`Expert` also gets its landing
            errors measured and may end the episode with no plan; a :class:`Reseedable` one
            is reseeded with ``seed``.
        seed: the reset seed (and the policy's).
        terrain: terrain of this episode.
        video_fps: render frames at this rate (simulated time) for a video (needs the
            trajectory and a ``render_mode``).
    """
    obs, _ = env.reset(seed=seed, options={"terrain": terrain} if terrain else None)
    if isinstance(policy, Reseedable):
        policy.reseed(seed)
    expert = policy if isinstance(policy, Expert) else None
    start = tuple(env.foothold)
    start_time = float(env.sensors.time)
    records: list[JumpRecord] = []
    decisions: list[float] = []
    parts: list[Trajectory] = []
    info: dict[str, Any] = {}
    state = None
    no_plan = False
    while True:
        t0 = time.perf_counter()
        action, state = policy.predict(obs, state, np.array([not decisions]), deterministic=True)
        decisions.append(time.perf_counter() - t0)
        if expert is not None and expert.no_plan:
            no_plan = True
            break
        planned = expert.planned_foothold if expert is not None else None
        obs, reward, terminated, truncated, info = env.step(action)
        if "trajectory" in info:
            parts.append(info["trajectory"])
        error = None
        if planned is not None and info["failure"] is None:
            error = float(math.dist(planned, info["foothold"]))
        records.append(
            JumpRecord(
                len(records) + 1,
                info["segment"],
                tuple(info["foothold"]),
                planned,
                error,
                decisions[-1],
                info["max_torque_ratio"],
                info["clamped_fraction"],
                info["failure"],
                reward,
                info["touchdown_speed"],
                info["touchdown_time"],
                info["stance_peak_force"],
                info["settle_peak_force"],
                tuple(info["landing_violations"]),
            )
        )
        if terminated or truncated:
            break
    success = bool(info.get("is_success", False))
    failure = "no_plan" if no_plan else info.get("failure")
    if not no_plan and not success and failure is None:
        failure = "out_of_jumps"
    trajectory = Trajectory.concatenate(parts) if parts else None
    frames = []
    if video_fps and trajectory is not None:
        frames = env.render_trajectory(trajectory, video_fps)
    return Episode(
        env.terrain,
        tuple(records),
        success,
        failure,
        no_plan,
        tuple(decisions),
        start,
        trajectory,
        frames,
        start_time,
    )
