"""Distilling the MIQCP planner into a fast network: behaviour cloning and DAgger.

The expert is :class:`planners.policy.PlannerPolicy` (replanning from every touchdown). A
*labelled episode* rolls out on one generated terrain; at each state the expert plans from the
env's true state and its action (mapped to [-1, 1]) is the label, and the action executed is
the expert's with probability β, else the learner's (β = 1: a pure expert rollout). A state
where the expert found no plan is kept in the data with ``has_plan = False`` and left out of
training. Data sets of expert episodes are cached on disk (``$LEGJUMP_CACHE/expert/``, keyed by
the terrains, the configs and the episode settings), so a second run reuses them.

The learner is the network of an SB3 PPO ``MlpPolicy`` (``configs/agents/ppo.yaml``'s
``policy_kwargs``); behaviour cloning regresses its mean action onto the labels (mean squared
error in [-1, 1] units) behind observation statistics stored as a ``VecNormalize``, so the
result is an ordinary agent directory: ``evaluate --policy DIR`` runs it, and
``train --init DIR`` fine-tunes it with PPO.
"""

from __future__ import annotations

import hashlib
import json
import multiprocessing as mp
import time
from concurrent.futures import ProcessPoolExecutor
from dataclasses import dataclass, replace
from pathlib import Path
from typing import Any, Literal

import numpy as np
from tqdm import tqdm

from agents.agent_config import load_algo_config, model_kwargs
from agents.agent_dir import CONFIG_FILE, MODEL_FILE, VECNORMALIZE_FILE, write_config
from agents.curriculum import stream_rng, stream_terrains
from agents.learning_curve import plot_rounds, write_progress
from agents.threads import torch_threads
from leg_env.config import ConfigError, config_dir, from_dict, load_yaml, to_dict
from leg_env.env import LegJumpEnv
from leg_env.episode import run_episode
from leg_env.terrain import FEATURES, Terrain, generate_terrain

METHODS = ("bc", "dagger")
DATASET_VERSION = 1
"""Bumped when what a cached data set holds changes."""


@dataclass(frozen=True)
class HeldoutConfig:
    """Held-out terrains (the held-out stream) on which each round's learner is scored."""

    episodes: int
    difficulty: float

    def __post_init__(self) -> None:
        if self.episodes < 1:
            raise ValueError(f"episodes must be >= 1, found {self.episodes}")
        if not 0 <= self.difficulty <= 1:
            raise ValueError(f"difficulty must be in [0, 1], found {self.difficulty}")


@dataclass(frozen=True)
class BCConfig:
    """Supervised fit: ``epochs`` passes of Adam at ``learning_rate`` in batches of
    ``batch_size``; the weights of the epoch with the least validation error are kept."""

    epochs: int
    batch_size: int
    learning_rate: float
    validation_fraction: float
    log_std_init: float

    def __post_init__(self) -> None:
        if self.epochs < 1 or self.batch_size < 1:
            raise ValueError(
                f"epochs and batch_size must be >= 1, found {self.epochs}, {self.batch_size}"
            )
        if self.learning_rate <= 0:
            raise ValueError(f"learning_rate must be > 0, found {self.learning_rate}")
        if not 0 < self.validation_fraction < 1:
            raise ValueError(
                f"validation_fraction must be in (0, 1), found {self.validation_fraction}"
            )


@dataclass(frozen=True)
class DaggerConfig:
    """``rounds`` of ``episodes_per_round`` learner-visited episodes; the expert acts with
    probability β = ``beta0``·``beta_decay``^(round − 1)."""

    rounds: int
    episodes_per_round: int
    beta0: float
    beta_decay: float

    def __post_init__(self) -> None:
        if self.rounds < 1 or self.episodes_per_round < 1:
            raise ValueError(
                f"rounds and episodes_per_round must be >= 1, found {self.rounds}, "
                f"{self.episodes_per_round}"
            )
        if not 0 <= self.beta0 <= 1 or not 0 <= self.beta_decay <= 1:
            raise ValueError(
                f"beta0 and beta_decay must be in [0, 1], found {self.beta0}, {self.beta_decay}"
            )

    def beta(self, round_: int) -> float:
        return self.beta0 * self.beta_decay ** (round_ - 1)


@dataclass(frozen=True)
class ImitationConfig:
    """``configs/agents/imitation.yaml``."""

    features: tuple[str, ...]
    difficulty: tuple[float, float]
    episodes: int
    expert_mode: Literal["replan", "open_loop"]
    heldout: HeldoutConfig
    bc: BCConfig
    dagger: DaggerConfig

    def __post_init__(self) -> None:
        unknown = sorted(set(self.features) - set(FEATURES))
        if unknown or not self.features:
            raise ValueError(f"features: unknown {unknown}; valid are {list(FEATURES)}")
        lo, hi = self.difficulty
        if not 0 <= lo <= hi <= 1:
            raise ValueError(f"difficulty: expected [lo, hi] within [0, 1], found {[lo, hi]}")
        if self.episodes < 1:
            raise ValueError(f"episodes must be >= 1, found {self.episodes}")


