"""Every policy on every terrain set and robot: the comparison of ``legjump benchmark``.

A **cell** is one policy (one seed of it) on one terrain set with one robot, evaluated by
:func:`agents.evaluate.iter_episodes` and kept as ``DIR/cells/ROBOT/SET/POLICY.json`` (the
summary with its episodes, the commit, the package versions and the machine); a cell whose
file exists with the same policy, episode count and inputs (:func:`inputs_digest`: the code
and configs that run an episode, the policy's files) is read, not run again, so an interrupted
benchmark resumes where it stopped, and a changed planner, controller or model runs afresh
(a planner change only the planner's rows).
The report covers every cell in ``DIR``:

* ``benchmark.json``: each cell's summary (without its episodes) and the aggregates;
* ``benchmark.md``: success per set with the landing limits and without, the costs (impulse,
  work, cost of transport, touchdown speed, peak ground force, decision time), the model-error
  robots and the rig, and every cell;
* ``pareto.png``: success against impulse, peak ground force and decision time (log);
* ``aggregate.png``: per suite group, the interquartile mean of the success rate over seeds
  and sets with a stratified-bootstrap 95 % interval, and the performance profile (rliable).

Terrain sets are data-driven: every bundled suite, and every bundled terrain as a set of one
(``configs/benchmark.yaml`` groups them). Robots: ``leg`` (the nominal robot), each model-error
variant ``leg-*`` (the simulator builds it, the controller and the planner keep ``leg``) and
``rig``, the emulated rig in lockstep (noise, drive lag and the boom; no force sensor, so no
impulse or peak force there).
"""

from __future__ import annotations

import contextlib
import functools
import glob
import hashlib
import json
import math
import os
import platform
import warnings
from collections.abc import Iterator
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np

from agents.evaluate import iter_episodes, summarise
from agents.expert_data import ROLLOUT_PACKAGES, source_digest
from agents.markdown import pipe_table
from agents.stamp import write_result
from agents.suites import Suite, bundled_suites, load_suite
from leg_env.config import bundled_names, config_dir, from_dict, load_yaml
from leg_env.robot import load_robot
from leg_env.terrain import Terrain, load_terrain

NOMINAL = "leg"
RIG = "rig"
RELAXED = "planner-relaxed"
"""The planner with its final-landing speed bounds relaxed to the robot's landing limits."""
CELLS = "cells"


@dataclass(frozen=True)
class BenchmarkConfig:
    """``configs/benchmark.yaml``: the suite groups and the statistics' settings."""

    groups: dict[str, list[str]]
    cost_group: str
    bootstrap_reps: int
    profile_points: int
    relaxed_speed_share: float

    def __post_init__(self) -> None:
        if self.cost_group not in self.groups:
            raise ValueError(f"cost_group {self.cost_group!r} is not a group {sorted(self.groups)}")
        if self.bootstrap_reps < 100 or self.profile_points < 2:
            raise ValueError("bootstrap_reps must be >= 100 and profile_points >= 2")
        if not 0 < self.relaxed_speed_share <= 1:
            raise ValueError(
                f"relaxed_speed_share must be in (0, 1], found {self.relaxed_speed_share}"
            )

    def group_of(self, name: str) -> str:
        return next((g for g, names in self.groups.items() if name in names), "other")


def load_benchmark_config() -> BenchmarkConfig:
    path = config_dir() / "benchmark.yaml"
    return from_dict(BenchmarkConfig, load_yaml(path), str(path))


@dataclass(frozen=True)
class OneTerrain:
    """A bundled terrain as a set of one, with a :class:`Suite`'s interface."""

    name: str
    n_terrains: int = 1
    max_jumps: int | None = None  # the env's budget follows the terrain's length

    def terrain(self, index: int) -> Terrain:
        if index != 0:
            raise IndexError(f"terrain set {self.name!r} has one terrain, asked {index}")
        return load_terrain(self.name)


TerrainSet = Suite | OneTerrain


