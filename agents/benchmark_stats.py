"""The numbers of the ``legjump benchmark`` report (:mod:`agents.benchmark`): pooled costs per
policy and robot, and per suite group the interquartile mean of the success rate over seeds and
sets with its stratified-bootstrap interval and the performance profile (rliable)."""

from __future__ import annotations

import contextlib
import warnings
from collections.abc import Iterator
from typing import Any

import numpy as np

from agents.benchmark import NOMINAL, RIG, BenchmarkConfig


def _pooled(cells: list[dict[str, Any]]) -> dict[str, Any]:
    """Success with and without the limits, and the median costs, over the episodes of
    ``cells`` pooled (costs of the successful episodes; landings of every episode)."""
    eps = [e for c in cells for e in c["per_episode"]]
    ok = [e for e in eps if e["success"]]

    def med(values):
        v = [x for x in values if x is not None]
        return float(np.median(v)) if v else None

    def top(values):
        v = [x for x in values if x is not None]
        return float(np.max(v)) if v else None

    speeds = [v for e in eps for v in e["touchdown_speeds"]]
    forces = [f for e in eps for f in e["landing_peak_forces"]]
    decisions = [t for e in eps if not e["no_plan"] for t in e["decision_times_s"]]
    return {
        "episodes": len(eps),
        "success": float(np.mean([e["success"] for e in eps])) if eps else None,
        "success_enforced": float(np.mean([e["success_enforced"] for e in eps])) if eps else None,
        "jumps": med(e["jumps"] for e in ok),
        "impulse_ns": med(e["impulse_ns"] for e in ok),
        "work_j": med(e["work_j"] for e in ok),
        "cost_of_transport": med(e["cost_of_transport"] for e in ok),
        "sim_time_s": med(e["sim_time_s"] for e in ok),
        "touchdown_speed_median": med(speeds),
        "touchdown_speed_max": top(speeds),
        "peak_force_median": med(forces),
        "peak_force_max": top(forces),
        "decision_median_s": med(decisions),
        "decision_p95_s": float(np.percentile(decisions, 95)) if decisions else None,
    }


def score_matrices(
    cells: list[dict[str, Any]], config: BenchmarkConfig, key: str = "success_rate"
) -> dict[str, dict[str, Any]]:
    """Per suite group, per policy: the (seeds × tasks) matrix of ``key`` that rliable takes,
    over the tasks every seed of every policy ran. Groups: the set groups on the nominal
    robot, ``model-error`` (tasks: robot and set, each ``leg-*`` robot) and ``rig``."""
    tasks: dict[str, dict[tuple[str, str], dict[tuple[str, str | None], float]]] = {}
    for c in cells:
        robot, set_name = c["cell"]["robot"], c["cell"]["set"]
        if robot == NOMINAL:
            group = config.group_of(set_name)
        else:
            group = RIG if robot == RIG else "model-error"
        run = (c["cell"]["policy"], c["cell"]["seed"])
        tasks.setdefault(group, {}).setdefault((robot, set_name), {})[run] = c[key]
    out: dict[str, dict[str, Any]] = {}
    for group, by_task in sorted(tasks.items()):
        runs = sorted({r for scores in by_task.values() for r in scores}, key=str)
        common = sorted(t for t, scores in by_task.items() if all(r in scores for r in runs))
        if not common:
            continue
        policies = list(dict.fromkeys(p for p, _ in runs))
        matrices = {}
        for p in policies:
            seeds = [r for r in runs if r[0] == p]
            matrices[p] = {
                "seeds": [s for _, s in seeds],
                "scores": [[by_task[t][r] for t in common] for r in seeds],
            }
        out[group] = {"tasks": [f"{r}/{s}" for r, s in common], "policies": matrices}
    return out


@contextlib.contextmanager
def _global_seed(seed: int) -> Iterator[None]:
    """NumPy's global generator seeded for the block, then put back: rliable's stratified
    bootstrap draws its indices from it (``np.random.choice``), whatever ``random_state`` it
    is given, so only this makes its intervals reproducible."""
    state = np.random.get_state()  # noqa: NPY002 (the legacy global is what rliable reads)
    np.random.seed(seed)  # noqa: NPY002
    try:
        yield
    finally:
        np.random.set_state(state)  # noqa: NPY002


def interval_estimates(
    matrices: dict[str, dict[str, Any]], config: BenchmarkConfig, seed: int = 0
) -> dict[str, dict[str, Any]]:
    """Per group and policy: the interquartile mean of the scores with its 95 % interval
    (rliable's stratified bootstrap over seeds within each task, and over the tasks: with one
    seed a learner's interval is the tasks' spread only), and the performance profile."""
    from rliable import library as rly
    from rliable import metrics

    taus = np.linspace(0.0, 1.0, config.profile_points)
    out: dict[str, dict[str, Any]] = {}
    for group, g in matrices.items():
        scores = {p: np.asarray(m["scores"], dtype=float) for p, m in g["policies"].items()}
        with warnings.catch_warnings(), _global_seed(seed):
            warnings.simplefilter("ignore", FutureWarning)  # arch deprecates random_state
            point, ci = rly.get_interval_estimates(
                scores,
                lambda x: np.array([metrics.aggregate_iqm(x)]),
                reps=config.bootstrap_reps,
                task_bootstrap=True,
                random_state=np.random.RandomState(seed),
            )
            profiles, profile_ci = rly.create_performance_profile(scores, taus)
        out[group] = {
            "tasks": g["tasks"],
            "taus": taus.tolist(),
            "policies": {
                p: {
                    "seeds": g["policies"][p]["seeds"],
                    "per_seed_mean": scores[p].mean(axis=1).tolist(),
                    "iqm": float(point[p][0]),
                    "iqm_ci95": [float(ci[p][0][0]), float(ci[p][1][0])],
                    "profile": profiles[p].tolist(),
                    "profile_ci95": [profile_ci[p][0].tolist(), profile_ci[p][1].tolist()],
                }
                for p in scores
            },
        }
    return out


def aggregate(cells: list[dict[str, Any]], config: BenchmarkConfig) -> dict[str, Any]:
    """The report's numbers: per policy the pooled costs on the cost group (nominal robot)
    and per robot, and the interval estimates per suite group."""
    policies = list(dict.fromkeys(c["cell"]["policy"] for c in cells))
    costs = {}
    for p in policies:
        mine = [c for c in cells if c["cell"]["policy"] == p]
        by_robot = {}
        for robot in dict.fromkeys(c["cell"]["robot"] for c in mine):
            by_robot[robot] = _pooled([c for c in mine if c["cell"]["robot"] == robot])
        nominal = [c for c in mine if c["cell"]["robot"] == NOMINAL]
        cost_cells = [c for c in nominal if config.group_of(c["cell"]["set"]) == config.cost_group]
        costs[p] = {"cost_group": _pooled(cost_cells) if cost_cells else None, "robots": by_robot}
    return {
        "costs": costs,
        "success": interval_estimates(score_matrices(cells, config), config),
        "success_enforced": interval_estimates(
            score_matrices(cells, config, "success_rate_enforced"), config
        ),
    }
