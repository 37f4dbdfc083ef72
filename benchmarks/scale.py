"""Local processes against Ray, at 1 and 2 workers, on a planner suite and an agent suite; and,
from the measured task durations and serial part, an Amdahl projection to 8, 64 and 512 cores.

Each run goes through :func:`agents.parallel.run_jobs` with the episodes of
:func:`agents.evaluate.episode_jobs`, each task timed in its worker. Per run the JSON keeps the
wall time, every task's duration (s) and the scheduling overhead: wall − Σ durations / workers
(worker start-up, set-up, transfers, waiting). Ray is started once before its runs (as a
cluster would be); its start-up is reported apart. The Ray overhead is (wall Ray − wall local)
/ wall local at the same workers (target ≤ 10 % at 2 workers on the planner suite).

The projection (a projection, not a measurement): T(N) = serial + Σ durations / N, where the
serial part is the 2-worker Ray run's wall − Σ durations / 2, for the DAgger data set (1,500
planner episodes) and the comparison benchmark's evaluation (:data:`COMPARISON`), with each
episode's duration the mean measured here, on 2 loaded cores.

    python benchmarks/scale.py [--planner-episodes 60] [--agent-episodes 200]
"""

from __future__ import annotations

import argparse
import functools
import os
import platform
import time
from pathlib import Path
from typing import Any

import numpy as np

from agents.cli import run_script
from agents.evaluate import episode_jobs
from agents.markdown import pipe_table
from agents.parallel import Backend, run_jobs, runtime_env
from agents.stamp import write_result
from agents.suites import Suite, load_suite

OUT = Path(__file__).parent / "results" / "scale.json"

PLANNER = ("planner", "mixed")
"""The planner suite: policy and suite (60 terrains; ``--planner-episodes`` of them)."""

FEATURES = ("flat", "step_up", "step_down", "gap", "slope_up", "slope_down")
AGENT = ("models/bc", Suite("scale-agents", 11, 200, 0.5, FEATURES))
"""The agent suite: the committed BC agent on 200 generated terrains of the mixed suite's
difficulty (no bundled suite has 200)."""

COMPARISON = {"learners": 6, "seeds": 5, "suites": 15, "episodes_per_suite": 60}
"""The comparison benchmark's evaluation (issue 30): learners × seeds × terrain sets and robots,
each an agent suite of 60 episodes, plus the planner on each suite."""

DAGGER_EPISODES = 1500
"""Planner episodes of the DAgger expert data set."""

CORES = (8, 64, 512)


def _timed(fn, task) -> tuple[Any, float]:
    """``fn(task)`` and its duration in the worker (s)."""
    t0 = time.perf_counter()
    result = fn(task)
    return result, time.perf_counter() - t0


def measure(spec: str, suite: Suite, n: int, backend: Backend) -> dict[str, Any]:
    """One run: wall time, task durations, successes and scheduling overhead (s)."""
    fn, tasks, setup = episode_jobs(spec, suite, n)
    t0 = time.perf_counter()
    results = list(run_jobs(functools.partial(_timed, fn), tasks, setup, backend))
    wall = time.perf_counter() - t0
    durations = [d for _, d in results]
    return {
        "backend": "ray" if backend.ray is not None else "local",
        "workers": backend.jobs,
        "wall_s": wall,
        "task_s": durations,
        "task_sum_s": float(sum(durations)),
        "overhead_s": wall - sum(durations) / backend.jobs,
        "successes": [r.success for r, _ in results],
    }


def projection(runs: list[dict[str, Any]], ray_start_s: float) -> dict[str, Any]:
    """Amdahl's T(N) = serial + work / N for the DAgger data set and the comparison's
    evaluation, from the mean episode durations and the 2-worker Ray runs' serial parts (s)."""
    ray2 = {r["suite"]: r for r in runs if r["backend"] == "ray" and r["workers"] == 2}
    mean = {k: float(np.mean(r["task_s"])) for k, r in ray2.items()}
    serial = {k: max(0.0, r["overhead_s"]) + ray_start_s for k, r in ray2.items()}
    c = COMPARISON
    agent_eps = c["learners"] * c["seeds"] * c["suites"] * c["episodes_per_suite"]
    planner_eps = c["suites"] * c["episodes_per_suite"]
    work = {
        "dagger_dataset": DAGGER_EPISODES * mean["planner"],
        "comparison_evaluation": agent_eps * mean["agent"] + planner_eps * mean["planner"],
    }
    serial_of = {
        "dagger_dataset": serial["planner"],
        "comparison_evaluation": serial["planner"] + serial["agent"],
    }
    return {
        "note": "projection from measured means (Amdahl), not a measurement",
        "episode_mean_s": mean,
        "serial_s": serial_of,
        "work_s": work,
        "wall_s": {
            job: {str(n): serial_of[job] + w / n for n in (2, *CORES)} for job, w in work.items()
        },
    }


