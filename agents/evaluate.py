"""Run a policy over an evaluation suite and summarise it (JSON, markdown table, PNG).

The same code runs the planner, the random baseline and SB3 checkpoints (anything with SB3's
``predict``). Episodes where the planner finds no plan at all are counted as ``no_plan``: the
expert defines a suite's feasible subset, and ``success_rate_feasible`` is measured on it.

Each episode also records its costs (:class:`EpisodeResult`): the impulse ∫‖F‖ dt over its
stances (the planner's objective), the joints' positive mechanical work and the cost of
transport, each landing's touchdown speed and peak ground force against the robot's
``landing_limits`` (success with them enforced is ``success_rate_enforced``), the worst torque
ratio and clamped share, jumps, simulated time and decision times.
"""

from __future__ import annotations

from collections import Counter
from collections.abc import Callable, Iterator
from dataclasses import asdict, dataclass, field
from pathlib import Path
from typing import Any

import numpy as np

from agents.markdown import pipe_table
from agents.parallel import Backend, Setup, ShippedAgent, landed, run_jobs, ship_agent
from agents.policies import make_policy
from agents.stamp import write_result
from agents.suites import Suite
from leg_env.control import Phase, Trajectory
from leg_env.env import LegJumpEnv
from leg_env.episode import Episode, run_episode
from leg_env.robot import GRAVITY


@dataclass(frozen=True)
class EpisodeResult:
    """One episode. Times in s, distances in m, forces in N, energies in J.

    Attributes:
        impulse_ns: ∫‖F‖ dt (N s) of the measured ground force over the stance ticks (not the
            settles): the planner's objective; None where the backend measures no force (the
            rig) or no trajectory was recorded.
        work_j: positive mechanical work of the joints, Σ max(τ·Δq, 0) over every tick and
            joint (J; the torque is held over a tick, so τ·Δq is the tick's work exactly).
        distance_m: x of the last foothold minus the start's.
        cost_of_transport: work_j / (m g distance_m) with the simulated robot's mass; None
            when the robot moved less than :data:`MIN_TRANSPORT_M` forward.
        touchdown_speeds: CoM speed (m/s) at each touchdown.
        landing_peak_forces: per touchdown, the peak normal ground force (N) of the contact
            it begins (the next stance, or the settle on the goal); None where unmeasured.
        landing_violations: per jump, the ``landing_limits`` it exceeded (the env's
            ``info["landing_violations"]``).
        success_enforced: success, and no limit exceeded: the outcome with
            ``enforce_landing_limits`` (the same episode up to its first violation).
        sim_time_s: simulated s from the first jump to the last touchdown (to the goal, on
            success).
    """

    index: int
    terrain: str
    success: bool
    no_plan: bool
    failure: str | None
    jumps: int
    reward: float
    max_torque_ratio: float
    clamped_fraction: float
    landing_errors: list[float] = field(default_factory=list)
    decision_times_s: list[float] = field(default_factory=list)
    impulse_ns: float | None = None
    work_j: float | None = None
    distance_m: float = 0.0
    cost_of_transport: float | None = None
    touchdown_speeds: list[float] = field(default_factory=list)
    landing_peak_forces: list[float | None] = field(default_factory=list)
    landing_violations: list[list[str]] = field(default_factory=list)
    success_enforced: bool = False
    sim_time_s: float = 0.0


MIN_TRANSPORT_M = 0.05
"""m: an episode that moved less forward has no cost of transport (it would divide by ~0)."""


def tick_length(trajectory: Trajectory) -> float:
    """The control period (s) of a recorded trajectory (its ticks are uniform)."""
    return float(np.median(np.diff(trajectory.t))) if len(trajectory.t) > 1 else 0.0


def stance_impulse(trajectory: Trajectory) -> float | None:
    """∫‖F‖ dt (N s) of the measured ground force over the stance ticks; None where the
    backend measured no force (NaN)."""
    stance = trajectory.phase == Phase.STANCE
    grf = trajectory.grf[stance]
    if np.isnan(grf).any():
        return None
    return float(np.linalg.norm(grf, axis=1).sum() * tick_length(trajectory))


