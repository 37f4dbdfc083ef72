"""Every policy on every terrain set and robot: the comparison of ``legjump benchmark``.

A **cell** is one policy (one seed of it) on one terrain set with one robot, evaluated by
:func:`agents.evaluate.iter_episodes` and kept as ``DIR/cells/ROBOT/SET/POLICY.json`` (the
summary with its episodes, the commit, the package versions and the machine); a cell whose
file exists with the same policy, episode count and inputs
(:func:`agents.benchmark_cells.inputs_digest`: the code and configs that run its episodes,
the policy's files) is read, not run again, so an interrupted benchmark resumes where it
stopped, and a changed planner, controller or model runs afresh (a planner change only the
planner's rows). This module holds what a run is made of (the config, the terrain sets, the
robots, the policies); :mod:`agents.benchmark_cells` runs and keeps the cells,
:mod:`agents.benchmark_stats` computes the numbers, :mod:`agents.benchmark_report` and
:mod:`agents.benchmark_plot` write the report.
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

import glob
from dataclasses import dataclass
from pathlib import Path
from typing import Any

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
