"""Training of SB3 agents (PPO, SAC, TD3) on ``LegJump-v0`` with a difficulty curriculum.

One env step is one jump, so every budget here is in jumps. The training envs run in
``n_envs`` worker processes (``SubprocVecEnv``), each on its own stream of generated terrains
(:mod:`agents.curriculum`, disjoint from the evaluation suites); observations go through
``VecNormalize`` when the hyperparameter file says ``normalize: true``. The output directory
(DESIGN.md "Agents' outputs") holds ``model.zip``, ``best_model.zip`` (best success rate on a
held-out split, with ``best_vecnormalize.pkl``), ``vecnormalize.pkl``, ``config.yaml``,
``checkpoints/``, the TensorBoard events, ``progress.csv`` and ``learning_curve.png``.
"""

from __future__ import annotations

import sys
import time
from dataclasses import dataclass, replace
from pathlib import Path
from typing import Any

import numpy as np
from stable_baselines3.common.callbacks import CallbackList, CheckpointCallback, EvalCallback
from stable_baselines3.common.logger import configure
from stable_baselines3.common.monitor import Monitor
from stable_baselines3.common.vec_env import DummyVecEnv, SubprocVecEnv, VecEnv, VecNormalize

from agents.agent_config import (
    ALGOS,
    OFF_POLICY,
    AlgoConfig,
    algo_class,
    algo_config_from_dict,
    check_memory,
    load_algo_config,
    model_kwargs,
    rounded_budget,
    sb3_refusal,
    timestep_unit,
)
from agents.agent_dir import (
    BEST_MODEL_FILE,
    BEST_VECNORMALIZE_FILE,
    CONFIG_FILE,
    MODEL_FILE,
    VECNORMALIZE_FILE,
    normalizer_file,
    read_agent_dir,
    write_config,
)
from agents.cli import check_seed
from agents.critic_warmup import CriticWarmupCallback
from agents.curriculum import (
    CurriculumCallback,
    FixedTerrains,
    GeneratedTerrains,
    TrainingConfig,
    load_training_config,
    stream_rng,
    stream_terrains,
)
from agents.learning_curve import STEPS, WALL, plot_learning_curve, read_progress, write_progress
from agents.outputs import output_dir, removed_if_failed
from agents.threads import torch_threads
from agents.workers import in_worker, terminate_vec_env
from leg_env.config import ConfigError, from_dict, load_yaml, to_dict
from leg_env.env import LegJumpEnv
from leg_env.wrappers import normalize_action

CHECKPOINT_DIR = "checkpoints"
CHECKPOINT_PREFIX = "rl_model"
CURRICULUM_FILE = "curriculum.json"


@dataclass(frozen=True)
class TrainSettings:
    """What ``legjump train`` was asked for.

    Attributes:
        algo: ppo, sac or td3.
        out: output directory.
        timesteps: budget in jumps (None: the file's ``n_timesteps``).
        n_envs: worker envs (None: the file's ``n_envs``).
        seed: seed of the model, the envs and the training terrains.
        config: hyperparameter file (None: ``configs/agents/<algo>.yaml``).
        training: curriculum/eval/checkpoint file (None: ``configs/agents/training.yaml``).
        init: an agent directory whose PPO policy weights (and normalisation) to start from.
        progress_bar: SB3's progress bar.
    """

    algo: str
    out: Path
    timesteps: int | None = None
    n_envs: int | None = None
    seed: int = 0
    config: Path | None = None
    training: Path | None = None
    init: Path | None = None
    progress_bar: bool = False

    def __post_init__(self) -> None:
        algo_class(self.algo)
        check_seed(self.seed)
        if self.timesteps is not None and self.timesteps < 1:
            raise ConfigError(f"--timesteps: expected a budget >= 1 jumps, found {self.timesteps}")
        if self.n_envs is not None and self.n_envs < 1:
            raise ConfigError(f"--n-envs: expected >= 1 worker envs, found {self.n_envs}")


@dataclass(frozen=True)
class TrainResult:
    """A finished (or interrupted) run: where it is and what it cost."""

    out: Path
    timesteps: int
    wall_time_s: float
    best_success_rate: float | None


def _make_env(rank: int, seed: int, start_step: int, training: TrainingConfig, difficulty: float):
    def init():
        rng = stream_rng("train", seed, rank, start_step)  # resumed: terrains not seen yet
        env = GeneratedTerrains(
            LegJumpEnv(), rng, difficulty, training.features, training.terrain_repeats
        )
        return Monitor(normalize_action(env))

    return init