def positive_work(trajectory: Trajectory) -> float:
    """Σ max(τ·Δq, 0) (J) over ticks and joints: row k's torque acts from reading k to k+1."""
    dq = np.diff(trajectory.q, axis=0)
    return float(np.maximum(trajectory.tau[:-1] * dq, 0.0).sum())


def episode_result(index: int, episode: Episode, mass: float | None = None) -> EpisodeResult:
    """The summary of ``episode`` (the ``index``-th of its suite) that ``results.json`` keeps;
    ``mass`` (kg, the simulated robot's) gives the cost of transport."""
    jumps = episode.jumps
    traj = episode.trajectory
    work = positive_work(traj) if traj is not None else None
    distance = (jumps[-1].foothold[0] - episode.start_foothold[0]) if jumps else 0.0
    cot = None
    if work is not None and mass is not None and distance >= MIN_TRANSPORT_M:
        cot = work / (mass * GRAVITY * distance)
    landed = [i for i, j in enumerate(jumps) if j.touchdown_speed is not None]
    forces = [
        jumps[i + 1].stance_peak_force if i + 1 < len(jumps) else jumps[i].settle_peak_force
        for i in landed
    ]
    violations = [list(j.landing_violations) for j in jumps]
    return EpisodeResult(
        index,
        episode.terrain.name,
        episode.success,
        episode.no_plan,
        episode.failure,
        len(jumps),
        episode.reward,
        max((j.max_torque_ratio for j in jumps), default=0.0),
        max((j.clamped_fraction for j in jumps), default=0.0),
        episode.landing_errors,
        list(episode.decision_times_s),
        stance_impulse(traj) if traj is not None else None,
        work,
        float(distance),
        cot,
        [jumps[i].touchdown_speed for i in landed],
        forces,
        violations,
        episode.success and not any(violations),
        (jumps[-1].touchdown_time - episode.start_time) if jumps else 0.0,
    )


# -- workers ----------------------------------------------------------------------------------

_WORKER: dict[str, Any] = {}


def _init_worker(policy: str | ShippedAgent, env_kwargs: dict[str, Any], options: dict) -> None:
    env = LegJumpEnv(**env_kwargs)
    _WORKER["env"] = env
    _WORKER["policy"] = make_policy(landed(policy), env, **options)


def _run_index(args: tuple[Suite, int, int]) -> EpisodeResult:
    suite, index, seed = args
    env = _WORKER["env"]
    episode = run_episode(env, _WORKER["policy"], seed, suite.terrain(index))
    return episode_result(index, episode, env.sim_robot.mass)


def iter_episodes(
    policy_spec: str,
    suite: Suite,
    episodes: int | None = None,
    jobs: int = 1,
    seed: int = 0,
    progress: bool = True,
    env_kwargs: dict[str, Any] | None = None,
    policy_options: dict[str, Any] | None = None,
    ray: str | None = None,
) -> Iterator[EpisodeResult]:
    """Run ``policy_spec`` on the first ``episodes`` terrains of ``suite``; yield the episodes
    in suite order as they finish.

    Args:
        policy_spec: see :func:`agents.policies.make_policy`.
        suite: the terrains.
        episodes: how many (default: all of the suite).
        jobs: worker processes, or Ray tasks at once, >= 1 (episodes are independent; results
            do not depend on it).
        seed: base seed of the env and policy per episode (episode i uses ``seed + i``).
        progress: show a progress bar.
        env_kwargs: extra :class:`LegJumpEnv` arguments (``record_trajectory`` defaults to
            True here: the impulse and the work are measured on the trajectory).
        policy_options: extra policy constructor arguments.
        ray: None for local processes, else the Ray to run on (:class:`agents.parallel.Backend`).

    Closing the iterator (or an exception while it waits: Ctrl-C, SIGTERM) stops the workers
    at once (:func:`agents.parallel.run_jobs`), so a caller can summarise what it has so far.
    """
    n = suite.n_terrains if episodes is None else episodes
    if not 1 <= n <= suite.n_terrains:
        raise ValueError(f"episodes must be in [1, {suite.n_terrains}], found {n}")
    backend = Backend(jobs, ray)
    fn, tasks, setup = episode_jobs(policy_spec, suite, n, seed, env_kwargs, policy_options)
    return run_jobs(fn, tasks, setup, backend, progress, f"{policy_spec} on {suite.name}")