def load_imitation_config(path: str | Path | None = None) -> ImitationConfig:
    path = Path(path) if path is not None else config_dir() / "agents" / "imitation.yaml"
    return from_dict(ImitationConfig, load_yaml(path), str(path))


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

    def save(self, path: Path) -> None:
        path.parent.mkdir(parents=True, exist_ok=True)
        tmp = path.with_suffix(".tmp.npz")
        np.savez_compressed(tmp, **{k: getattr(self, k) for k in self.__dataclass_fields__})
        tmp.replace(path)

    @classmethod
    def load(cls, path: Path) -> LabelledData:
        with np.load(path) as f:
            return cls(**{k: f[k] for k in cls.__dataclass_fields__})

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


def _init_worker(expert_mode: str, planner_options: dict[str, Any]) -> None:
    from planners.policy import PlannerPolicy

    env = LegJumpEnv()
    _WORKER.update(env=env, expert=PlannerPolicy(env, expert_mode, **planner_options), learners={})


def _learner(path: str):
    from agents.policies import make_policy

    learners = _WORKER["learners"]
    if path not in learners:
        learners.clear()  # one round's learner at a time
        learners[path] = make_policy(path, _WORKER["env"])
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
) -> LabelledData:
    """Run ``tasks`` (in order; the result does not depend on ``jobs``) in ``jobs`` processes."""
    # more than one process: one solver thread each, or they oversubscribe the cores
    planner_options = {"workers": 1} if jobs > 1 else {}
    bar = tqdm(total=len(tasks), desc=desc, disable=not progress, unit="ep")
    results = []
    if jobs <= 1:
        _init_worker(expert_mode, planner_options)
        for t in tasks:
            results.append(labelled_episode(t))
            bar.update()
    else:
        pool = ProcessPoolExecutor(
            jobs, mp.get_context("spawn"), _init_worker, (expert_mode, planner_options)
        )
        try:
            for r in pool.map(labelled_episode, tasks):
                results.append(r)
                bar.update()
        finally:  # Ctrl-C / SIGTERM too: no worker outlives the command
            pool.shutdown(wait=False, cancel_futures=True)
    bar.close()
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
    import importlib

    h = hashlib.sha256()
    for name in packages:
        root = Path(importlib.import_module(name).__file__).parent
        for f in sorted(root.rglob("*.py")):
            h.update(f"{name}/{f.relative_to(root).as_posix()}".encode())
            h.update(f.read_bytes())
    return h.hexdigest()


def cache_path(tasks: list[EpisodeTask], expert_mode: str) -> Path:
    """Where the expert data of ``tasks`` is cached: keyed by the terrains, seeds, expert mode,
    every config the rollouts read (env with its controller gains, robot, action bounds,
    planner, policy margins) and the source of the code that runs them
    (:func:`source_digest`)."""
    from planners.miqcp import load_planner_config
    from planners.miqcp.sdp_cache import cache_dir
    from planners.policy import load_policy_config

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
    digest = hashlib.sha256(json.dumps(key, sort_keys=True, default=str).encode()).hexdigest()
    return cache_dir() / "expert" / f"{digest[:20]}.npz"


def expert_data(
    tasks: list[EpisodeTask], jobs: int, expert_mode: str, progress: bool, desc: str
) -> tuple[LabelledData, bool]:
    """Expert rollouts of ``tasks``, from the cache when there; (data, whether cached)."""
    path = cache_path(tasks, expert_mode)
    if path.is_file():
        return LabelledData.load(path), True
    data = collect(tasks, jobs, expert_mode, progress, desc)
    data.save(path)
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


# -- behaviour cloning ------------------------------------------------------------------------


def _dummy_venv():
    from stable_baselines3.common.vec_env import DummyVecEnv

    from leg_env.wrappers import normalize_action

    return DummyVecEnv([lambda: normalize_action(LegJumpEnv())])


def new_learner(seed: int, log_std_init: float):
    """An untrained PPO model with ``configs/agents/ppo.yaml``'s network (on CPU)."""
    from stable_baselines3 import PPO

    ppo = load_algo_config("ppo")
    kwargs = model_kwargs(ppo, 10)
    kwargs["policy_kwargs"]["log_std_init"] = log_std_init
    return PPO(ppo.policy, _dummy_venv(), seed=seed, device="cpu", verbose=0, **kwargs)