def table(runs: list[dict[str, Any]], proj: dict[str, Any], ray_start_s: float) -> str:
    """The headline: per run wall and overhead, Ray's overhead against local, the projection."""
    local = {(r["suite"], r["workers"]): r["wall_s"] for r in runs if r["backend"] == "local"}
    rows = []
    for r in runs:
        vs = ""
        if r["backend"] == "ray":
            vs = f"{100 * (r['wall_s'] / local[r['suite'], r['workers']] - 1):+.1f} %"
        rows.append(
            [
                r["suite"],
                len(r["task_s"]),
                r["backend"],
                r["workers"],
                f"{r['wall_s']:.1f}",
                f"{r['task_sum_s']:.1f}",
                f"{r['overhead_s']:.1f}",
                vs,
            ]
        )
    header = [
        "suite",
        "episodes",
        "backend",
        "workers",
        "wall (s)",
        "Σ tasks (s)",
        "scheduling overhead (s)",
        "Ray vs local",
    ]
    lines = [pipe_table(header, rows)]
    lines += ["", f"Ray start-up (once, not in the runs): {ray_start_s:.1f} s.", ""]
    lines += ["Projection (Amdahl, from the means above; not measured): wall time (min)", ""]
    projected = [
        [
            job,
            f"{proj['serial_s'][job]:.1f}",
            f"{proj['work_s'][job] / 60:.1f}",
            *(f"{walls[str(n)] / 60:.2f}" for n in CORES),
        ]
        for job, walls in proj["wall_s"].items()
    ]
    lines.append(
        pipe_table(
            ["job", "serial (s)", "work (core-min)", *(f"{n} cores" for n in CORES)], projected
        )
    )
    return "\n".join(lines)


def main() -> None:
    import ray

    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--planner-episodes", type=int, default=60)
    p.add_argument("--agent-episodes", type=int, default=200)
    args = p.parse_args()
    suites = {
        "planner": (PLANNER[0], load_suite(PLANNER[1]), args.planner_episodes),
        "agent": (AGENT[0], AGENT[1], args.agent_episodes),
    }
    runs = []
    for name, (spec, suite, n) in suites.items():
        for workers in (1, 2):
            runs.append({"suite": name, **measure(spec, suite, n, Backend(workers))})
            print(f"{name} local {workers}: {runs[-1]['wall_s']:.1f} s", flush=True)
    t0 = time.perf_counter()
    ray.init(num_cpus=2, runtime_env=runtime_env(), include_dashboard=False, log_to_driver=False)
    ray_start_s = time.perf_counter() - t0
    try:
        for name, (spec, suite, n) in suites.items():
            for workers in (1, 2):
                runs.append({"suite": name, **measure(spec, suite, n, Backend(workers, ""))})
                print(f"{name} ray {workers}: {runs[-1]['wall_s']:.1f} s", flush=True)
    finally:
        ray.shutdown()
    same = all(
        r["successes"] == next(q["successes"] for q in runs if q["suite"] == r["suite"])
        for r in runs
    )
    proj = projection(runs, ray_start_s)
    text = table(runs, proj, ray_start_s)
    print(text)
    print(f"same successes on every backend: {same}")
    write_result(OUT, {
        "machine": f"{platform.node()}: {os.cpu_count()} cores ({platform.processor() or '?'}),"
                   " shared with other work",
        "planner_suite": f"{PLANNER[0]} on {PLANNER[1]}, first {args.planner_episodes} of 60",
        "agent_suite": f"{AGENT[0]} on {AGENT[1].name}, {args.agent_episodes} episodes",
        "ray_start_s": ray_start_s,
        "same_successes": same,
        "runs": runs,
        "projection": proj,
        "table": text,
    }, indent=2)  # fmt: skip


if __name__ == "__main__":
    raise SystemExit(run_script("scale.py", main))
