"""Issue 28's inputs that gave tracebacks: each is now one line on stderr, ``legjump <cmd>:
error: ...`` naming the value, exit 2 (1 for plan), and a failed run leaves no folder behind.
Also the minor list: budgets rounded and said, settle times and render sizes bounded."""

import json
import shutil
from pathlib import Path

import pytest
import yaml

from agents.cli import build_parser, main
from agents.outputs import removed_if_failed
from agents.train import TrainSettings, _resolved
from leg_env.config import ConfigError
from leg_env.env import LegJumpEnv

MODELS = Path(__file__).resolve().parent.parent / "models"
TRAINING = """\
features: [flat]
terrain_repeats: 2
curriculum: {start: 0.0, step: 0.1, max: 1.0, threshold: 0.5, window: 10}
eval: {freq: 64, episodes: 2, difficulty: 0.2}
checkpoint_freq: 64
"""


def _ppo(d: Path, extra: str = "", **sizes) -> Path:
    """A tiny PPO file in ``d`` with ``extra`` lines and keys of ``sizes`` replaced."""
    keys = {"n_steps": 32, "batch_size": 32, "net_arch": "[16, 16]"} | sizes
    path = d / "ppo.yaml"
    path.write_text(
        f"LegJump-v3:\n  n_timesteps: 64\n  n_envs: 1\n  normalize: false\n"
        f"  n_steps: {keys['n_steps']}\n  batch_size: {keys['batch_size']}\n  n_epochs: 1\n"
        f"  policy_kwargs: {{net_arch: {keys['net_arch']}}}\n{extra}"
    )
    return path


def _train(d: Path, config: Path, *more: str) -> list[str]:
    (d / "training.yaml").write_text(TRAINING)
    return ["train", "--algo", "ppo", "--out", str(d / "out"), "--config", str(config),
            "--training", str(d / "training.yaml"), *more]  # fmt: skip