def episode_jobs(
    policy_spec: str,
    suite: Suite,
    n: int,
    seed: int = 0,
    env_kwargs: dict[str, Any] | None = None,
    policy_options: dict[str, Any] | None = None,
) -> tuple[Callable[[Any], EpisodeResult], list[tuple[Suite, int, int]], Setup]:
    """What :func:`iter_episodes` runs (the arguments of :func:`agents.parallel.run_jobs`):
    the episode function, one task per terrain, and the workers' set-up."""
    tasks = [(suite, i, seed + i) for i in range(n)]
    env_kwargs = {"record_trajectory": True, **(env_kwargs or {})}
    if suite.max_jumps is not None:  # the suite's jump budget, unless the caller sets one
        env_kwargs.setdefault("max_jumps", suite.max_jumps)
    args = (ship_agent(policy_spec), env_kwargs, dict(policy_options or {}))
    return _run_index, tasks, Setup(_init_worker, args)


def evaluate(policy_spec: str, suite: Suite, *args: Any, **kwargs: Any) -> dict[str, Any]:
    """The summary (:func:`summarise`, with the per-episode results) of all episodes of
    :func:`iter_episodes`, which takes the same arguments."""
    results = list(iter_episodes(policy_spec, suite, *args, **kwargs))
    return summarise(policy_spec, suite.name, results)


def wilson_interval(successes: int, n: int) -> tuple[float, float]:
    """95 % Wilson score interval of a success rate (SciPy's ``binomtest``); (0, 1) without
    episodes."""
    from scipy.stats import binomtest

    if n == 0:
        return (0.0, 1.0)
    ci = binomtest(successes, n).proportion_ci(confidence_level=0.95, method="wilson")
    return (float(ci.low), float(ci.high))


def _stats(values: list[float]) -> dict[str, float | None]:
    if not values:
        return {"median": None, "p95": None, "max": None}
    a = np.asarray(values, dtype=float)
    return {
        "median": float(np.median(a)),
        "p95": float(np.percentile(a, 95)),
        "max": float(a.max()),
    }


def summarise(
    policy: str, suite: str, results: list[EpisodeResult], partial: bool = False
) -> dict[str, Any]:
    """Aggregate episode results into the ``results.json`` structure; ``partial`` marks a run
    that was stopped before its last episode."""
    n = len(results)
    successes = sum(r.success for r in results)
    enforced = sum(r.success_enforced for r in results)
    feasible = [r for r in results if not r.no_plan]
    s_feasible = sum(r.success for r in feasible)
    done = [r for r in results if r.success]

    def known(values):
        return [float(v) for v in values if v is not None]

    return {
        "policy": policy,
        "suite": suite,
        "partial": partial,
        "episodes": n,
        "successes": successes,
        "success_rate": successes / n if n else 0.0,
        "success_ci95": list(wilson_interval(successes, n)),
        "no_plan": n - len(feasible),
        "success_rate_feasible": s_feasible / len(feasible) if feasible else None,
        "success_ci95_feasible": list(wilson_interval(s_feasible, len(feasible))),
        "jumps_used": _stats([float(r.jumps) for r in results if r.success]),
        "landing_error_m": _stats([e for r in results for e in r.landing_errors]),
        "max_torque_ratio": _stats([r.max_torque_ratio for r in feasible]),
        "clamped_fraction": _stats([r.clamped_fraction for r in feasible]),
        "decision_time_s": _stats([t for r in feasible for t in r.decision_times_s]),
        # the first decision of an episode (the planner's first plan) and the later ones (its
        # replans after each landing): two clusters a pooled median falls between
        "first_decision_time_s": _stats(
            [r.decision_times_s[0] for r in feasible if r.decision_times_s]
        ),
        "later_decision_time_s": _stats([t for r in feasible for t in r.decision_times_s[1:]]),
        # costs: of the successful episodes (a failure's cost is not comparable), landings of
        # every episode (a hard landing matters where it ends in failure too)
        "success_rate_enforced": enforced / n if n else 0.0,
        "success_ci95_enforced": list(wilson_interval(enforced, n)),
        "hard_landings": sum(any(r.landing_violations) for r in results),
        "impulse_ns": _stats(known(r.impulse_ns for r in done)),
        "work_j": _stats(known(r.work_j for r in done)),
        "cost_of_transport": _stats(known(r.cost_of_transport for r in done)),
        "sim_time_s": _stats([r.sim_time_s for r in done]),
        "touchdown_speed": _stats([v for r in results for v in r.touchdown_speeds]),
        "landing_peak_force": _stats(known(f for r in results for f in r.landing_peak_forces)),
        "failures": dict(Counter(r.failure for r in results if not r.success)),
        "per_episode": [asdict(r) for r in results],
    }