def terrain_sets() -> dict[str, TerrainSet]:
    """Every bundled suite and every bundled terrain (a set of one), by name."""
    sets: dict[str, TerrainSet] = {name: load_suite(name) for name in bundled_suites()}
    for name in bundled_names("terrains"):
        if name in sets:
            raise ValueError(f"terrain {name!r} has the name of a suite: rename one")
        sets[name] = OneTerrain(name)
    return sets


def robots() -> list[str]:
    """``leg``, its model-error variants ``leg-*`` and the emulated ``rig``."""
    variants = [n for n in bundled_names("robot") if n.startswith(f"{NOMINAL}-")]
    return [NOMINAL, *variants, RIG]


@dataclass(frozen=True)
class PolicyRun:
    """One policy to run: ``label`` (its row), ``seed`` (which of several runs of one learner,
    None for a single one), the ``spec`` for :func:`agents.policies.make_policy` and its
    options."""

    label: str
    seed: str | None
    spec: str
    options: tuple[tuple[str, Any], ...] = ()

    @property
    def tag(self) -> str:
        name = self.label if self.seed is None else f"{self.label}@{self.seed}"
        return name.replace(":", "-").replace("/", "_")


def relaxed_options(config: BenchmarkConfig) -> tuple[tuple[str, Any], ...]:
    """The planner overrides of ``planner-relaxed``: each final-landing speed bound is
    ``relaxed_speed_share`` of the nominal robot's touchdown-speed limit (m/s)."""
    v = round(config.relaxed_speed_share * load_robot(NOMINAL).landing_limits.touchdown_speed, 3)
    return (("final_landing_speed", (v, v)),)


def default_policies() -> list[str]:
    """The planner, the relaxed planner and every committed agent (``models/*/``)."""
    agents = sorted(str(p.parent) for p in Path("models").glob("*/config.yaml"))
    return ["planner", RELAXED, *agents]


def parse_policies(items: list[str], config: BenchmarkConfig) -> list[PolicyRun]:
    """``planner``, ``planner-relaxed``, any policy spec, or ``LABEL=GLOB``: one seed per
    directory the glob matches (``td3=runs/td3-s*``).

    Raises:
        ValueError: naming an item whose glob matches nothing, or a label given twice.
    """
    from agents.policies import check_policy_spec

    runs: list[PolicyRun] = []
    for item in items:
        label, sep, pattern = item.partition("=")
        if sep:
            paths = sorted(glob.glob(pattern))
            if not label or not paths:
                raise ValueError(f"--policies {item!r}: expected LABEL=GLOB matching directories")
            for path in paths:
                check_policy_spec(path)
                runs.append(PolicyRun(label, Path(path).name, path))
        elif item == RELAXED:
            runs.append(PolicyRun(RELAXED, None, "planner", relaxed_options(config)))
        else:
            check_policy_spec(item)
            runs.append(PolicyRun(item.rstrip("/"), None, item))
    tags = [r.tag for r in runs]
    twice = sorted({t for t in tags if tags.count(t) > 1})
    if twice:
        raise ValueError(f"--policies: {twice} given twice")
    return runs


def machine() -> dict[str, Any]:
    """The machine a cell ran on."""
    return {
        "node": platform.node(),
        "system": platform.system(),
        "machine": platform.machine(),
        "processor": platform.processor() or None,
        "cpu_count": os.cpu_count(),
    }


PLANNER_KINDS = ("planner", "nlp")
"""Policy kinds (``KIND[:ARG]``) whose episodes run the planner's code."""


def rollout_packages(spec: str) -> tuple[str, ...]:
    """The packages whose code runs an episode of the policy ``spec``: the env's (physics,
    controller, observation) for every policy, the planner's too for a planner policy."""
    kind = spec.partition(":")[0]
    return ROLLOUT_PACKAGES if kind in PLANNER_KINDS else ("leg_env",)


