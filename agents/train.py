"""Training of SB3 agents (PPO, SAC, TD3) on ``LegJump-v3`` with a difficulty curriculum.

One env step is one jump, so every budget here is in jumps. The training envs run in
``n_envs`` worker processes (``SubprocVecEnv``), each on its own stream of generated terrains
(:mod:`agents.curriculum`, disjoint from the evaluation suites); observations go through
``VecNormalize`` when the hyperparameter file says ``normalize: true``. The output directory
(docs/design.md "Agent directories") holds ``model.zip``, ``best_model.zip`` (best success rate on a
held-out split, with ``best_vecnormalize.npz``), ``vecnormalize.npz``, ``config.yaml`` (with
the ``network`` record that rebuilds the policy), ``checkpoints/`` (each model with its
statistics and, off-policy, its replay buffer as ``.npz``), the TensorBoard events,
``progress.csv`` and ``learning_curve.png``: nothing in it is a pickle that loading needs
(:mod:`agents.agent_dir`).
"""

from __future__ import annotations

import contextlib
import json
import sys
import time
import zipfile
from collections.abc import Iterator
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
    policy_kwargs_objects,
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
    ObsStats,
    load_network,
    load_obs_normalizer,
    load_pickled_model,
    network_of,
    read_agent_dir,
    save_obs_normalizer,
    set_weights,
    warn_trust_pickle,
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
from leg_env import ENV_ID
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
        trust_pickle: let ``init`` be a directory that only SB3's pickle-based load reads.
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
    trust_pickle: bool = False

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
            LegJumpEnv(domain_randomization=training.domain_randomization),
            rng,
            difficulty,
            training.features,
            training.terrain_repeats,
            training.courses,
        )
        return Monitor(normalize_action(env))

    return init


def _make_eval_env(seed: int, training: TrainingConfig) -> VecEnv:
    e = training.eval
    terrains = stream_terrains(
        "heldout", seed, e.episodes, e.difficulty, training.features, training.courses
    )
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
                save_obs_normalizer(venv, self.out / BEST_VECNORMALIZE_FILE)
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


def _wrap_normalize(
    venv: VecEnv, algo_cfg: AlgoConfig, stats: ObsStats | None, train: bool
) -> VecEnv:
    if stats is not None:
        return stats.wrap(venv, train)
    if algo_cfg.normalize:
        return VecNormalize(venv, training=train, norm_obs=True, norm_reward=False)
    return venv


REPLAY_FIELDS = ("observations", "next_observations", "actions", "rewards", "dones", "timeouts")
"""The arrays of SB3's ``ReplayBuffer`` that a checkpoint keeps (their filled rows)."""


class Checkpoints(CheckpointCallback):
    """SB3's ``CheckpointCallback`` for the model, with the observation statistics
    (``PREFIX_vecnormalize_N_steps.npz``) and an off-policy replay buffer
    (``PREFIX_replay_buffer_N_steps.npz``) as plain arrays instead of SB3's pickles."""

    def _on_step(self) -> bool:
        keep_going = super()._on_step()
        if self.n_calls % self.save_freq == 0:
            venv = self.model.get_vec_normalize_env()
            if venv is not None:
                save_obs_normalizer(venv, self._checkpoint_path("vecnormalize_", extension="npz"))
            buffer = getattr(self.model, "replay_buffer", None)
            if buffer is not None:
                rows = buffer.size()
                arrays = {k: getattr(buffer, k)[:rows] for k in REPLAY_FIELDS if hasattr(buffer, k)}
                with open(self._checkpoint_path("replay_buffer_", extension="npz"), "wb") as f:
                    np.savez(f, pos=buffer.pos, full=buffer.full, **arrays)
        return keep_going


def _load_replay_buffer(model, path: Path) -> None:
    """Fill ``model``'s replay buffer from a checkpoint's ``.npz`` (``allow_pickle=False``)."""
    buffer = model.replay_buffer
    try:
        with np.load(path, allow_pickle=False) as f:
            for name in REPLAY_FIELDS:
                if name in f.files:
                    getattr(buffer, name)[: len(f[name])] = f[name]
            buffer.pos, buffer.full = int(f["pos"]), bool(f["full"])
    except (OSError, ValueError, KeyError, zipfile.BadZipFile) as exc:
        raise ConfigError(f"--resume: {path}: not a replay buffer ({exc})") from exc


