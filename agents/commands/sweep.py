"""``legjump sweep CONFIG.yaml --out DIR``: a grid of ``legjump train`` or ``imitate`` runs as
Ray Tune trials, each writing its usual agent directory ``DIR/<trial>``, then a summary.

A sweep file (``configs/sweeps/*.yaml``, :class:`SweepConfig`) names the command, a ``grid``
(each key a list of values: algorithms or methods, seeds, any setting; every combination is a
trial), ``variants`` (config overrides, each crossed with the grid), common ``settings`` and
named ``budgets`` (settings that ``--budget`` lays over them, e.g. a smoke budget). Paths in it
are relative to the file; the files they name travel with the trials (as the bundled configs
do, :mod:`agents.parallel`), so a trial on another node reads what the driver read. ``DIR``
must be a path every node shares (docs/scale.md).

Each trial takes ``n_envs`` CPUs (``imitate``: ``jobs``; default 1), so Tune runs as many at
once as the cluster has cores. A finished trial leaves ``DIR/<trial>/sweep_result.json``; run
again, the sweep skips those and starts the others afresh (resume after an interruption). A
failed trial is reported with its error and the others go on. The summary (``DIR/summary.json``
and ``.md``) has the held-out success per seed and, over seeds, the mean and interquartile
range; stopped by Ctrl-C or SIGTERM, the sweep cancels its trials, writes the summary of those
finished marked ``"partial": true``, and shuts down a Ray it started.
"""

from __future__ import annotations

import argparse
import itertools
import json
import os
import shutil
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any, Literal

from agents.cli import CommandError, Terminated
from agents.markdown import pipe_table
from agents.parallel import Files, Setup, ShippedAgent, add_ray_argument, prepare, ray_session

RESULT_FILE = "sweep_result.json"
"""A finished trial's record in its agent directory: success, wall time, settings."""

SETTINGS = {
    "train": ("algo", "seed", "timesteps", "n_envs", "config", "training", "init"),
    "imitate": ("method", "seed", "episodes", "rounds", "jobs", "config"),
}
"""The settings a trial of each command takes (its command-line options)."""

FILE_SETTINGS = ("config", "training")
"""Settings that name a YAML file: it travels with the trial."""

NAMED_BY = {"train": "algo", "imitate": "method"}
"""The setting that names a trial's learner (its group in the summary with the variant)."""


@dataclass(frozen=True)
class SweepConfig:
    """A sweep file.

    Attributes:
        command: ``train`` or ``imitate``.
        grid: setting → the values to sweep (every combination is a trial).
        variants: config overrides, each a mapping of settings with a ``name``; crossed with
            the grid (default: one variant without overrides).
        settings: settings common to every trial.
        budgets: budget name → settings laid over ``settings`` by ``--budget``.
    """

    command: Literal["train", "imitate"]
    grid: dict[str, tuple[Any, ...]]
    variants: tuple[dict[str, Any], ...] = ({"name": "base"},)
    settings: dict[str, Any] = field(default_factory=dict)
    budgets: dict[str, dict[str, Any]] = field(default_factory=dict)

    def __post_init__(self) -> None:
        valid = SETTINGS[self.command]
        keys = [*self.grid, *self.settings, *(k for b in self.budgets.values() for k in b)]
        keys += [k for v in self.variants for k in v if k != "name"]
        unknown = sorted(set(keys) - set(valid))
        if unknown:
            raise ValueError(f"unknown setting(s) {unknown} of {self.command}; valid are {valid}")
        for key in ("seed", NAMED_BY[self.command]):
            if key not in self.grid and key not in self.settings:
                raise ValueError(f"{key!r}: neither in grid nor in settings")
        names = [v.get("name") for v in self.variants]
        if None in names or len(set(names)) != len(names):
            raise ValueError(f"variants: each needs a distinct name, found {names}")


@dataclass(frozen=True)
class Trial:
    """One run of the sweep: its name (its directory under ``--out``), its group in the
    summary (learner and variant) and its settings, YAML files as :class:`Files`."""

    name: str
    group: str
    settings: dict[str, Any]


def load_sweep(path: str | os.PathLike) -> SweepConfig:
    """The sweep file at ``path``."""
    from leg_env.config import from_dict, load_yaml

    return from_dict(SweepConfig, load_yaml(path), str(path))