@functools.cache
def _code_digest(packages: tuple[str, ...]) -> str:
    """SHA-256 (hex) over the source of ``packages`` (:func:`rollout_packages`) and the
    bundled configs' YAML (names and bytes, sorted): every one, but the planner's
    (``configs/planner/``) where ``packages`` leave the planner out."""
    h = hashlib.sha256(source_digest(packages).encode())
    root = config_dir()
    for f in sorted(root.rglob("*.yaml")):
        rel = f.relative_to(root)
        if rel.parts[0] == "planner" and "planners" not in packages:
            continue
        h.update(rel.as_posix().encode() + b"\0" + f.read_bytes())
    return h.hexdigest()


def inputs_digest(spec: str) -> str:
    """SHA-256 (hex) of what a cell of the policy ``spec`` depends on besides its key's
    names: :func:`_code_digest` of its :func:`rollout_packages` (so a planner change leaves
    the learners' cells standing), and the files of the policy where ``spec`` names one (an
    agent directory's top-level files, a model file, ``ALGO:PATH``'s file)."""
    h = hashlib.sha256(_code_digest(rollout_packages(spec)).encode())
    path = Path(spec)
    if not path.exists() and ":" in spec:
        path = Path(spec.split(":", 1)[1])
    files = sorted(p for p in path.iterdir() if p.is_file()) if path.is_dir() else [path]
    for f in files:
        if f.is_file():
            h.update(f.name.encode() + b"\0" + f.read_bytes())
    return h.hexdigest()


def cell_path(out: Path, robot: str, set_name: str, run: PolicyRun) -> Path:
    return out / CELLS / robot / set_name / f"{run.tag}.json"


@contextlib.contextmanager
def rig_backend(robot_name: str = NOMINAL) -> Iterator[dict[str, Any]]:
    """``env_kwargs`` of an env on the emulated rig in lockstep, served from a thread here;
    the link and the emulator are closed on leaving (also on Ctrl-C and SIGTERM)."""
    from leg_env.env_config import load_env_config
    from leg_env.hardware.emulator import RigEmulator
    from leg_env.hardware.rig_io import RigIO

    robot = load_robot(robot_name)
    emulator = RigEmulator(robot, lockstep=True).start()
    io = None
    try:
        io = RigIO(emulator.address, robot, None, load_env_config().timestep, "emulator")
        yield {"io": io}
    finally:
        if io is not None:
            io.close()
        emulator.stop()


def run_cell(
    run: PolicyRun,
    set_name: str,
    terrain_set: TerrainSet,
    robot: str,
    episodes: int,
    jobs: int,
    out: Path,
    provenance: dict[str, Any],
    inputs: str,
) -> dict[str, Any]:
    """The summary of one cell: read from its file if that holds the same run (``inputs``:
    the policy's :func:`inputs_digest`), else evaluated and written (renamed into place, so
    an interrupted cell leaves no file)."""
    path = cell_path(out, robot, set_name, run)
    n = min(episodes, terrain_set.n_terrains)
    key = {
        "policy": run.label,
        "seed": run.seed,
        "spec": run.spec,
        "robot": robot,
        "set": set_name,
        "options": [list(o) for o in run.options],
        "requested": n,
        "inputs": inputs,
    }
    if path.is_file():
        kept = json.loads(path.read_text())
        if kept.get("cell") == json.loads(json.dumps(key)):
            return kept
    options = dict(run.options)
    with contextlib.ExitStack() as stack:
        if robot == RIG:
            env_kwargs = stack.enter_context(rig_backend())
            jobs = 1  # one emulator serves one session
        else:
            env_kwargs = {} if robot == NOMINAL else {"sim_robot": load_robot(robot)}
        episodes = iter_episodes(
            run.spec,
            terrain_set,
            n,
            jobs,
            progress=False,
            env_kwargs=env_kwargs,
            policy_options=options,
        )
        with contextlib.closing(episodes):  # Ctrl-C, SIGTERM: the workers stop here
            results = list(episodes)
    summary = summarise(run.label, set_name, results)
    summary.update(cell=key, provenance=provenance, machine=machine())
    path.parent.mkdir(parents=True, exist_ok=True)
    tmp = path.with_suffix(".tmp")
    tmp.write_text(json.dumps(summary, indent=1))
    tmp.replace(path)
    return summary


