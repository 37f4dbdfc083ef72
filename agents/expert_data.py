"""Expert data: labelled episodes of the MIQCP planner, collected in parallel and cached.

The expert is :class:`planners.policy.PlannerPolicy` (replanning from every touchdown). A
*labelled episode* rolls out on one generated terrain; at each state the expert plans from the
env's true state and its action (mapped to [-1, 1]) is the label, and the action executed is
the expert's with probability β, else the learner's (β = 1: a pure expert rollout). A state
where the expert found no plan is kept in the data with ``has_plan = False`` and left out of
training. Data sets of expert episodes are cached on disk (``$LEGJUMP_CACHE/expert/``, keyed by
the terrains, the configs, the episode settings and the source of the code that runs them), so
a second run reuses them and a changed controller or planner does not. Like the SDP cache
(:mod:`planners.miqcp.sdp_cache`), every entry holds its key, the format version and a SHA-256
checksum of its arrays, and is checked on load: a truncated, foreign or edited file is
collected afresh and replaced, with a warning naming it.
"""

from __future__ import annotations

import hashlib
import importlib
import json
import logging
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np

from agents.curriculum import stream_rng, stream_terrains
from agents.imitation_config import ImitationConfig
from agents.parallel import Backend, Setup, ShippedAgent, landed, run_jobs, ship_agent
from leg_env.checked_npz import read_entry, write_entry
from leg_env.config import to_dict
from leg_env.env import LegJumpEnv
from leg_env.terrain import Terrain, generate_terrain

log = logging.getLogger(__name__)

DATASET_VERSION = 2
"""Bumped when what a cached data set holds changes (2: entries carry their key, this version
and a checksum)."""


@dataclass(frozen=True)
class LabelledData:
    """States with the expert's action, row by row.

    Attributes:
        obs: observations, (N, obs_dim).
        actions: the expert's actions in [-1, 1] units, (N, 10); meaningless where not has_plan.
        has_plan: whether the expert had a plan from that very state.
        episode: the index of the episode each row came from.
        success: per episode, whether it reached the goal.
        planning_time_s: per episode, the expert's total decision time (s).
    """

    obs: np.ndarray
    actions: np.ndarray
    has_plan: np.ndarray
    episode: np.ndarray
    success: np.ndarray
    planning_time_s: np.ndarray

    def save(self, path: Path, key: str) -> None:
        """A checked cache entry at ``path`` (:func:`leg_env.checked_npz.write_entry`)."""
        arrays = {k: getattr(self, k) for k in self.__dataclass_fields__}
        write_entry(path, key, DATASET_VERSION, arrays, compress=True)

    @classmethod
    def load(cls, path: Path, key: str) -> LabelledData:
        """The entry at ``path``, checked against ``key``, the version and its checksum.

        Raises:
            ValueError: saying what is wrong with the file (unreadable, a missing array, another
                key or version, a checksum or row-count mismatch).
        """
        data = cls(**read_entry(path, key, DATASET_VERSION, tuple(cls.__dataclass_fields__)))
        rows = {len(data.obs), len(data.actions), len(data.has_plan), len(data.episode)}
        if len(rows) != 1 or len(data.success) != len(data.planning_time_s):
            raise ValueError("arrays of different lengths")
        return data

    @classmethod
    def concatenate(cls, parts: list[LabelledData]) -> LabelledData:
        """Rows of all parts; episode indices renumbered so they stay distinct."""
        offset, episodes = 0, []
        for p in parts:
            episodes.append(p.episode + offset)
            offset += len(p.success)
        return cls(
            np.concatenate([p.obs for p in parts]),
            np.concatenate([p.actions for p in parts]),
            np.concatenate([p.has_plan for p in parts]),
            np.concatenate(episodes),
            np.concatenate([p.success for p in parts]),
            np.concatenate([p.planning_time_s for p in parts]),
        )


@dataclass(frozen=True)
class EpisodeTask:
    """One labelled episode: the terrain, β, the learner's agent directory (None: the expert
    acts throughout), and the seeds of the env and of the β draws."""

    terrain: Terrain
    beta: float
    learner: str | None
    env_seed: int
    mix_seed: tuple[int, ...]


