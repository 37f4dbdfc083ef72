"""``legjump benchmark``: cells, resume, provenance, seeds, the report and its input errors."""

import json
import shutil
import signal
import sys
import time
from pathlib import Path

import pytest
from processes import stop_when

import agents.benchmark as benchmark
import agents.benchmark_cells as bench_cells
import agents.benchmark_stats as bench_stats
from agents.cli import main

ROOT = Path(__file__).resolve().parent.parent


def run(*argv: str) -> int:
    return main(["benchmark", *argv])


def _refuse(*args, **kwargs):
    raise AssertionError("a kept cell was run again")


def test_planner_and_td3_on_easy_write_every_output_and_resume(tmp_path, monkeypatch, capsys):
    monkeypatch.chdir(ROOT)
    out = tmp_path / "b"
    argv = ("--policies", "planner,models/td3", "--suites", "easy", "--episodes", "2")
    assert run(*argv, "--out", str(out)) == 0
    for name in ("benchmark.json", "benchmark.md", "pareto.png", "aggregate.png"):
        assert (out / name).stat().st_size > 0
    report = json.loads((out / "benchmark.json").read_text())
    cells = {c["cell"]["policy"]: c for c in report["cells"]}
    assert sorted(cells) == ["models/td3", "planner"]
    for c in cells.values():
        assert c["episodes"] == 2 and len(c["episode_success"]) == 2
        assert c["provenance"]["versions"]["mujoco"] and c["machine"]["cpu_count"] >= 1
        assert "git_commit" in c["provenance"]
        assert c["impulse_ns"]["median"] > 0 and c["landing_peak_force"]["max"] > 0
    # enforcing the limits can only lose successes
    for c in cells.values():
        assert c["success_rate_enforced"] <= c["success_rate"]
    md = (out / "benchmark.md").read_text()
    assert "| planner |" in md and "| models/td3 |" in md and "impulse (N s)" in md
    assert set(report["aggregates"]["success"]) == {"generated"}

    # a second run reads every cell back instead of running it
    monkeypatch.setattr(bench_cells, "iter_episodes", _refuse)
    capsys.readouterr()
    assert run(*argv, "--out", str(out)) == 0
    assert "[2/2]" in capsys.readouterr().out
    # another episode count is another cell
    with pytest.raises(AssertionError, match="run again"):
        run("--policies", "models/td3", "--suites", "easy", "--episodes", "3", "--out", str(out))
    # so is changed code or config (the planner's, the controller's): the cell is stale,
    # but a learner's episodes do not run the planner, so its cell stands a planner change
    code = bench_cells._code_digest
    monkeypatch.setattr(
        bench_cells, "_code_digest", lambda pk: "another planner" if "planners" in pk else code(pk)
    )
    assert (
        run("--policies", "models/td3", "--suites", "easy", "--episodes", "2", "--out", str(out))
        == 0
    )
    with pytest.raises(AssertionError, match="run again"):
        run("--policies", "planner", "--suites", "easy", "--episodes", "2", "--out", str(out))
    monkeypatch.setattr(bench_cells, "_code_digest", lambda pk: "another env")
    with pytest.raises(AssertionError, match="run again"):
        run("--policies", "models/td3", "--suites", "easy", "--episodes", "2", "--out", str(out))


def test_a_retrained_model_in_the_same_directory_is_run_again(tmp_path, monkeypatch):
    """A cell is keyed by its policy's files too: the same path with another model (a seed
    retrained into it) is evaluated afresh, not read back."""
    monkeypatch.chdir(ROOT)
    agent = tmp_path / "runs" / "td3-s0"
    shutil.copytree(ROOT / "models" / "td3", agent)
    argv = ("--policies", str(agent), "--suites", "paper-1", "--episodes", "1")
    assert run(*argv, "--out", str(tmp_path / "b")) == 0
    monkeypatch.setattr(bench_cells, "iter_episodes", _refuse)
    assert run(*argv, "--out", str(tmp_path / "b")) == 0  # the same files: read back
    with (agent / "progress.csv").open("a") as f:
        f.write("\n")
    with pytest.raises(AssertionError, match="run again"):
        run(*argv, "--out", str(tmp_path / "b"))


def test_seeds_of_one_learner_are_one_row_with_per_seed_numbers(tmp_path, monkeypatch):
    monkeypatch.chdir(ROOT)
    for seed in ("s0", "s1"):
        shutil.copytree(ROOT / "models" / "td3", tmp_path / "runs" / f"td3-{seed}")
    out = tmp_path / "b"
    policies = f"td3={tmp_path}/runs/td3-s*"
    argv = ("--policies", policies, "--suites", "easy,paper-1", "--episodes", "1")
    assert run(*argv, "--robots", "leg,leg-mass-110", "--out", str(out)) == 0
    agg = json.loads((out / "benchmark.json").read_text())["aggregates"]
    td3 = agg["success"]["generated"]["policies"]["td3"]
    assert td3["seeds"] == ["td3-s0", "td3-s1"] and len(td3["per_seed_mean"]) == 2
    assert set(agg["success"]) == {"generated", "hand-made", "model-error"}
    assert len(agg["success"]["model-error"]["tasks"]) == 2  # leg-mass-110 on both sets