def _make_eval_env(seed: int, training: TrainingConfig) -> VecEnv:
    e = training.eval
    terrains = stream_terrains("heldout", seed, e.episodes, e.difficulty, training.features)
    return DummyVecEnv([lambda: Monitor(normalize_action(FixedTerrains(LegJumpEnv(), terrains)))])


def make_vec_env(
    n_envs: int, seed: int, training: TrainingConfig, difficulty: float, start_step: int = 0
) -> VecEnv:
    """``n_envs`` training envs: worker processes when more than one (ignoring Ctrl-C, which
    the main process handles: :mod:`agents.workers`)."""
    fns = [_make_env(i, seed, start_step, training, difficulty) for i in range(n_envs)]
    venv = SubprocVecEnv([in_worker(f) for f in fns]) if n_envs > 1 else DummyVecEnv(fns)
    venv.seed(seed)
    return venv


def _make_envs(
    algo_cfg: AlgoConfig,
    seed: int,
    training: TrainingConfig,
    difficulty: float,
    start_step: int = 0,
) -> tuple[VecEnv, VecEnv]:
    """The training envs (:func:`make_vec_env`) and the evaluation env, the workers started
    only once the algorithm's memory is known to fit (:func:`check_memory`)."""
    eval_env = _make_eval_env(seed, training)
    try:
        check_memory(algo_cfg, eval_env.observation_space.shape[0], eval_env.action_space.shape[0])
        return make_vec_env(algo_cfg.n_envs, seed, training, difficulty, start_step), eval_env
    except BaseException:
        eval_env.close()
        raise


class SuccessEvalCallback(EvalCallback):
    """SB3's ``EvalCallback`` on the held-out terrains (the same ones at every evaluation),
    keeping ``best_model.zip`` by success rate (``info["is_success"]``) rather than return;
    ties go to the higher mean return. It also evaluates at the end of training, so that a
    run shorter than the evaluation period has a best model too."""

    def __init__(self, eval_env: VecEnv, out: Path, **kwargs: Any) -> None:
        super().__init__(eval_env, best_model_save_path=None, **kwargs)
        self.out = Path(out)
        self.best: tuple[float, float] = (-1.0, -np.inf)
        self._last_eval_call = -1

    def _on_step(self) -> bool:
        if not (self.eval_freq > 0 and self.n_calls % self.eval_freq == 0):
            return super()._on_step()
        self.eval_env.env_method("restart")
        keep_going = super()._on_step()
        self._last_eval_call = self.n_calls
        rate = float(np.mean(self._is_success_buffer)) if self._is_success_buffer else 0.0
        if (rate, self.last_mean_reward) > self.best:
            self.best = (rate, float(self.last_mean_reward))
            self.model.save(self.out / BEST_MODEL_FILE)
            venv = self.model.get_vec_normalize_env()
            if venv is not None:
                venv.save(str(self.out / BEST_VECNORMALIZE_FILE))
        self.logger.record("eval/best_success_rate", self.best[0])
        return keep_going

    def _on_training_end(self) -> None:
        if self._last_eval_call != self.n_calls and self.n_calls > 0:
            period, self.eval_freq = self.eval_freq, self.n_calls  # evaluate at this call
            try:
                self._on_step()
                self.logger.dump(self.num_timesteps)
            finally:
                self.eval_freq = period


def _resolved(settings: TrainSettings) -> tuple[AlgoConfig, TrainingConfig, str | None]:
    """The hyperparameters with the command line's overrides and the budget rounded up to
    whole rollouts (with the note that says so, None when it did not change), and the
    training file."""
    algo_cfg = load_algo_config(settings.algo, settings.config)
    over = {}
    if settings.timesteps is not None:
        over["n_timesteps"] = settings.timesteps
    if settings.n_envs is not None:
        over["n_envs"] = settings.n_envs
    asked = replace(algo_cfg, **over)
    algo_cfg = rounded_budget(asked)
    note = None
    if algo_cfg.n_timesteps != asked.n_timesteps:
        note = (
            f"budget: {asked.n_timesteps} jumps rounded up to {algo_cfg.n_timesteps}, a whole "
            f"number of {settings.algo}'s {timestep_unit(asked)} jumps between budget checks"
        )
    return algo_cfg, load_training_config(settings.training), note