# -- workers ----------------------------------------------------------------------------------

_WORKER: dict[str, Any] = {}


def _init_worker(
    expert_mode: str, planner_options: dict[str, Any], learners: dict[str, str | ShippedAgent]
) -> None:
    """A worker's env and expert; ``learners`` maps each task's learner directory to what
    travelled of it (:func:`agents.parallel.ship_agent`)."""
    from planners.policy import PlannerPolicy

    env = LegJumpEnv()
    expert = PlannerPolicy(env, expert_mode, **planner_options)
    _WORKER.update(env=env, expert=expert, shipped=learners, learners={})


def _learner(path: str):
    from agents.policies import make_policy

    learners = _WORKER["learners"]
    if path not in learners:
        learners.clear()  # one round's learner at a time
        learners[path] = make_policy(landed(_WORKER["shipped"][path]), _WORKER["env"])
    return learners[path]


def to_unit(action: np.ndarray, low: np.ndarray, high: np.ndarray) -> np.ndarray:
    """A physical action in the [-1, 1] units of :func:`leg_env.wrappers.normalize_action`."""
    return (2.0 * (np.asarray(action, np.float64) - low) / (high - low) - 1.0).astype(np.float32)


def labelled_episode(task: EpisodeTask) -> tuple[list, list, list, bool, float]:
    """Roll one episode out in the worker's env; returns (obs, labels, has_plan, success,
    expert decision time in s)."""
    env, expert = _WORKER["env"], _WORKER["expert"]
    learner = _learner(task.learner) if task.learner is not None else None
    low, high = env.action_space.low, env.action_space.high
    rng = np.random.default_rng(list(task.mix_seed))
    obs, _ = env.reset(seed=task.env_seed, options={"terrain": task.terrain})
    observations, labels, planned = [], [], []
    success, planning = False, 0.0
    while True:
        plans_before = len(expert.plans) if env.jumps > 0 else 0
        label, _ = expert.predict(obs, deterministic=True)
        planning += expert.decision_times_s[-1]
        has_plan = not expert.no_plan and len(expert.plans) > plans_before
        observations.append(obs)
        labels.append(to_unit(label, low, high))
        planned.append(has_plan)
        if expert.no_plan:  # nothing from the start: the terrain has no plan at all
            break
        action = label
        if learner is not None and not (has_plan and rng.random() < task.beta):
            action, _ = learner.predict(obs, deterministic=True)
        obs, _, terminated, truncated, info = env.step(action)
        if terminated or truncated:
            success = bool(info["is_success"])
            break
    return observations, labels, planned, success, planning


def collect(
    tasks: list[EpisodeTask],
    jobs: int = 1,
    expert_mode: str = "replan",
    progress: bool = True,
    desc: str = "episodes",
    ray: str | None = None,
) -> LabelledData:
    """Run ``tasks`` (in order; the result depends on neither ``jobs`` nor ``ray``) in ``jobs``
    processes or Ray tasks at once (:class:`agents.parallel.Backend`)."""
    backend = Backend(jobs, ray)
    # in parallel: one solver thread each, or they oversubscribe the cores
    planner_options = {"workers": 1} if backend.parallel else {}
    learners = {t.learner: ship_agent(t.learner) for t in tasks if t.learner is not None}
    setup = Setup(_init_worker, (expert_mode, planner_options, learners))
    results = list(run_jobs(labelled_episode, tasks, setup, backend, progress, desc))
    obs, acts, plan, episode = [], [], [], []
    for i, (o, a, p, _, _) in enumerate(results):
        obs += o
        acts += a
        plan += p
        episode += [i] * len(o)
    return LabelledData(
        np.asarray(obs, np.float32).reshape(len(obs), -1),
        np.asarray(acts, np.float32).reshape(len(acts), -1),
        np.asarray(plan, bool),
        np.asarray(episode, np.int64),
        np.asarray([r[3] for r in results], bool),
        np.asarray([r[4] for r in results], np.float64),
    )