def markdown_table(summaries: list[dict[str, Any]]) -> str:
    """One row per policy: the numbers a reader compares (costs: medians over successful
    episodes; landings: over every touchdown)."""

    def fmt(v, spec=".3f"):
        return "–" if v is None else format(v, spec)

    header = [
        "policy",
        "suite",
        "episodes",
        "success",
        "95 % CI",
        "success (landing limits)",
        "no plan",
        "success (feasible)",
        "jumps (median)",
        "impulse (N s)",
        "work (J)",
        "CoT",
        "sim time (s)",
        "touchdown speed median / max (m/s)",
        "peak force median / max (N)",
        "landing error median (m)",
        "torque ratio max",
        "clamped max",
        "decision median / p95 (s)",
        "first decision median (s)",
        "later decisions median / max (s)",
    ]
    rows = []
    for s in summaries:
        lo, hi = s["success_ci95"]
        dt = s["decision_time_s"]
        first, later = s["first_decision_time_s"], s["later_decision_time_s"]
        speed, force = s["touchdown_speed"], s["landing_peak_force"]
        rows.append(
            [
                s["policy"],
                s["suite"],
                s["episodes"],
                f"{s['success_rate']:.2f}",
                f"[{lo:.2f}, {hi:.2f}]",
                f"{s['success_rate_enforced']:.2f}",
                s["no_plan"],
                fmt(s["success_rate_feasible"], ".2f"),
                fmt(s["jumps_used"]["median"], ".0f"),
                fmt(s["impulse_ns"]["median"], ".2f"),
                fmt(s["work_j"]["median"], ".2f"),
                fmt(s["cost_of_transport"]["median"], ".2f"),
                fmt(s["sim_time_s"]["median"], ".2f"),
                f"{fmt(speed['median'], '.2f')} / {fmt(speed['max'], '.2f')}",
                f"{fmt(force['median'], '.0f')} / {fmt(force['max'], '.0f')}",
                fmt(s["landing_error_m"]["median"]),
                fmt(s["max_torque_ratio"]["max"], ".2f"),
                fmt(s["clamped_fraction"]["max"], ".2f"),
                f"{fmt(dt['median'], '.4f')} / {fmt(dt['p95'], '.4f')}",
                fmt(first["median"], ".4f"),
                f"{fmt(later['median'], '.4f')} / {fmt(later['max'], '.4f')}",
            ]
        )
    return pipe_table(header, rows)


def write_results(
    summary: dict[str, Any], out_dir: str | Path, plot: bool = True
) -> dict[str, Path]:
    """``results.json`` (stamped with the commit, packages and machine:
    :func:`agents.stamp.write_result`), ``results.md`` and (with ``plot``) ``results.png`` in
    ``out_dir``."""
    out = Path(out_dir)
    out.mkdir(parents=True, exist_ok=True)
    paths = {
        "json": write_result(out / "results.json", summary, indent=2),
        "md": out / "results.md",
    }
    paths["md"].write_text(markdown_table([summary]) + "\n")
    if plot:
        from agents.plot import plot_results

        paths["png"] = plot_results(summary, out / "results.png")
    return paths