def observation_normalizer(obs: np.ndarray):
    """A frozen ``VecNormalize`` holding the mean and variance of ``obs`` (what the learner's
    input is scaled by, in training and whenever the agent is loaded)."""
    from stable_baselines3.common.vec_env import VecNormalize

    vn = VecNormalize(_dummy_venv(), training=False, norm_obs=True, norm_reward=False)
    vn.obs_rms.mean = obs.mean(axis=0).astype(np.float64)
    vn.obs_rms.var = obs.var(axis=0).astype(np.float64)
    vn.obs_rms.count = float(len(obs))
    return vn


def mean_action(model, x):
    """The policy's deterministic action (its Gaussian's mean, before SB3's clip) for
    normalised observations ``x`` (a torch tensor)."""
    return model.policy.get_distribution(x).distribution.mean


def validation_split(data: LabelledData, fraction: float, seed: int) -> tuple[np.ndarray, ...]:
    """Row masks (train, validation) of the labelled rows, split by whole episodes."""
    rng = np.random.default_rng(seed)
    episodes = np.unique(data.episode)
    n_val = max(1, round(fraction * len(episodes)))
    val_eps = rng.permutation(episodes)[:n_val]
    val = np.isin(data.episode, val_eps) & data.has_plan
    return data.has_plan & ~val, val


def fit_bc(data: LabelledData, config: BCConfig, seed: int) -> tuple[Any, Any, dict[str, float]]:
    """Behaviour cloning of the labelled rows of ``data``.

    Returns:
        (the SB3 model, its observation normaliser, losses): ``untrained_val_mse`` (the fresh
        network's validation error), ``val_mse`` and ``train_mse`` of the kept weights, and
        ``best_epoch``; errors are mean squared in [-1, 1] action units.
    """
    train_rows, val_rows = validation_split(data, config.validation_fraction, seed)
    if not train_rows.any() or not val_rows.any():
        raise ValueError(
            f"the data set has {int(data.has_plan.sum())} labelled states in "
            f"{len(data.success)} episodes: too few to fit and validate (use more --episodes)"
        )
    with torch_threads():
        return _fit(data, config, seed, train_rows, val_rows)


def _fit(data: LabelledData, config: BCConfig, seed: int, train_rows, val_rows):
    import torch

    normalizer = observation_normalizer(data.obs[train_rows])
    x = torch.as_tensor(normalizer.normalize_obs(data.obs).astype(np.float32))
    y = torch.as_tensor(data.actions)
    xt, yt, xv, yv = x[train_rows], y[train_rows], x[val_rows], y[val_rows]
    model = new_learner(seed, config.log_std_init)
    policy = model.policy
    torch.manual_seed(seed)
    opt = torch.optim.Adam(policy.parameters(), lr=config.learning_rate)
    gen = torch.Generator().manual_seed(seed)

    def val_mse() -> float:
        with torch.no_grad():
            return float(torch.mean((mean_action(model, xv) - yv) ** 2))

    untrained = val_mse()
    best = (untrained, 0, {k: v.clone() for k, v in policy.state_dict().items()})
    for epoch in range(1, config.epochs + 1):
        order = torch.randperm(len(xt), generator=gen)
        for start in range(0, len(xt), config.batch_size):
            idx = order[start : start + config.batch_size]
            loss = torch.mean((mean_action(model, xt[idx]) - yt[idx]) ** 2)
            opt.zero_grad()
            loss.backward()
            opt.step()
        v = val_mse()
        if v < best[0]:
            best = (v, epoch, {k: t.clone() for k, t in policy.state_dict().items()})
    policy.load_state_dict(best[2])
    with torch.no_grad():
        train_mse = float(torch.mean((mean_action(model, xt) - yt) ** 2))
    losses = {
        "untrained_val_mse": untrained,
        "val_mse": best[0],
        "train_mse": train_mse,
        "best_epoch": best[1],
    }
    return model, normalizer, losses


def save_learner(out: Path, model, normalizer, config: dict[str, Any]) -> Path:
    """An agent directory: ``model.zip``, ``vecnormalize.pkl``, ``config.yaml``."""
    out.mkdir(parents=True, exist_ok=True)
    model.save(out / MODEL_FILE)
    normalizer.save(str(out / VECNORMALIZE_FILE))
    write_config(out, {"algo": "ppo", "normalize": True, **config})
    return out


def learner_success(agent_dir: Path, tasks: list[EpisodeTask]) -> float:
    """Success rate of the agent in ``agent_dir`` acting alone on the tasks' terrains."""
    from agents.policies import make_policy

    env = LegJumpEnv()
    policy = make_policy(str(agent_dir), env)
    wins = [run_episode(env, policy, t.env_seed, t.terrain).success for t in tasks]
    return float(np.mean(wins))