def _truncated_agent(d: Path) -> Path:
    """A copy of ``models/ppo`` whose observation statistics (``vecnormalize.npz``, what the
    safe loader reads) are cut in half."""
    agent = d / "agent"
    shutil.copytree(MODELS / "ppo", agent)
    npz = agent / "vecnormalize.npz"
    npz.write_bytes(npz.read_bytes()[: npz.stat().st_size // 2])
    return agent


def _misfit_agent(d: Path) -> Path:
    """A copy of ``models/bc`` whose config.yaml declares another network than its weights."""
    agent = d / "agent"
    shutil.copytree(MODELS / "bc", agent)
    cfg = yaml.safe_load((agent / "config.yaml").read_text())
    cfg["network"]["policy_kwargs"]["net_arch"] = [8]
    (agent / "config.yaml").write_text(yaml.safe_dump(cfg))
    return agent


def _run_dir(d: Path, config: str | None, checkpoint: Path | None = None) -> Path:
    """A run folder with ``config.yaml`` text and ``checkpoints/rl_model_64_steps.zip``."""
    ckpt = d / "run" / "checkpoints" / "rl_model_64_steps.zip"
    ckpt.parent.mkdir(parents=True)
    if config is not None:
        (d / "run" / "config.yaml").write_text(config)
    if checkpoint is None:
        ckpt.write_bytes(b"PK")
    else:
        shutil.copy(checkpoint, ckpt)
    return ckpt


def _ppo_run_with_a_sac_checkpoint(d: Path) -> list[str]:
    cfg = yaml.safe_load((MODELS / "ppo" / "config.yaml").read_text())
    cfg["hyperparams"] |= {"n_envs": 1, "n_timesteps": 128}
    ckpt = _run_dir(d, yaml.safe_dump(cfg), MODELS / "sac" / "model.zip")
    stats = ckpt.with_name("rl_model_vecnormalize_64_steps.npz")
    shutil.copy(MODELS / "ppo" / "vecnormalize.npz", stats)
    return ["train", "--resume", str(ckpt)]


@pytest.fixture(scope="module")
def plan(tmp_path_factory):
    """A one-jump plan JSON of flat (as a dict)."""
    from leg_env.env_config import load_env_config
    from leg_env.robot import load_robot
    from leg_env.terrain import load_terrain
    from planners import MiqcpPlanner, load_planner_config

    planner = MiqcpPlanner(
        load_robot(), load_terrain("flat"), load_planner_config(),
        stand_height=load_env_config().stand_height,
    )  # fmt: skip
    return json.loads(planner.plan(n_jumps=1).to_json())


def _rollout(d: Path, data) -> list[str]:
    path = d / "actions.json"
    path.write_text(data if isinstance(data, str) else json.dumps(data))
    return ["rollout", "--terrain", "flat", "--actions", str(path)]


def _evaluate(d: Path, policy: str) -> list[str]:
    return ["evaluate", "--policy", policy, "--suite", "easy", "--episodes", "1", "--out",
            str(d / "out")]  # fmt: skip


def _edit(plan: dict, change) -> dict:
    p = json.loads(json.dumps(plan))
    change(p)
    return p


CASES = {
    # evaluate
    "evaluate --seed -1": (
        lambda d, p: ["evaluate", "--policy", "random", "--suite", "easy", "--seed", "-1"],
        "--seed: expected an integer in [0, 2**32 - 1], found -1",
    ),
    "evaluate a truncated vecnormalize.npz": (
        lambda d, p: _evaluate(d, str(_truncated_agent(d))),
        "{d}/agent/vecnormalize.npz: not observation statistics (",
    ),
    "evaluate an agent whose weights do not fit its network record": (
        lambda d, p: _evaluate(d, str(_misfit_agent(d))),
        "{d}/agent/model.zip: its weights do not fit the network of its config.yaml (",
    ),
    "evaluate ppo:models/sac/model.zip without --trust-pickle": (
        lambda d, p: _evaluate(d, f"ppo:{MODELS / 'sac' / 'model.zip'}"),
        "SB3's load unpickles the checkpoint, which can run code; pass --trust-pickle",
    ),
    # train: values SB3 refuses, memory, the command line
    "train batch_size: 1": (
        lambda d, p: _train(d, _ppo(d, batch_size=1)),
        "ppo.yaml: Stable-Baselines3 refused the hyperparameters: AssertionError: `batch_size`",
    ),
    "train target_kl: abc": (
        lambda d, p: _train(d, _ppo(d, "  target_kl: abc\n")),
        "LegJump-v3.target_kl: expected a number, found 'abc'",
    ),
    "train clip_range_vf: abc": (
        lambda d, p: _train(d, _ppo(d, "  clip_range_vf: abc\n")),
        "LegJump-v3.clip_range_vf: expected a number, found 'abc'",
    ),
    "train rollout_buffer_class: foo": (
        lambda d, p: _train(d, _ppo(d, "  rollout_buffer_class: foo\n")),
        "LegJump-v3.rollout_buffer_class: expected null (a class or object, not data), found 'foo'",
    ),
    "train n_steps: 1e12": (
        lambda d, p: _train(d, _ppo(d, n_steps=10**12)),
        "{'n_steps': 1000000000000, 'n_envs': 1}",
    ),
    "train a huge net_arch": (
        lambda d, p: _train(d, _ppo(d, net_arch="[100000, 100000, 100000]")),
        "networks 596 GiB from policy_kwargs.net_arch [100000, 100000, 100000]",
    ),
    "train learning_rate: .inf": (
        lambda d, p: _train(d, _ppo(d, "  learning_rate: .inf\n")),
        "LegJump-v3.learning_rate: must be finite, found inf",
    ),
    "train learning_rate: .nan": (
        lambda d, p: _train(d, _ppo(d, "  learning_rate: .nan\n")),
        "LegJump-v3.learning_rate: must be finite, found nan",
    ),
    "train max_grad_norm: -1": (
        lambda d, p: _train(d, _ppo(d, "  max_grad_norm: -1\n")),
        "LegJump-v3.max_grad_norm: must be > 0, found -1.0",
    ),
    "train --seed -1": (
        lambda d, p: _train(d, _ppo(d), "--seed", "-1"),
        "--seed: expected an integer in [0, 2**32 - 1], found -1",
    ),
    "train --out a file": (
        lambda d, p: [*_train(d, _ppo(d)), "--out", str(d / "ppo.yaml")],
        f"--out '{{d}}{'/'}ppo.yaml': is a file, not a folder",
    ),
    "train a YAML tag": (
        lambda d, p: _train(d, _ppo(d, "  gamma: !!python/object/apply:os.getcwd []\n")),
        "could not determine a constructor for the tag "
        "'tag:yaml.org,2002:python/object/apply:os.getcwd' at line 9, column 10",
    ),
    # train --resume
    "resume another algorithm's checkpoint": (
        lambda d, p: _ppo_run_with_a_sac_checkpoint(d),
        "rl_model_64_steps.zip': not a ppo checkpoint of the run: ",
    ),
    "resume a config.yaml without algo": (
        lambda d, p: ["train", "--resume", str(_run_dir(d, "seed: 0\n"))],
        "config.yaml: missing key(s) ['algo', 'hyperparams', 'training']",
    ),
    "resume invalid YAML": (
        lambda d, p: ["train", "--resume", str(_run_dir(d, "algo: [ppo\n"))],
        "config.yaml: not valid YAML: while parsing a flow sequence",
    ),
    "resume a non-mapping": (
        lambda d, p: ["train", "--resume", str(_run_dir(d, "- ppo\n"))],
        "config.yaml: expected a mapping at the top level, found list",
    ),
    # rollout and plan JSON
    "rollout JSON 100,000 deep": (
        lambda d, p: _rollout(d, "[" * 100_000 + "]" * 100_000),
        "not valid JSON (nested too deep for Python's parser)",
    ),
    "rollout a plan's final: null": (
        lambda d, p: _rollout(d, _edit(p, lambda x: x.update(final=None))),
        "final: the last landing is null after jumps",
    ),
    "rollout a one-element foothold": (
        lambda d, p: _rollout(d, _edit(p, lambda x: x["jumps"][0].update(foothold=[0.1]))),
        "jumps[0].foothold: expected [x, z], found [0.1]",
    ),
    "rollout a one-element com_landing": (
        lambda d, p: _rollout(d, _edit(p, lambda x: x["jumps"][0].update(com_landing=[0.1]))),
        "jumps[0].com_landing: expected [x, z], found [0.1]",
    ),
    "rollout a plan beyond jump_limit": (
        lambda d, p: _rollout(d, _edit(p, lambda x: x.update(jumps=x["jumps"] * 13))),
        "the plan has 13 jumps; the planner config's jump_limit is",
    ),
    "rollout a plan's bad terrain": (
        lambda d, p: _rollout(d, _edit(p, lambda x: x.update(terrain={"name": "x"}))),
        "terrain: missing key 'segments'",
    ),
    "rollout a plan's bad robot": (
        lambda d, p: _rollout(d, _edit(p, lambda x: x["robot"].update(l1=-1))),
        "robot: unknown key(s) ['l1']",
    ),
    # options named, outputs checked first
    "plan --png x.txt": (
        lambda d, p: ["plan", "--terrain", "flat", "--png", str(d / "x.txt")],
        "--png '{d}/x.txt': expected a .png file, found '.txt'",
    ),
    "plan --set naming the option": (
        lambda d, p: ["plan", "--terrain", "flat", "--set", "mip_gap=-1"],
        "miqcp.yaml with --set mip_gap=-1: mip_gap must be in [0, 1), found -1.0",
    ),
    "plan --max-jumps naming the option": (
        lambda d, p: ["plan", "--terrain", "flat", "--max-jumps", "99"],
        "miqcp.yaml with --max-jumps 99: max_jumps must be <= jump_limit",
    ),
    "imitate --out under a file": (
        lambda d, p: ["imitate", "--method", "bc", "--out", str(_ppo(d) / "x")],
        "--out '{d}/ppo.yaml/x': cannot write there (Not a directory)",
    ),
    "imitate --seed -1": (
        lambda d, p: ["imitate", "--method", "bc", "--out", str(d / "out"), "--seed", "-1"],
        "--seed: expected an integer in [0, 2**32 - 1], found -1",
    ),
    "log --png under a file": (
        lambda d, p: ["log", str(d / "none.npz"), "--png", str(_ppo(d) / "x.png")],
        "--png '{d}/ppo.yaml': is a file, not a folder",
    ),
}


@pytest.mark.parametrize("case", list(CASES))
def test_an_input_error_is_one_line_naming_the_value(case, tmp_path, plan, capfd):
    make, message = CASES[case]
    argv = make(tmp_path, plan)
    rc = main(argv)
    err = capfd.readouterr().err
    lines = [line for line in err.splitlines() if line.strip()]
    assert rc == (1 if argv[0] == "plan" else 2), err
    assert "Traceback" not in err
    assert len(lines) == 1 and lines[0].startswith(f"legjump {argv[0]}: error: "), err
    assert message.replace("{d}", str(tmp_path)) in lines[0]
    assert not (tmp_path / "out").exists(), "the failed run left its output folder"


def _trusted_error(argv: list[str], capfd) -> str:
    """Run ``argv`` (with ``--trust-pickle``): exit 2, the unpickling warning, then one error
    line (returned), no traceback."""
    rc = main(argv)
    err = capfd.readouterr().err
    lines = [line for line in err.splitlines() if line.strip()]
    assert rc == 2 and "Traceback" not in err, err
    assert len(lines) == 2 and lines[0].startswith("legjump: warning: --trust-pickle: "), err
    assert lines[1].startswith(f"legjump {argv[0]}: error: "), err
    return lines[1]


def test_a_trusted_sb3_zip_of_another_algorithm_is_one_line(tmp_path, capfd):
    """With --trust-pickle SB3's load reads the SAC zip as PPO and refuses it: said in one
    line after the warning, and no output folder is left."""
    argv = [*_evaluate(tmp_path, f"ppo:{MODELS / 'sac' / 'model.zip'}"), "--trust-pickle"]
    assert "does not load: TypeError" in _trusted_error(argv, capfd)
    assert not (tmp_path / "out").exists()


def test_resuming_an_older_run_of_another_algorithm_needs_trust_and_is_one_line(tmp_path, capfd):
    """A run without the network record (the older layout) resumes only through SB3's
    pickle-based load: refused without --trust-pickle; with it, a SAC checkpoint in a PPO run
    is one line after the warning, which leaves the run's progress.csv as it was."""
    argv = _ppo_run_with_a_sac_checkpoint(tmp_path)
    shutil.copy(MODELS / "ppo" / "progress.csv", tmp_path / "run" / "progress.csv")
    config = tmp_path / "run" / "config.yaml"
    cfg = yaml.safe_load(config.read_text())
    del cfg["network"]
    config.write_text(yaml.safe_dump(cfg))
    assert main(argv) == 2
    err = capfd.readouterr().err.strip()
    assert "\n" not in err and "no network record" in err and "--trust-pickle" in err, err
    line = _trusted_error([*argv, "--trust-pickle"], capfd)
    assert "rl_model_64_steps.zip': not a ppo checkpoint of the run: TypeError" in line
    assert sorted(p.name for p in (tmp_path / "run").iterdir()) == [
        "checkpoints", "config.yaml", "progress.csv",
    ]  # fmt: skip


def test_train_writes_nothing_before_the_model_is_built(tmp_path, capfd):
    """A refused value leaves no config.yaml, so the next run is not refused as 'already holds
    a run'."""
    assert main(_train(tmp_path, _ppo(tmp_path, batch_size=1))) == 2
    assert not (tmp_path / "out").exists()
    (tmp_path / "out").mkdir()  # an existing empty folder stays, and holds nothing after
    assert main(_train(tmp_path, _ppo(tmp_path, batch_size=1))) == 2
    assert list((tmp_path / "out").iterdir()) == []
    assert "already holds a run" not in capfd.readouterr().err


def test_a_failed_block_removes_only_the_empty_folders_it_created(tmp_path):
    with pytest.raises(KeyError), removed_if_failed(tmp_path / "a" / "b"):
        (tmp_path / "a" / "b").mkdir(parents=True)
        raise KeyError
    assert list(tmp_path.iterdir()) == []
    with pytest.raises(KeyError), removed_if_failed(tmp_path / "a" / "b"):
        (tmp_path / "a" / "b").mkdir(parents=True)
        (tmp_path / "a" / "b" / "results.json").write_text("{}")  # partial results stay
        raise KeyError
    assert (tmp_path / "a" / "b" / "results.json").is_file()


def test_a_budget_is_rounded_up_to_the_algorithms_unit_and_said(tmp_path):
    """PPO collects n_steps x n_envs jumps before it checks the budget: --timesteps 16 with
    32 x 2 trains 64 jumps, and the run says so (and records 64)."""
    cfg = _ppo(tmp_path, n_steps=32)
    algo_cfg, _, note = _resolved(TrainSettings("ppo", tmp_path, 16, 2, 0, cfg))
    assert algo_cfg.n_timesteps == 64
    assert note == (
        "budget: 16 jumps rounded up to 64, a whole number of ppo's 64 jumps between budget checks"
    )
    assert _resolved(TrainSettings("ppo", tmp_path, 128, 2, 0, cfg))[2] is None


@pytest.mark.parametrize(
    ("override", "message"),
    [
        ({"reset_settle_time": 1e9}, "reset_settle_time must be in [0, max_settle_time = 10.0] s"),
        ({"settle_time": 1e9}, "settle_time must be in [0, max_settle_time = 10.0] s"),
        ({"render_width": 4000}, "1920 x 1080 px offscreen buffer, found 4000 x 360"),
    ],
)
def test_env_settings_that_would_hang_or_fail_later_are_refused_at_construction(override, message):
    with pytest.raises(ConfigError) as exc:
        LegJumpEnv(render_mode="rgb_array", **override)
    assert message in str(exc.value) and next(iter(override)) in str(exc.value)


def test_help_needs_no_config_files(tmp_path, monkeypatch):
    """An empty LEGJUMP_CONFIGS folder: --help still works (the commands load configs when
    they run)."""
    monkeypatch.setenv("LEGJUMP_CONFIGS", str(tmp_path))
    assert "rig" in build_parser().format_help()
