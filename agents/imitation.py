"""Distilling the MIQCP planner into a fast network: ``legjump imitate`` (BC and DAgger).

Behaviour cloning fits the learner (:mod:`agents.behaviour_cloning`) to a data set of expert
episodes (:mod:`agents.expert_data`); DAgger then runs rounds in which the learner acts (the
expert with probability β, :class:`agents.imitation_config.DaggerConfig`), the expert labels
every state visited, the data set grows and the learner is fitted again. Each round's learner
is scored on held-out terrains. The settings are ``configs/agents/imitation.yaml``
(:mod:`agents.imitation_config`); this module re-exports the public names of the three.
"""

from __future__ import annotations

import time
from dataclasses import replace
from pathlib import Path
from typing import Any

import numpy as np

from agents.agent_dir import CONFIG_FILE
from agents.behaviour_cloning import (
    fit_bc,
    mean_action,
    new_learner,
    observation_normalizer,
    save_learner,
    validation_split,
)
from agents.expert_data import (
    DATASET_VERSION,
    EpisodeTask,
    LabelledData,
    cache_path,
    collect,
    expert_data,
    generated_tasks,
    heldout_tasks,
    labelled_episode,
    source_digest,
    to_unit,
)
from agents.imitation_config import (
    METHODS,
    BCConfig,
    DaggerConfig,
    HeldoutConfig,
    ImitateSettings,
    ImitationConfig,
    load_imitation_config,
)
from agents.learning_curve import plot_rounds, write_progress
from leg_env.config import ConfigError, to_dict
from leg_env.env import LegJumpEnv
from leg_env.episode import run_episode

__all__ = [
    "DATASET_VERSION",
    "METHODS",
    "BCConfig",
    "DaggerConfig",
    "EpisodeTask",
    "HeldoutConfig",
    "ImitateSettings",
    "ImitationConfig",
    "LabelledData",
    "cache_path",
    "collect",
    "expert_data",
    "fit_bc",
    "generated_tasks",
    "heldout_tasks",
    "imitate",
    "labelled_episode",
    "learner_success",
    "load_imitation_config",
    "mean_action",
    "new_learner",
    "observation_normalizer",
    "save_learner",
    "source_digest",
    "to_unit",
    "validation_split",
]


def learner_success(agent_dir: Path, tasks: list[EpisodeTask]) -> float:
    """Success rate of the agent in ``agent_dir`` acting alone on the tasks' terrains."""
    from agents.policies import make_policy

    env = LegJumpEnv()
    policy = make_policy(str(agent_dir), env)
    wins = [run_episode(env, policy, t.env_seed, t.terrain).success for t in tasks]
    return float(np.mean(wins))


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
    ray = settings.ray
    expert_heldout, _ = expert_data(
        heldout, jobs, cfg.expert_mode, progress, "expert held-out", ray
    )
    tasks = generated_tasks("imitation", seed, cfg.episodes, cfg)
    data, cached = expert_data(tasks, jobs, cfg.expert_mode, progress, "expert episodes", ray)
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
            desc = f"DAgger round {r}"
            visited = collect(new_tasks, jobs, cfg.expert_mode, progress, desc, ray)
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
