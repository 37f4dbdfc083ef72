"""Run a policy over an evaluation suite and summarise it (JSON, markdown table, PNG).

The same code runs the planner, the random baseline and SB3 checkpoints (anything with SB3's
``predict``). Episodes where the planner finds no plan at all are counted as ``no_plan``: the
expert defines a suite's feasible subset, and ``success_rate_feasible`` is measured on it.
"""

from __future__ import annotations

import json
import math
import multiprocessing as mp
import signal
from collections import Counter
from collections.abc import Iterator
from dataclasses import asdict, dataclass, field
from pathlib import Path
from typing import Any

import numpy as np
from tqdm import tqdm

from agents.policies import make_policy
from agents.suites import Suite
from leg_env.env import LegJumpEnv
from leg_env.episode import Episode, run_episode

Z_95 = 1.959964
"""Two-sided 95 % normal quantile for the Wilson interval."""


@dataclass(frozen=True)
class EpisodeResult:
    """One episode. Times in s, distances in m."""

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


def episode_result(index: int, episode: Episode) -> EpisodeResult:
    """The summary of ``episode`` (the ``index``-th of its suite) that ``results.json`` keeps."""
    jumps = episode.jumps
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
    )


# -- workers ----------------------------------------------------------------------------------

_WORKER: dict[str, Any] = {}


def _init_worker(policy_spec: str, env_kwargs: dict[str, Any], policy_options: dict) -> None:
    env = LegJumpEnv(**env_kwargs)
    _WORKER["env"] = env
    _WORKER["policy"] = make_policy(policy_spec, env, **policy_options)


def _init_pool_worker(*args: Any) -> None:
    """A pool worker leaves Ctrl-C to the main process, which stops the pool."""
    signal.signal(signal.SIGINT, signal.SIG_IGN)
    _init_worker(*args)


def _run_index(args: tuple[Suite, int, int]) -> EpisodeResult:
    suite, index, seed = args
    episode = run_episode(_WORKER["env"], _WORKER["policy"], seed, suite.terrain(index))
    return episode_result(index, episode)


def iter_episodes(
    policy_spec: str,
    suite: Suite,
    episodes: int | None = None,
    jobs: int = 1,
    seed: int = 0,
    progress: bool = True,
    env_kwargs: dict[str, Any] | None = None,
    policy_options: dict[str, Any] | None = None,
) -> Iterator[EpisodeResult]:
    """Run ``policy_spec`` on the first ``episodes`` terrains of ``suite``; yield the episodes
    in suite order as they finish.

    Args:
        policy_spec: see :func:`agents.policies.make_policy`.
        suite: the terrains.
        episodes: how many (default: all of the suite).
        jobs: worker processes, >= 1 (episodes are independent; results do not depend on it).
        seed: base seed of the env and policy per episode (episode i uses ``seed + i``).
        progress: show a progress bar.
        env_kwargs: extra :class:`LegJumpEnv` arguments.
        policy_options: extra policy constructor arguments.

    Closing the iterator (or an exception while it waits: Ctrl-C, SIGTERM) terminates the
    worker processes at once, so a caller can summarise what it has so far.
    """
    n = suite.n_terrains if episodes is None else episodes
    if not 1 <= n <= suite.n_terrains:
        raise ValueError(f"episodes must be in [1, {suite.n_terrains}], found {n}")
    if jobs < 1:
        raise ValueError(f"jobs must be >= 1, found {jobs}")
    env_kwargs = dict(env_kwargs or {})
    if suite.max_jumps is not None:  # the suite's jump budget, unless the caller sets one
        env_kwargs.setdefault("max_jumps", suite.max_jumps)
    policy_options = dict(policy_options or {})
    tasks = [(suite, i, seed + i) for i in range(n)]
    init = (policy_spec, env_kwargs, policy_options)
    with tqdm(
        total=n, desc=f"{policy_spec} on {suite.name}", disable=not progress, unit="ep"
    ) as bar:
        if jobs == 1:
            _init_worker(*init)
            for task in tasks:
                yield _run_index(task)
                bar.update()
            return
        pool = mp.get_context("spawn").Pool(jobs, _init_pool_worker, init)
        try:
            for result in pool.imap(_run_index, tasks):
                yield result
                bar.update()
            pool.close()
        finally:
            pool.terminate()
            pool.join()