def test_terrain_sets_are_every_bundled_suite_and_terrain():
    sets = benchmark.terrain_sets()
    from leg_env.config import bundled_names

    assert set(sets) == set(bundled_names("suites")) | set(bundled_names("terrains"))
    assert sets["paper-2"].n_terrains == 1 and sets["paper-2"].terrain(0).name == "paper-2"
    robots = benchmark.robots()
    assert robots[0] == "leg" and robots[-1] == "rig" and "leg-mass-110" in robots


def test_the_relaxed_planner_lands_within_the_robots_limit():
    config = benchmark.load_benchmark_config()
    ((key, (vx, vz)),) = benchmark.relaxed_options(config)
    from leg_env.robot import load_robot

    limit = load_robot().landing_limits.touchdown_speed
    assert key == "final_landing_speed" and (vx**2 + vz**2) ** 0.5 <= limit + 1e-3
    assert vx > 1.2 and vz > 1.0  # looser than miqcp.yaml's own [1.2, 1.0]


@pytest.mark.parametrize(
    "argv, message",
    [
        (["--suites", "nowhere"], "--suites: unknown ['nowhere']"),
        (["--robots", "leg,moon"], "--robots: unknown ['moon']"),
        (["--episodes", "0"], "--episodes must be >= 1, found 0"),
        (["--policies", "td3=/nowhere/td3-s*"], "expected LABEL=GLOB matching directories"),
        (["--policies", "planner,planner"], "['planner'] given twice"),
    ],
)
def test_input_errors_are_one_line_and_exit_2(tmp_path, capsys, argv, message):
    base = {"--episodes": "1", "--out": str(tmp_path / "b"), "--policies": "planner"}
    for flag, value in zip(argv[::2], argv[1::2]):
        base[flag] = value
    args = [x for kv in base.items() for x in kv]
    assert run(*args) == 2
    err = capsys.readouterr().err.strip()
    assert err.startswith("legjump benchmark: error: ") and message in err
    assert len(err.splitlines()) == 1


@pytest.mark.parametrize(("sig", "code"), [(signal.SIGTERM, 143), (signal.SIGINT, 130)])
def test_a_signal_stops_a_benchmark_and_its_workers(tmp_path, sig, code):
    """SIGTERM or Ctrl-C while a cell's evaluation workers run stops them and exits with one
    line, well before the cell (60 planner episodes) could finish."""
    cmd = [sys.executable, "-m", "agents.cli", "benchmark", "--policies", "planner", "--suites",
           "mixed", "--episodes", "60", "--jobs", "2", "--out", str(tmp_path / "b")]  # fmt: skip
    seen: list[float] = []

    def ready(err: str, started: set[int]) -> bool:
        if len(started) >= 2 and not seen:
            seen.append(time.monotonic())
        return bool(seen) and time.monotonic() - seen[0] > 3.0  # the workers are planning

    log = stop_when(cmd, tmp_path / "stderr.txt", ready, sig, code, wait_s=30)
    word = "terminated" if code == 143 else "interrupted"
    assert log.splitlines()[-1] == f"legjump benchmark: {word}", log


def test_interval_estimates_are_reproducible_and_leave_numpy_alone():
    """The bootstrap intervals depend on the seed only (rliable draws from NumPy's global
    generator), and the global generator's state is as it was."""
    import numpy as np

    rng = np.random.default_rng(3)
    matrices = {"g": {"tasks": list("abcdef"), "policies": {
        p: {"seeds": [0, 1], "scores": rng.random((2, 6)).tolist()} for p in ("x", "y")
    }}}  # fmt: skip
    config = benchmark.load_benchmark_config()
    np.random.seed(11)  # noqa: NPY002
    before = np.random.get_state()[1].copy()  # noqa: NPY002
    a = bench_stats.interval_estimates(matrices, config, seed=5)
    b = bench_stats.interval_estimates(matrices, config, seed=5)
    c = bench_stats.interval_estimates(matrices, config, seed=6)
    assert a == b
    assert a["g"]["policies"]["x"]["iqm_ci95"] != c["g"]["policies"]["x"]["iqm_ci95"]
    assert (np.random.get_state()[1] == before).all()  # noqa: NPY002


def test_a_learner_s_inputs_leave_the_planner_s_code_and_configs_out(tmp_path, monkeypatch):
    """A planner config's change keys the planner's cells afresh and leaves a learner's
    standing; an env config's change keys both afresh."""
    configs = tmp_path / "configs"
    shutil.copytree(bench_cells.config_dir(), configs)
    monkeypatch.setattr(bench_cells, "config_dir", lambda: configs)

    def digests():
        bench_cells._code_digest.cache_clear()
        return bench_cells.inputs_digest("planner"), bench_cells.inputs_digest("models/td3")

    try:
        planner, learner = digests()
        assert planner != learner
        with (configs / "planner" / "miqcp.yaml").open("a") as f:
            f.write("\n# changed\n")
        planner2, learner2 = digests()
        assert planner2 != planner and learner2 == learner
        with (configs / "env" / "legjump.yaml").open("a") as f:
            f.write("\n# changed\n")
        planner3, learner3 = digests()
        assert planner3 != planner2 and learner3 != learner2
    finally:
        bench_cells._code_digest.cache_clear()