def trials(config: SweepConfig, base: Path, budget: str | None) -> list[Trial]:
    """The sweep's trials, files named in it (relative to ``base``) read to travel with them.

    Raises:
        CommandError: naming an unknown budget or a file that does not exist.
    """
    if budget is not None and budget not in config.budgets:
        raise CommandError(f"--budget {budget!r}: not one of {sorted(config.budgets)}")
    common = {**config.settings, **(config.budgets[budget] if budget else {})}
    keys = list(config.grid)
    out = []
    for variant in config.variants:
        overrides = {k: v for k, v in variant.items() if k != "name"}
        for values in itertools.product(*config.grid.values()):
            s = {**common, **overrides, **dict(zip(keys, values))}
            s.setdefault("jobs" if config.command == "imitate" else "n_envs", 1)
            for key in (*FILE_SETTINGS, "init"):
                if key in s:
                    s[key] = _travelling(base / s[key], key)
            learner = s[NAMED_BY[config.command]]
            tag = "-".join(str(v) for k, v in zip(keys, values) if k != "seed")
            name = "-".join(filter(None, [tag, variant["name"], f"seed{s['seed']}"]))
            out.append(Trial(name, f"{learner} {variant['name']}", s))
    return out


def _travelling(path: Path, key: str) -> Files | ShippedAgent:
    from agents.parallel import ship_agent

    if key == "init":
        return ship_agent(str(path))
    if not path.is_file():
        raise CommandError(f"{key} {str(path)!r}: no such file")
    return Files.of(path.parent, [path.name])


def _landed(value: Any) -> Any:
    """In a trial: a travelling file's local path, any other setting as it is."""
    if isinstance(value, Files):
        return value.materialize() / value.files[0][0]
    if isinstance(value, ShippedAgent):
        return Path(value.spec())
    return value


def cpus(command: str, settings: dict[str, Any]) -> int:
    """The CPUs a trial takes: its worker envs (train) or processes (imitate)."""
    return int(settings["n_envs" if command == "train" else "jobs"])


def run_trial(command: str, trial: Trial, out: Path) -> dict[str, Any]:
    """Run ``trial`` into ``out`` (removed first if an earlier, unfinished run left it) and
    write its :data:`RESULT_FILE`: held-out success (train: of the best model; imitate: of the
    last round's learner) and wall time (s)."""
    if out.exists():
        shutil.rmtree(out)
    s = {k: _landed(v) for k, v in trial.settings.items()}
    if command == "train":
        from agents.train import TrainSettings, train

        result = train(TrainSettings(out=out, **s))
        success, wall = result.best_success_rate, result.wall_time_s
    else:
        from agents.imitation import ImitateSettings, imitate

        last = imitate(ImitateSettings(out=out, progress=False, **s))[-1]
        success, wall = last["heldout_success_rate"], last["wall_time_s"]
    record = {"trial": trial.name, "group": trial.group, "seed": s["seed"], "success": success,
              "wall_time_s": wall}  # fmt: skip
    (out / RESULT_FILE).write_text(json.dumps(record, indent=2))
    return record


def _tune_trial(config: dict[str, Any], command: str, by_name: dict, out: str, setup: Setup):
    """A Tune trial (in a Ray worker): the configs in place, then :func:`run_trial`."""
    from ray import tune

    prepare(setup)
    record = run_trial(command, by_name[config["trial"]], Path(out) / config["trial"])
    tune.report({"success": -1.0 if record["success"] is None else record["success"]})


def finished(out: Path, trial: Trial) -> dict[str, Any] | None:
    """The record of ``trial`` if an earlier run finished it."""
    path = out / trial.name / RESULT_FILE
    return json.loads(path.read_text()) if path.is_file() else None


def summary(all_trials: list[Trial], records: dict[str, dict], errors: dict[str, str]) -> dict:
    """Per group: success per seed and, over the seeds, mean and interquartile range; the
    failed trials with their errors; ``partial`` when a trial neither finished nor failed."""
    import numpy as np

    groups: dict[str, dict[str, Any]] = {}
    for t in all_trials:
        g = groups.setdefault(t.group, {"group": t.group, "per_seed": {}})
        r = records.get(t.name)
        g["per_seed"][str(t.settings["seed"])] = None if r is None else r["success"]
    for g in groups.values():
        values = [v for v in g["per_seed"].values() if v is not None]
        q1, q3 = np.percentile(values, [25, 75]) if values else (None, None)
        g["mean"] = float(np.mean(values)) if values else None
        g["iqr"] = None if q1 is None else [float(q1), float(q3)]
    missing = [t.name for t in all_trials if t.name not in records and t.name not in errors]
    return {"partial": bool(missing), "groups": list(groups.values()), "errors": errors,
            "unfinished": missing}  # fmt: skip