def read_cells(out: Path) -> list[dict[str, Any]]:
    """Every kept cell under ``out``, in a stable order."""
    return [json.loads(p.read_text()) for p in sorted((out / CELLS).glob("*/*/*.json"))]


# -- aggregates ------------------------------------------------------------------------------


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


# -- report ---------------------------------------------------------------------------------


def _f(v: float | None, spec: str) -> str:
    return "–" if v is None or (isinstance(v, float) and math.isnan(v)) else format(v, spec)


def markdown(
    cells: list[dict[str, Any]], agg: dict[str, Any], config: BenchmarkConfig, full: bool = True
) -> str:
    """The report: success per set on the nominal robot (without / with the landing limits),
    the costs, the robots, the aggregates, and (``full``) every cell."""
    policies = list(agg["costs"])
    nominal = [c for c in cells if c["cell"]["robot"] == NOMINAL]
    sets = sorted({c["cell"]["set"] for c in nominal}, key=lambda s: (config.group_of(s), s))
    by = {}
    for c in nominal:
        by.setdefault((c["cell"]["policy"], c["cell"]["set"]), []).append(c)

    def rate(p, s):
        cs = by.get((p, s))
        if not cs:
            return "–"
        n = sum(c["episodes"] for c in cs)
        free = sum(c["successes"] for c in cs) / n
        enforced = sum(c["success_rate_enforced"] * c["episodes"] for c in cs) / n
        return f"{free:.2f} / {enforced:.2f}"

    parts = [
        "Success without / with the landing limits (robot YAML `landing_limits`), nominal "
        "robot; episodes per set in the header.",
        pipe_table(
            [
                "policy",
                *[
                    f"{s} ({max(c['episodes'] for c in nominal if c['cell']['set'] == s)})"
                    for s in sets
                ],
            ],
            [[p, *[rate(p, s) for s in sets]] for p in policies],
        ),
    ]
    rows = []
    for p in policies:
        k = agg["costs"][p]["cost_group"]
        if k is None:
            continue
        rows.append(
            [
                p,
                str(k["episodes"]),
                _f(k["success"], ".2f"),
                _f(k["success_enforced"], ".2f"),
                _f(k["jumps"], ".0f"),
                _f(k["impulse_ns"], ".2f"),
                _f(k["work_j"], ".2f"),
                _f(k["cost_of_transport"], ".2f"),
                _f(k["sim_time_s"], ".2f"),
                f"{_f(k['touchdown_speed_median'], '.2f')} / {_f(k['touchdown_speed_max'], '.2f')}",
                f"{_f(k['peak_force_median'], '.0f')} / {_f(k['peak_force_max'], '.0f')}",
                f"{_f(k['decision_median_s'] and k['decision_median_s'] * 1e3, '.3f')} / "
                f"{_f(k['decision_p95_s'] and k['decision_p95_s'] * 1e3, '.3f')}",
            ]
        )
    parts += [
        f"Costs on the `{config.cost_group}` sets, nominal robot, episodes pooled: medians over "
        "successful episodes (impulse ∫‖F‖ dt over stances, positive joint work, cost of "
        "transport, simulated time to the goal); touchdown speed and peak normal ground force "
        "over every landing, median / max.",
        pipe_table(
            [
                "policy",
                "episodes",
                "success",
                "success (limits)",
                "jumps",
                "impulse (N s)",
                "work (J)",
                "CoT",
                "sim time (s)",
                "touchdown speed (m/s)",
                "peak force (N)",
                "decision median / p95 (ms)",
            ],
            rows,
        ),
    ]
    robot_names = list(dict.fromkeys(c["cell"]["robot"] for c in cells))
    rows = []
    for p in policies:
        r = agg["costs"][p]["robots"]
        cells_p = [
            f"{_f(r[x]['success'], '.2f')} / {_f(r[x]['success_enforced'], '.2f')} "
            f"({r[x]['episodes']})"
            if x in r
            else "–"
            for x in robot_names
        ]
        rows.append([p, *cells_p])
    parts += [
        "Success without / with the landing limits per robot, pooled over the sets each ran "
        "(episodes in brackets): the model-error robots (`leg-*`: the simulator builds it, the "
        "controller and the planner keep `leg`) and the emulated rig in lockstep.",
        pipe_table(["policy", *robot_names], rows),
    ]
    for name, est in (
        ("success", agg["success"]),
        ("success with the limits", agg["success_enforced"]),
    ):
        rows = []
        for group, g in est.items():
            for p, v in g["policies"].items():
                lo, hi = v["iqm_ci95"]
                seeds = len(v["seeds"])
                rows.append(
                    [
                        group,
                        p,
                        str(seeds),
                        str(len(g["tasks"])),
                        f"{v['iqm']:.2f}",
                        f"[{lo:.2f}, {hi:.2f}]",
                        " ".join(f"{m:.2f}" for m in v["per_seed_mean"]),
                    ]
                )
        parts += [
            f"Interquartile mean of the {name} rate per suite group (rliable; 95 % stratified-"
            "bootstrap interval over seeds and tasks; one seed: the tasks' spread only).",
            pipe_table(
                ["group", "policy", "seeds", "tasks", "IQM", "95 % CI", "per-seed mean"], rows
            ),
        ]
    if not full:
        return "\n\n".join(parts) + "\n"
    rows = [
        [
            c["cell"]["policy"] + (f"@{c['cell']['seed']}" if c["cell"]["seed"] else ""),
            c["cell"]["robot"],
            c["cell"]["set"],
            str(c["episodes"]),
            f"{c['success_rate']:.2f}",
            f"{c['success_rate_enforced']:.2f}",
            str(c["no_plan"]),
            _f(c["impulse_ns"]["median"], ".2f"),
            _f(c["touchdown_speed"]["max"], ".2f"),
            _f(c["landing_peak_force"]["max"], ".0f"),
            _f(c["decision_time_s"]["median"] and c["decision_time_s"]["median"] * 1e3, ".3f"),
            ", ".join(f"{k} {v}" for k, v in sorted(c["failures"].items(), key=str)) or "–",
            (c["provenance"]["git_commit"] or "–")[:8],
        ]
        for c in cells
    ]
    parts += [
        "Every cell (impulse: median of successes; speed, force: max over landings).",
        pipe_table(
            [
                "policy",
                "robot",
                "set",
                "episodes",
                "success",
                "success (limits)",
                "no plan",
                "impulse (N s)",
                "touchdown speed max",
                "peak force max (N)",
                "decision median (ms)",
                "failures",
                "commit",
            ],
            rows,
        ),
    ]
    return "\n\n".join(parts) + "\n"


def slim(cell: dict[str, Any]) -> dict[str, Any]:
    """A cell without its episodes, but with each episode's outcome."""
    out = {k: v for k, v in cell.items() if k != "per_episode"}
    out["episode_success"] = [e["success"] for e in cell["per_episode"]]
    return out


def write_report(out: Path, config: BenchmarkConfig) -> dict[str, Path]:
    """``benchmark.json``, ``benchmark.md``, ``pareto.png`` and ``aggregate.png`` of every
    cell in ``out``."""
    from agents.benchmark_plot import plot_aggregate, plot_pareto

    cells = read_cells(out)
    agg = aggregate(cells, config)
    paths = {
        "json": out / "benchmark.json",
        "md": out / "benchmark.md",
        "pareto": out / "pareto.png",
        "aggregate": out / "aggregate.png",
    }
    md = markdown(cells, agg, config)
    report = {
        "cells": [slim(c) for c in cells],
        "aggregates": agg,
        "table": markdown(cells, agg, config, full=False),
    }
    write_result(paths["json"], report)  # stamped: this run's commit, versions, machine
    paths["md"].write_text(md)
    plot_pareto(agg["costs"], config.cost_group, paths["pareto"])
    plot_aggregate(agg, paths["aggregate"])
    return paths
