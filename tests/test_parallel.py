"""agents.parallel on a local Ray (``ray.init(num_cpus=2)``): evaluate's episodes and the
expert labels are the same in this process, on local processes and on Ray at 1 and 2 workers;
configs and agent directories travel with the jobs; ``--ray`` without Ray is a one-line error;
``legjump sweep`` runs its trials, reports a failed one and resumes."""

import json
import os
import shutil
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest
import ray

from agents.cli import main
from agents.evaluate import evaluate
from agents.expert_data import collect, generated_tasks
from agents.imitation_config import load_imitation_config
from agents.parallel import runtime_env
from agents.suites import load_suite
from leg_env.config import config_dir

ROOT = Path(__file__).resolve().parent.parent

WALL_CLOCK = ("decision_time_s", "first_decision_time_s", "later_decision_time_s")
"""Summary fields that are wall-clock times (they differ between any two runs)."""


@pytest.fixture(scope="module")
def local_ray(tmp_path_factory):
    """A local Ray of 2 CPUs whose workers start in a folder of their own (not the driver's)."""
    here = os.getcwd()
    os.chdir(tmp_path_factory.mktemp("ray_cwd"))
    try:
        ray.init(
            num_cpus=2, runtime_env=runtime_env(), include_dashboard=False, log_to_driver=False
        )
    finally:
        os.chdir(here)
    yield
    ray.shutdown()


@pytest.fixture(scope="module")
def tiny(tmp_path_factory):
    path = tmp_path_factory.mktemp("suite") / "tiny.yaml"
    path.write_text(
        "name: tiny\nseed: 7\nn_terrains: 4\ndifficulty: 0.3\nfeatures: [flat, step_up, gap]\n"
    )
    return load_suite(path)


def _without_wall_clock(summary):
    kept = {k: v for k, v in summary.items() if k not in WALL_CLOCK and k != "per_episode"}
    kept["per_episode"] = [
        {k: v for k, v in e.items() if k != "decision_times_s"} for e in summary["per_episode"]
    ]
    return kept


def test_evaluate_gives_the_same_results_here_on_processes_and_on_ray(local_ray, tiny):
    runs = {
        (jobs, backend): evaluate("random", tiny, jobs=jobs, progress=False, ray=backend)
        for jobs in (1, 2)
        for backend in (None, "")
    }
    reference = _without_wall_clock(runs[1, None])
    assert reference["episodes"] == 4 and len({e["reward"] for e in reference["per_episode"]}) > 1
    for key, summary in runs.items():
        assert _without_wall_clock(summary) == reference, key


def test_expert_labels_are_identical_on_ray(local_ray):
    tasks = generated_tasks("imitation", 3, 2, load_imitation_config())
    here = collect(tasks, 1, progress=False)
    on_ray = collect(tasks, 2, progress=False, ray="")
    assert len(here.obs) > len(tasks) and here.has_plan.any()
    for name in ("obs", "actions", "has_plan", "episode", "success"):
        np.testing.assert_array_equal(getattr(on_ray, name), getattr(here, name), err_msg=name)


def test_a_ray_worker_elsewhere_uses_the_drivers_configs_and_agent(
    local_ray, tiny, tmp_path, monkeypatch
):
    """The driver's configs (a heavier robot in a LEGJUMP_CONFIGS folder) and a relative agent
    directory reach a Ray worker that has neither that variable nor the driver's directory."""
    configs = tmp_path / "configs"
    shutil.copytree(config_dir(), configs)
    robot = configs / "robot" / "leg.yaml"
    robot.write_text(robot.read_text().replace("mass: 0.91", "mass: 1.40"))
    monkeypatch.chdir(ROOT)
    default = evaluate("models/bc", tiny, progress=False)
    monkeypatch.setenv("LEGJUMP_CONFIGS", str(configs))
    heavy = evaluate("models/bc", tiny, progress=False)
    assert _without_wall_clock(heavy) != _without_wall_clock(default)  # the config matters

    @ray.remote
    def where():
        return os.getcwd(), os.environ.get("LEGJUMP_CONFIGS")

    cwd, env = ray.get(where.remote())
    assert cwd != str(ROOT) and env != str(configs)
    assert _without_wall_clock(evaluate("models/bc", tiny, jobs=2, progress=False, ray="")) == (
        _without_wall_clock(heavy)
    )


def test_ray_flag_without_ray_installed_is_a_one_line_error():
    code = (
        "import sys; sys.modules['ray'] = None\n"
        "from agents.cli import main\n"
        "sys.exit(main(['evaluate', '--policy', 'random', '--suite', 'easy', '--ray']))\n"
    )
    proc = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True)
    assert proc.returncode == 2
    install = 'pip install -e ".[ray]"'
    assert proc.stderr.splitlines() == [
        f"legjump evaluate: error: --ray: Ray is not installed; install it with {install}"
    ]


SMOKE_TRAINING = ROOT / "configs" / "sweeps" / "smoke-training.yaml"


@pytest.mark.slow
def test_sweep_runs_trials_reports_a_failed_one_and_resumes(local_ray, tmp_path, capfd):
    broken = tmp_path / "broken.yaml"
    broken.write_text((ROOT / "configs/agents/ppo.yaml").read_text() + "  no_such_option: 1\n")
    sweep = tmp_path / "sweep.yaml"
    sweep.write_text(
        "command: train\n"
        "grid: {algo: [ppo], seed: [0, 1]}\n"
        f"settings: {{timesteps: 128, n_envs: 1, training: {SMOKE_TRAINING}}}\n"
        "variants: [{name: base}, {name: broken, config: broken.yaml}]\n"
    )
    out = tmp_path / "sweep"
    assert main(["sweep", str(sweep), "--out", str(out)]) == 1  # a trial failed
    summary = json.loads((out / "summary.json").read_text())
    assert sorted(summary["errors"]) == ["ppo-broken-seed0", "ppo-broken-seed1"]
    assert "no_such_option" in summary["errors"]["ppo-broken-seed0"]
    base = next(g for g in summary["groups"] if g["group"] == "ppo base")
    assert set(base["per_seed"]) == {"0", "1"} and None not in base["per_seed"].values()
    assert base["mean"] == pytest.approx(np.mean(list(base["per_seed"].values())))
    model = out / "ppo-base-seed0" / "model.zip"
    assert model.is_file() and not summary["partial"]
    before = model.stat().st_mtime_ns
    capfd.readouterr()
    main(["sweep", str(sweep), "--out", str(out)])  # resumed: the finished trials are kept
    assert "2 already finished" in capfd.readouterr().out
    assert model.stat().st_mtime_ns == before