def summary_table(s: dict[str, Any]) -> str:
    """The markdown table of :func:`summary`: one row per group."""

    def fmt(v):
        return "–" if v is None else f"{v:.2f}"

    rows = []
    for g in s["groups"]:
        seeds = ", ".join(f"{k}: {fmt(v)}" for k, v in g["per_seed"].items())
        iqr = "–" if g["iqr"] is None else f"[{g['iqr'][0]:.2f}, {g['iqr'][1]:.2f}]"
        rows.append([g["group"], seeds, fmt(g["mean"]), iqr])
    lines = [pipe_table(["learner", "success per seed", "mean", "IQR"], rows)]
    lines += [f"\nfailed: {name}: {err}" for name, err in s["errors"].items()]
    return "\n".join(lines)


def register(sub: argparse._SubParsersAction) -> None:
    p = sub.add_parser("sweep", help="a grid of train / imitate runs as Ray Tune trials")
    p.add_argument("config", help="sweep YAML (configs/sweeps/td3-seeds.yaml)")
    p.add_argument("--out", required=True, help="output folder: one agent directory per trial")
    p.add_argument("--budget", default=None, help="a budget of the sweep file (e.g. smoke)")
    add_ray_argument(p)
    p.set_defaults(func=run)


def run(args: argparse.Namespace) -> int:
    from agents.outputs import output_dir
    from agents.parallel import LOCAL_RAY, require_ray

    require_ray()
    path = Path(args.config)
    config = load_sweep(path)
    all_trials = trials(config, path.parent, args.budget)
    out = output_dir(args.out, "--out").resolve()
    records = {t.name: r for t in all_trials if (r := finished(out, t)) is not None}
    errors: dict[str, str] = {}
    todo = [t for t in all_trials if t.name not in records]
    print(f"sweep: {len(all_trials)} trials, {len(records)} already finished")
    try:
        if todo:
            with ray_session(LOCAL_RAY if args.ray is None else args.ray):
                errors = _fit(config.command, todo, out)
        records |= {t.name: r for t in todo if (r := finished(out, t)) is not None}
    finally:
        s = summary(all_trials, records, errors)
        (out / "summary.json").write_text(json.dumps(s, indent=2))
        (out / "summary.md").write_text(summary_table(s) + "\n")
        print(summary_table(s))
    return 1 if errors else 0


def _fit(command: str, todo: list[Trial], out: Path) -> dict[str, str]:
    """Run ``todo`` as Tune trials; the errors of those that failed, by trial name."""
    os.environ["TUNE_DISABLE_SIGINT_HANDLER"] = "1"  # Ctrl-C stops the sweep, as elsewhere
    from ray import tune

    by_name = {t.name: t for t in todo}
    trainable = tune.with_parameters(
        _tune_trial, command=command, by_name=by_name, out=str(out), setup=Setup(None)
    )

    def resources(config: dict[str, Any]) -> Any:
        n = cpus(command, by_name[config["trial"]].settings)
        return tune.PlacementGroupFactory([{"CPU": n}])

    tuner = tune.Tuner(
        tune.with_resources(trainable, resources),
        param_space={"trial": tune.grid_search(list(by_name))},
        run_config=tune.RunConfig(
            storage_path=str(out / ".tune"),
            name="sweep",
            failure_config=tune.FailureConfig(max_failures=0),
            verbose=0,
        ),
    )
    try:
        grid = tuner.fit()
    except SystemError as exc:  # a signal raised inside Ray's Cython wait comes wrapped in one
        stop = exc.__context__
        while stop is not None and not isinstance(stop, (KeyboardInterrupt, Terminated)):
            stop = stop.__context__
        if stop is None:
            raise
        raise stop from None
    errors = {}
    for result in grid:
        if result.error is not None:
            lines = [x.strip() for x in str(result.error).splitlines() if x.strip()]
            errors[result.config["trial"]] = lines[-1] if lines else type(result.error).__name__
    return errors