def _callbacks(
    out: Path, algo_cfg: AlgoConfig, training: TrainingConfig, difficulty: float, eval_env: VecEnv
) -> tuple[CallbackList, SuccessEvalCallback]:
    """The run's callbacks (critic warm-up, curriculum, checkpoints, evaluation), and the
    evaluation one, which keeps the best success rate."""
    n = algo_cfg.n_envs
    ckpt = Checkpoints(
        save_freq=max(training.checkpoint_freq // n, 1),
        save_path=str(out / CHECKPOINT_DIR),
        name_prefix=CHECKPOINT_PREFIX,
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
    return CallbackList([*warmup, curriculum, ckpt, evaluation]), evaluation


def _run_config(
    settings: TrainSettings, algo_cfg: AlgoConfig, training: TrainingConfig, **extra: Any
) -> dict[str, Any]:
    return {
        "algo": algo_cfg.algo,
        "env_id": ENV_ID,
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
            save_obs_normalizer(venv, out / VECNORMALIZE_FILE)
        model.get_env().close()


@contextlib.contextmanager
def _stopped_on_failure(venv: VecEnv, eval_env: VecEnv) -> Iterator[None]:
    """Stop the training workers and close the evaluation env if setting up the model fails."""
    try:
        yield
    except BaseException:
        terminate_vec_env(venv)
        eval_env.close()
        raise


def _run(
    model,
    out: Path,
    cfg: dict[str, Any],
    steps: int,
    progress_bar: bool,
    resumed: bool,
    callbacks: tuple[CallbackList, SuccessEvalCallback],
    eval_env: VecEnv,
) -> TrainResult:
    """Learn ``steps`` jumps (:func:`_learn`); whatever ends it, close the evaluation env, put
    a resumed run's earlier progress back in front, and record the budget and the best success
    rate (:func:`_finish`)."""
    callback, evaluation = callbacks
    t0 = time.perf_counter()
    try:
        with torch_threads():
            _learn(model, out, steps, progress_bar, callback, reset=not resumed)
    finally:
        eval_env.close()
        if resumed:
            _merge_progress(out)
        best = evaluation.best[0]
        result = _finish(out, cfg, model, time.perf_counter() - t0, best if best >= 0 else None)
    return result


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
    trust = settings.trust_pickle
    init = read_agent_dir(settings.init, trust) if settings.init is not None else None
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
    stats = load_obs_normalizer(init, trust) if init is not None and init.normalize else None
    network, weights = load_network(init, trust) if init is not None else (None, None)
    with removed_if_failed(out):  # built and checked before config.yaml is written
        output_dir(out, "--out")
        venv, eval_env = _make_envs(algo_cfg, settings.seed, training, difficulty)
        with _stopped_on_failure(venv, eval_env):
            venv = _wrap_normalize(venv, algo_cfg, stats, train=stats is None)
            eval_env = _wrap_normalize(eval_env, algo_cfg, stats, train=False)
            cls = algo_class(settings.algo)
            kwargs = model_kwargs(algo_cfg, venv.action_space.shape[0])
            if network is not None:  # the network is the init model's
                kwargs["policy_kwargs"] = policy_kwargs_objects(network["policy_kwargs"])
            refused = f"{algo_cfg.source}: Stable-Baselines3 refused the hyperparameters"
            with sb3_refusal(refused):
                model = cls(
                    algo_cfg.policy, venv, seed=settings.seed, device="cpu", verbose=0, **kwargs
                )
            if weights is not None:
                set_weights(model.policy, weights, init.model_path)
                log_std = algo_cfg.policy_kwargs.get("log_std_init")
                if log_std is not None:  # exploration of the fine-tuning, not of the BC fit
                    model.policy.log_std.data.fill_(float(log_std))
        cfg = _run_config(settings, algo_cfg, training, start_timesteps=0, resumed_from=None)
        cfg["network"] = network_of(model)
        write_config(out, cfg)
    if rounded:
        print(rounded, file=sys.stderr)
    callbacks = _callbacks(out, algo_cfg, training, difficulty, eval_env)
    steps = algo_cfg.n_timesteps
    return _run(model, out, cfg, steps, settings.progress_bar, False, callbacks, eval_env)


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


def resume(checkpoint: Path, progress_bar: bool = False, trust_pickle: bool = False) -> TrainResult:
    """Continue the run that wrote ``checkpoint`` up to its budget, with its settings: the
    model rebuilt from ``config.yaml`` and the checkpoint's weights and optimizer states read
    without unpickling (SB3's ``set_parameters``), its statistics and replay buffer from
    ``.npz``; a checkpoint of the older pickled layout loads only with ``trust_pickle``."""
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
    algo_cfg = algo_config_from_dict(algo, {ENV_ID: cfg["hyperparams"]}, str(cfg_path))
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
    agent = read_agent_dir(checkpoint, trust_pickle)  # its statistics there, loadable
    stats = load_obs_normalizer(agent, trust_pickle) if algo_cfg.normalize else None
    buffer = checkpoint.parent / f"{CHECKPOINT_PREFIX}_replay_buffer_{steps}_steps.npz"
    venv, eval_env = _make_envs(algo_cfg, seed, training, difficulty, start_step=steps)
    with _stopped_on_failure(venv, eval_env):
        frozen = cfg.get("init") is not None  # fine-tuning keeps the init's statistics
        venv = _wrap_normalize(venv, algo_cfg, stats, not frozen)
        eval_env = _wrap_normalize(eval_env, algo_cfg, stats, False)
        kwargs = model_kwargs(algo_cfg, venv.action_space.shape[0])
        refused = f"--resume {str(checkpoint)!r}: not a {algo} checkpoint of the run"
        if agent.network is None:  # the older layout: SB3's load, trusted
            kwargs = {k: v for k, v in kwargs.items() if k in ("action_noise",)}
            with sb3_refusal(refused):
                model = load_pickled_model(algo, checkpoint, trust_pickle, env=venv, **kwargs)
        else:
            kwargs["policy_kwargs"] = policy_kwargs_objects(agent.network["policy_kwargs"])
            with sb3_refusal(f"{cfg_path}: Stable-Baselines3 refused the hyperparameters"):
                model = algo_class(algo)(
                    algo_cfg.policy, venv, seed=seed, device="cpu", verbose=0, **kwargs
                )
            _restore_training_state(model, checkpoint, refused)
        if algo in OFF_POLICY:
            if buffer.is_file():
                _load_replay_buffer(model, buffer)
            elif buffer.with_suffix(".pkl").is_file() and trust_pickle:
                warn_trust_pickle(buffer.with_suffix(".pkl"))
                model.load_replay_buffer(buffer.with_suffix(".pkl"))
    _keep_progress(out, steps)
    cfg.update(resumed_from=str(checkpoint), start_timesteps=steps)
    callbacks = _callbacks(out, algo_cfg, training, difficulty, eval_env)
    return _run(model, out, cfg, remaining, progress_bar, True, callbacks, eval_env)


def _restore_training_state(model, checkpoint: Path, refused: str) -> None:
    """Put a checkpoint's training state into a model built from the run's settings: the
    networks and optimizers (SB3's ``set_parameters``, ``torch.load(weights_only=True)``),
    the other torch variables (SAC's entropy coefficient) and the step and update counters,
    which are plain numbers in the zip's JSON ``data`` (nothing in it is unpickled). A file
    that does not fit the model is the one-line error ``refused: ...``."""
    from stable_baselines3.common.save_util import load_from_zip_file, recursive_setattr

    with sb3_refusal(refused, RuntimeError):  # (torch: tensors of other shapes)
        model.set_parameters(str(checkpoint), exact_match=True, device="cpu")
        _, _, variables = load_from_zip_file(checkpoint, load_data=False, device="cpu")
        with zipfile.ZipFile(checkpoint) as archive:
            data = json.loads(archive.read("data"))
        counters = {k: int(data[k]) for k in ("num_timesteps", "_n_updates")}
    for name, value in (variables or {}).items():
        if value is not None:
            recursive_setattr(model, f"{name}.data", value.data)
    model.num_timesteps, model._n_updates = counters["num_timesteps"], counters["_n_updates"]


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