# -- the command ------------------------------------------------------------------------------


@dataclass(frozen=True)
class ImitateSettings:
    """What ``legjump imitate`` was asked for (None: the config's value)."""

    method: str
    out: Path
    episodes: int | None = None
    rounds: int | None = None
    jobs: int = 1
    seed: int = 0
    config: Path | None = None
    progress: bool = True

    def __post_init__(self) -> None:
        if self.method not in METHODS:
            raise ConfigError(f"--method: expected one of {list(METHODS)}, found {self.method!r}")
        for name in ("episodes", "rounds"):
            v = getattr(self, name)
            if v is not None and v < 1:
                raise ConfigError(f"--{name}: expected >= 1, found {v}")
        if self.jobs < 1:
            raise ConfigError(f"--jobs: expected >= 1 processes, found {self.jobs}")
        if self.rounds is not None and self.method != "dagger":
            raise ConfigError("--rounds applies to --method dagger only")


def _resolved(settings: ImitateSettings) -> ImitationConfig:
    cfg = load_imitation_config(settings.config)
    if settings.episodes is not None:
        cfg = replace(cfg, episodes=settings.episodes)
    if settings.rounds is not None:
        cfg = replace(cfg, dagger=replace(cfg.dagger, rounds=settings.rounds))
    return cfg


def imitate(settings: ImitateSettings) -> list[dict[str, Any]]:
    """Build the data sets, fit, (DAgger: iterate), and write the agent directory.

    Returns:
        One record per round (round 0 is plain BC): data-set size, losses, β, held-out
        success of the learner, wall and planner time.
    """
    cfg = _resolved(settings)
    out, seed, jobs, progress = Path(settings.out), settings.seed, settings.jobs, settings.progress
    if (out / CONFIG_FILE).exists():
        raise ConfigError(f"--out {str(out)!r} already holds an agent ({CONFIG_FILE})")
    t0 = time.perf_counter()
    heldout = heldout_tasks(seed, cfg)
    expert_heldout, _ = expert_data(heldout, jobs, cfg.expert_mode, progress, "expert held-out")
    tasks = generated_tasks("imitation", seed, cfg.episodes, cfg)
    data, cached = expert_data(tasks, jobs, cfg.expert_mode, progress, "expert episodes")
    base = {
        "method": settings.method,
        "seed": seed,
        "imitation": to_dict(cfg),
        "expert_dataset": {
            "path": str(cache_path(tasks, cfg.expert_mode)),
            "cached": cached,
            "planner_time_s": round(float(data.planning_time_s.sum()), 1),
        },
    }
    rounds_dir = out / "rounds"
    records: list[dict[str, Any]] = []
    n_rounds = cfg.dagger.rounds if settings.method == "dagger" else 0
    for r in range(n_rounds + 1):
        if r > 0:
            beta = cfg.dagger.beta(r)
            new_tasks = generated_tasks(
                "dagger",
                seed,
                cfg.dagger.episodes_per_round,
                cfg,
                r,
                beta,
                str(rounds_dir / f"round_{r - 1}"),
            )
            visited = collect(new_tasks, jobs, cfg.expert_mode, progress, f"DAgger round {r}")
            data = LabelledData.concatenate([data, visited])
        model, normalizer, losses = fit_bc(data, cfg.bc, seed)
        learner_dir = save_learner(
            rounds_dir / f"round_{r}", model, normalizer, {**base, "round": r}
        )
        records.append(
            {
                "round": r,
                "beta": 1.0 if r == 0 else cfg.dagger.beta(r),
                "episodes": len(data.success),
                "samples": int(data.has_plan.sum()),
                "no_plan_states": int((~data.has_plan).sum()),
                **{k: round(v, 6) for k, v in losses.items()},
                "heldout_success_rate": learner_success(learner_dir, heldout),
                "expert_success_rate": float(expert_heldout.success.mean()),
                "wall_time_s": round(time.perf_counter() - t0, 1),
            }
        )
        print(f"round {r}: {records[-1]}")
        write_progress(out / "progress.csv", [{k: str(v) for k, v in x.items()} for x in records])
    save_learner(
        out,
        model,
        normalizer,
        {
            **base,
            "rounds": records,
            "budget": {
                "expert_episodes": len(data.success),
                "labelled_states": int(data.has_plan.sum()),
                "wall_time_s": round(time.perf_counter() - t0, 1),
            },
        },
    )
    if settings.method == "bc":
        import shutil

        shutil.rmtree(rounds_dir)  # the one fit is the agent itself
    plot_rounds(records, out / "learning_curve.png", title=f"{settings.method}: {out}")
    return records