def evaluate(policy_spec: str, suite: Suite, *args: Any, **kwargs: Any) -> dict[str, Any]:
    """The summary (:func:`summarise`, with the per-episode results) of all episodes of
    :func:`iter_episodes`, which takes the same arguments."""
    results = list(iter_episodes(policy_spec, suite, *args, **kwargs))
    return summarise(policy_spec, suite.name, results)


def wilson_interval(successes: int, n: int) -> tuple[float, float]:
    """95 % Wilson score interval of a success rate."""
    if n == 0:
        return (0.0, 1.0)
    p = successes / n
    d = 1 + Z_95**2 / n
    centre = (p + Z_95**2 / (2 * n)) / d
    half = Z_95 * math.sqrt(p * (1 - p) / n + Z_95**2 / (4 * n * n)) / d
    # it contains p; at p = 0 or 1 the rounding of centre ± half can miss it by 1e-16
    return (min(p, max(0.0, centre - half)), max(p, min(1.0, centre + half)))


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
    feasible = [r for r in results if not r.no_plan]
    s_feasible = sum(r.success for r in feasible)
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
        "failures": dict(Counter(r.failure for r in results if not r.success)),
        "per_episode": [asdict(r) for r in results],
    }


def markdown_table(summaries: list[dict[str, Any]]) -> str:
    """One row per policy: the numbers a reader compares."""

    def fmt(v, spec=".3f"):
        return "–" if v is None else format(v, spec)

    lines = [
        "| policy | suite | episodes | success | 95 % CI | no plan | success (feasible) | "
        "jumps (median) | landing error median (m) | torque ratio max | clamped max | "
        "decision median / p95 (s) | first decision median (s) | "
        "later decisions median / max (s) |",
        "|---|---|---|---|---|---|---|---|---|---|---|---|---|---|",
    ]
    for s in summaries:
        lo, hi = s["success_ci95"]
        dt = s["decision_time_s"]
        first, later = s["first_decision_time_s"], s["later_decision_time_s"]
        lines.append(
            f"| {s['policy']} | {s['suite']} | {s['episodes']} | {s['success_rate']:.2f} | "
            f"[{lo:.2f}, {hi:.2f}] | {s['no_plan']} | {fmt(s['success_rate_feasible'], '.2f')} | "
            f"{fmt(s['jumps_used']['median'], '.0f')} | {fmt(s['landing_error_m']['median'])} | "
            f"{fmt(s['max_torque_ratio']['max'], '.2f')} | "
            f"{fmt(s['clamped_fraction']['max'], '.2f')} | "
            f"{fmt(dt['median'], '.4f')} / {fmt(dt['p95'], '.4f')} | "
            f"{fmt(first['median'], '.4f')} | "
            f"{fmt(later['median'], '.4f')} / {fmt(later['max'], '.4f')} |"
        )
    return "\n".join(lines)


def write_results(
    summary: dict[str, Any], out_dir: str | Path, plot: bool = True
) -> dict[str, Path]:
    """``results.json``, ``results.md`` and (with ``plot``) ``results.png`` in ``out_dir``."""
    out = Path(out_dir)
    out.mkdir(parents=True, exist_ok=True)
    paths = {"json": out / "results.json", "md": out / "results.md"}
    paths["json"].write_text(json.dumps(summary, indent=2))
    paths["md"].write_text(markdown_table([summary]) + "\n")
    if plot:
        from agents.plot import plot_results

        paths["png"] = plot_results(summary, out / "results.png")
    return paths