ROLLOUT_PACKAGES = ("leg_env", "planners")
"""Packages whose source decides what an expert rollout records (the controller, physics, env,
planner): their code is part of a data set's cache key."""


def source_digest(packages: tuple[str, ...] = ROLLOUT_PACKAGES) -> str:
    """SHA-256 over the ``.py`` files of ``packages`` (relative path and bytes, sorted), so a
    change to the code, e.g. the low-level controller's, is a different cache key even where
    no config value changed."""

    h = hashlib.sha256()
    for name in packages:
        root = Path(importlib.import_module(name).__file__).parent
        for f in sorted(root.rglob("*.py")):
            h.update(f"{name}/{f.relative_to(root).as_posix()}".encode())
            h.update(f.read_bytes())
    return h.hexdigest()


def cache_key(tasks: list[EpisodeTask], expert_mode: str) -> str:
    """The cache key of the expert data of ``tasks`` (SHA-256, hex): the terrains, seeds,
    expert mode, every config the rollouts read (env with its controller gains, robot, action
    bounds, planner, policy margins) and the source of the code that runs them
    (:func:`source_digest`)."""
    from planners.miqcp import load_planner_config
    from planners.policy_config import load_policy_config

    env = LegJumpEnv()
    key = {
        "version": DATASET_VERSION,
        "expert_mode": expert_mode,
        "tasks": [[t.terrain.to_dict(), t.env_seed, list(t.mix_seed)] for t in tasks],
        "env": to_dict(env.config),
        "robot": to_dict(env.robot),
        "bounds": to_dict(env.bounds),
        "planner": to_dict(load_planner_config()),
        "policy": to_dict(load_policy_config()),
        "code": source_digest(),
    }
    return hashlib.sha256(json.dumps(key, sort_keys=True, default=str).encode()).hexdigest()


def cache_path(tasks: list[EpisodeTask], expert_mode: str, key: str | None = None) -> Path:
    """Where the expert data of ``tasks`` is cached (``key``: their :func:`cache_key`, computed
    when not given)."""
    from planners.miqcp.sdp_cache import cache_dir

    key = key or cache_key(tasks, expert_mode)
    return cache_dir() / "expert" / f"{key[:20]}.npz"


def expert_data(
    tasks: list[EpisodeTask],
    jobs: int,
    expert_mode: str,
    progress: bool,
    desc: str,
    ray: str | None = None,
) -> tuple[LabelledData, bool]:
    """Expert rollouts of ``tasks``, from a valid cache entry when there, else collected and
    stored (an invalid entry is replaced, with a warning naming it); (data, whether cached)."""
    key = cache_key(tasks, expert_mode)
    path = cache_path(tasks, expert_mode, key)
    if path.is_file():
        try:
            return LabelledData.load(path, key), True
        except ValueError as exc:
            log.warning("expert data cache entry %s is invalid (%s): collecting again", path, exc)
    data = collect(tasks, jobs, expert_mode, progress, desc, ray)
    data.save(path, key)
    return data, False


def generated_tasks(
    stream: str,
    seed: int,
    n: int,
    config: ImitationConfig,
    round_: int = 0,
    beta: float = 1.0,
    learner: str | None = None,
) -> list[EpisodeTask]:
    """``n`` episodes on terrains of ``stream`` (difficulty uniform in the config's range)."""
    tasks = []
    lo, hi = config.difficulty
    for i in range(n):
        rng = stream_rng(stream, seed, i, round_)
        terrain = generate_terrain(rng, float(rng.uniform(lo, hi)), config.features)
        name = f"{stream}-r{round_}-{i:04d}"
        tasks.append(
            EpisodeTask(
                Terrain(name, terrain.segments, terrain.goal, terrain.start),
                beta,
                learner,
                seed + i,
                (seed, round_, i),
            )
        )
    return tasks


def heldout_tasks(seed: int, config: ImitationConfig) -> list[EpisodeTask]:
    h = config.heldout
    terrains = stream_terrains("heldout", seed, h.episodes, h.difficulty, config.features)
    return [EpisodeTask(t, 1.0, None, seed + i, (seed, 0, i)) for i, t in enumerate(terrains)]