def _wrap_normalize(venv: VecEnv, algo_cfg: AlgoConfig, stats: Path | None, train: bool) -> VecEnv:
    if stats is not None:
        venv = VecNormalize.load(str(stats), venv)
        venv.training = train
        venv.norm_reward = False
        return venv
    if algo_cfg.normalize:
        return VecNormalize(venv, training=train, norm_obs=True, norm_reward=False)
    return venv


def _callbacks(
    out: Path,
    algo_cfg: AlgoConfig,
    training: TrainingConfig,
    seed: int,
    difficulty: float,
    eval_env: VecEnv,
) -> CallbackList:
    n = algo_cfg.n_envs
    ckpt = CheckpointCallback(
        save_freq=max(training.checkpoint_freq // n, 1),
        save_path=str(out / CHECKPOINT_DIR),
        name_prefix=CHECKPOINT_PREFIX,
        save_replay_buffer=algo_cfg.algo in OFF_POLICY,
        save_vecnormalize=algo_cfg.normalize,
    )
    evaluation = SuccessEvalCallback(
        eval_env,
        out,
        n_eval_episodes=training.eval.episodes,
        eval_freq=max(training.eval.freq // n, 1),
        deterministic=True,
        verbose=0,
    )
    curriculum = CurriculumCallback(training.curriculum, difficulty, out / CURRICULUM_FILE)
    warmup = [CriticWarmupCallback(training.critic_warmup)] if training.critic_warmup else []
    return CallbackList([*warmup, curriculum, ckpt, evaluation])


def _run_config(
    settings: TrainSettings, algo_cfg: AlgoConfig, training: TrainingConfig, **extra: Any
) -> dict[str, Any]:
    return {
        "algo": algo_cfg.algo,
        "env_id": "LegJump-v0",
        "seed": settings.seed,
        "normalize": algo_cfg.normalize,
        "hyperparams": algo_cfg.to_zoo(),
        "training": to_dict(training),
        "init": None if settings.init is None else str(settings.init),
        **extra,
    }


def _learn(model, out: Path, steps: int, progress_bar: bool, callback, reset: bool) -> None:
    """``model.learn`` logging to ``out`` (stdout, ``progress.csv``, TensorBoard); whatever
    ends it (the budget, Ctrl-C, SIGTERM), the model and its statistics are saved and the
    training workers stopped (at once when interrupted: :mod:`agents.workers`)."""
    model.set_logger(configure(str(out), ["stdout", "csv", "tensorboard"]))
    try:
        model.learn(
            steps,
            callback=callback,
            progress_bar=progress_bar,
            reset_num_timesteps=reset,
            tb_log_name="tb",
        )
    except BaseException:
        terminate_vec_env(model.get_env())  # saving needs no worker
        raise
    finally:
        model.save(out / MODEL_FILE)
        venv = model.get_vec_normalize_env()
        if venv is not None:
            venv.save(str(out / VECNORMALIZE_FILE))
        model.get_env().close()


def _finish(out: Path, cfg: dict[str, Any], model, wall: float, best) -> TrainResult:
    """Record the budget spent in ``config.yaml`` and draw the learning curve."""
    result = TrainResult(out, int(model.num_timesteps), wall, best)
    prev = cfg.get("budget") or {}
    total_wall = float(prev.get("wall_time_s", 0.0)) + wall if cfg.get("resumed_from") else wall
    cfg["budget"] = {
        "timesteps": result.timesteps,
        "wall_time_s": round(total_wall, 1),
        "jumps_per_s": round(
            (result.timesteps - cfg.get("start_timesteps", 0)) / max(wall, 1e-9), 1
        ),
        "best_eval_success_rate": best,
    }
    write_config(out, cfg)
    if (out / "progress.csv").is_file():
        plot_learning_curve(out / "progress.csv", out / "learning_curve.png", title=str(out))
    return result


def train(settings: TrainSettings) -> TrainResult:
    """Train from scratch (or from ``settings.init``) into ``settings.out``."""
    algo_cfg, training, rounded = _resolved(settings)
    out = Path(settings.out)
    if (out / CONFIG_FILE).exists():
        raise ConfigError(
            f"--out {str(out)!r} already holds a run ({CONFIG_FILE}); choose another directory "
            f"or continue it with --resume {out}/{CHECKPOINT_DIR}/<checkpoint>.zip"
        )
    init = read_agent_dir(settings.init) if settings.init is not None else None
    if init is not None and (settings.algo != "ppo" or init.algo != "ppo"):
        raise ConfigError(
            f"--init {str(settings.init)!r}: fine-tuning starts PPO from a PPO policy (the one "
            f"`legjump imitate` writes); found --algo {settings.algo} and a {init.algo} model"
        )
    if init is not None and init.normalize:
        algo_cfg = replace(algo_cfg, normalize=True)
    if training.critic_warmup and settings.algo != "ppo":
        raise ConfigError(
            f"critic_warmup: {training.critic_warmup} jumps freezes a PPO actor; --algo "
            f"{settings.algo} has none (set it to 0 in --training)"
        )
    difficulty = training.curriculum.start
    with removed_if_failed(out):  # built and checked before config.yaml is written
        output_dir(out, "--out")
        venv, eval_env = _make_envs(algo_cfg, settings.seed, training, difficulty)
        try:
            stats = init.path / VECNORMALIZE_FILE if init is not None and init.normalize else None
            venv = _wrap_normalize(venv, algo_cfg, stats, train=stats is None)
            eval_env = _wrap_normalize(eval_env, algo_cfg, stats, train=False)
            cls = algo_class(settings.algo)
            kwargs = model_kwargs(algo_cfg, venv.action_space.shape[0])
            common = dict(env=venv, seed=settings.seed, device="cpu", verbose=0)
            refused = f"{algo_cfg.source}: Stable-Baselines3 refused the hyperparameters"
            if init is not None:
                kwargs.pop("policy_kwargs")  # the network is the init model's
                log_std = algo_cfg.policy_kwargs.get("log_std_init")
                with sb3_refusal(refused):
                    model = cls.load(init.model_path, **common, **kwargs)
                if log_std is not None:  # exploration of the fine-tuning, not of the BC fit
                    model.policy.log_std.data.fill_(float(log_std))
            else:
                with sb3_refusal(refused):
                    model = cls(algo_cfg.policy, **common, **kwargs)
        except BaseException:
            terminate_vec_env(venv)
            eval_env.close()
            raise
        cfg = _run_config(settings, algo_cfg, training, start_timesteps=0, resumed_from=None)
        write_config(out, cfg)
    if rounded:
        print(rounded, file=sys.stderr)
    callbacks = _callbacks(out, algo_cfg, training, settings.seed, difficulty, eval_env)
    t0 = time.perf_counter()
    try:
        with torch_threads():
            _learn(model, out, algo_cfg.n_timesteps, settings.progress_bar, callbacks, reset=True)
    finally:
        eval_env.close()
        best = callbacks.callbacks[-1].best[0]
        result = _finish(out, cfg, model, time.perf_counter() - t0, best if best >= 0 else None)
    return result


def checkpoint_steps(path: Path) -> int:
    """The step count in a checkpoint's name (``rl_model_<steps>_steps.zip``)."""
    stem = Path(path).name
    parts = stem.removesuffix(".zip").split("_")
    if not (
        stem.startswith(CHECKPOINT_PREFIX + "_")
        and stem.endswith("_steps.zip")
        and parts[-2].isdigit()
    ):
        raise ConfigError(
            f"--resume {str(path)!r}: expected a checkpoint {CHECKPOINT_PREFIX}_<steps>_steps.zip "
            f"in a run's {CHECKPOINT_DIR}/ directory"
        )
    return int(parts[-2])


def resume(checkpoint: Path, progress_bar: bool = False) -> TrainResult:
    """Continue the run that wrote ``checkpoint`` up to its budget, with its settings."""
    checkpoint = Path(checkpoint)
    if not checkpoint.is_file():
        raise ConfigError(f"--resume {str(checkpoint)!r}: no such checkpoint file")
    steps = checkpoint_steps(checkpoint)
    out = checkpoint.parent.parent
    cfg_path = out / CONFIG_FILE
    if checkpoint.parent.name != CHECKPOINT_DIR or not cfg_path.is_file():
        raise ConfigError(
            f"--resume {str(checkpoint)!r}: not in a training run's {CHECKPOINT_DIR}/ "
            f"(no {cfg_path})"
        )
    cfg = load_yaml(cfg_path)
    missing = [k for k in ("algo", "seed", "hyperparams", "training") if k not in cfg]
    if missing:
        raise ConfigError(f"{cfg_path}: missing key(s) {missing} (not a run of `legjump train`)")
    algo = cfg["algo"]
    if algo not in ALGOS:
        raise ConfigError(f"{cfg_path}: algo: expected one of {list(ALGOS)}, found {algo!r}")
    algo_cfg = algo_config_from_dict(algo, {"LegJump-v0": cfg["hyperparams"]}, str(cfg_path))
    training = from_dict(TrainingConfig, cfg["training"], f"{cfg_path}: training")
    seed = cfg["seed"]
    if isinstance(seed, bool) or not isinstance(seed, int):
        raise ConfigError(f"{cfg_path}: seed: expected an integer, found {seed!r}")
    check_seed(seed, f"{cfg_path}: seed")
    difficulty = CurriculumCallback.read_state(out / CURRICULUM_FILE, training.curriculum.start)
    remaining = algo_cfg.n_timesteps - steps
    if remaining <= 0:
        raise ConfigError(
            f"--resume {str(checkpoint)!r}: the run's budget of {algo_cfg.n_timesteps} jumps was "
            f"spent at this checkpoint ({steps})"
        )
    ckpt_dir = checkpoint.parent
    stats = out / normalizer_file(str(checkpoint.relative_to(out)))
    if algo_cfg.normalize and not stats.is_file():
        raise ConfigError(f"--resume: {stats} is missing (the run normalises observations)")
    venv, eval_env = _make_envs(algo_cfg, seed, training, difficulty, start_step=steps)
    try:
        frozen = cfg.get("init") is not None  # fine-tuning keeps the init's statistics
        venv = _wrap_normalize(venv, algo_cfg, stats if algo_cfg.normalize else None, not frozen)
        eval_env = _wrap_normalize(eval_env, algo_cfg, stats if algo_cfg.normalize else None, False)
        kwargs = model_kwargs(algo_cfg, venv.action_space.shape[0])
        kwargs = {k: v for k, v in kwargs.items() if k in ("action_noise",)}
        with sb3_refusal(f"--resume {str(checkpoint)!r}: not a {algo} checkpoint of the run"):
            model = algo_class(algo).load(checkpoint, env=venv, device="cpu", **kwargs)
        if algo in OFF_POLICY:
            buffer = ckpt_dir / f"{CHECKPOINT_PREFIX}_replay_buffer_{steps}_steps.pkl"
            if buffer.is_file():
                model.load_replay_buffer(buffer)
    except BaseException:
        terminate_vec_env(venv)
        eval_env.close()
        raise
    _keep_progress(out, steps)
    cfg.update(resumed_from=str(checkpoint), start_timesteps=steps)
    callbacks = _callbacks(out, algo_cfg, training, seed, difficulty, eval_env)
    t0 = time.perf_counter()
    try:
        with torch_threads():
            _learn(model, out, remaining, progress_bar, callbacks, reset=False)
    finally:
        eval_env.close()
        _merge_progress(out)
        best = callbacks.callbacks[-1].best[0]
        result = _finish(out, cfg, model, time.perf_counter() - t0, best if best >= 0 else None)
    return result


PROGRESS_BEFORE = "progress-before-resume.csv"


def _keep_progress(out: Path, steps: int) -> None:
    """Set the rows logged up to the checkpoint aside (SB3's CSV logger rewrites the file)."""
    path = out / "progress.csv"
    if path.is_file() and path.stat().st_size:
        rows = [r for r in read_progress(path) if float(r.get(STEPS) or 0) <= steps]
        write_progress(out / PROGRESS_BEFORE, rows)


def _merge_progress(out: Path) -> None:
    """``progress.csv`` = the rows before the checkpoint, then the resumed run's (its wall time
    continued from the last row before)."""
    before, path = out / PROGRESS_BEFORE, out / "progress.csv"
    if not before.is_file():
        return
    old = read_progress(before)
    new = read_progress(path) if path.is_file() and path.stat().st_size else []
    offset = float(old[-1].get(WALL) or 0) if old else 0.0
    for r in new:
        if r.get(WALL):
            r[WALL] = str(float(r[WALL]) + offset)
    write_progress(path, old + new)
    before.unlink()


def interactive() -> bool:
    """A terminal on stderr: show SB3's progress bar."""
    return sys.stderr.isatty()
