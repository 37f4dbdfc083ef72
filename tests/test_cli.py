"""One error style for every command: ``legjump CMD: error: ...``, no traceback, exit 2 (1 for
plan), and output locations checked before the work starts; signals stop workers."""

import json
import re
import signal
import subprocess
import sys
import time

import pytest
from processes import stop_when

from agents.cli import main


def _fails(argv, capfd, message, code=2):
    rc = main(argv)
    err = capfd.readouterr().err
    assert rc == code, err
    assert f"legjump {argv[0]}: error: " in err
    assert message in err
    assert "Traceback" not in err


@pytest.mark.parametrize(
    ("argv", "message"),
    [
        (["evaluate", "--policy", "random", "--suite", "nosuch"], "unknown suite 'nosuch'"),
        (
            ["evaluate", "--policy", "ppo:missing.zip", "--suite", "easy"],
            "policy 'ppo:missing.zip': no checkpoint file 'missing.zip'",
        ),
        (
            ["evaluate", "--policy", "random", "--suite", "easy", "--episodes", "0"],
            "--episodes must be in [1, 50], found 0",
        ),
        (["evaluate", "--policy", "random", "--suite", "easy", "--jobs", "0"], "--jobs must be"),
        (["evaluate", "--policy", "random", "--suite", "easy", "--jobs", "-3"], "found -3"),
        (
            ["evaluate", "--policy", "random:whatever", "--suite", "easy"],
            "policy 'random:whatever': random takes no argument",
        ),
        (
            ["evaluate", "--policy", "planner:fast", "--suite", "easy"],
            "unknown planner mode 'fast'",
        ),
        (
            ["evaluate", "--policy", "planner", "--suite", "easy", "--sim-robot", "nosuch"],
            "--sim-robot nosuch: unknown robot 'nosuch'",
        ),
        (["terrain", "nowhere"], "unknown terrain 'nowhere'"),
    ],
)
def test_input_errors_name_the_value_without_a_traceback(argv, message, capfd):
    _fails(argv, capfd, message)


@pytest.mark.parametrize("value", ["-5", "stiff", "inf"])
def test_bad_mount_stiffness_is_a_usage_error_naming_the_value(value, capfd):
    with pytest.raises(SystemExit) as exit_:
        main(["rig", "emulate", "--port", "0", "--mount-stiffness", value])
    err = capfd.readouterr().err
    assert exit_.value.code == 2 and "Traceback" not in err
    expected = f"argument --mount-stiffness: expected N m/rad > 0 or none, found '{value}'"
    assert f"legjump rig emulate: error: {expected}" in err


def test_malformed_actions_json_names_the_missing_key(tmp_path, capfd):
    acts = tmp_path / "acts.json"
    acts.write_text(json.dumps({"jumps": 5}))
    _fails(["rollout", "--terrain", "flat", "--actions", str(acts)], capfd, "missing key 'status'")
    acts.write_text("[1, 2")
    _fails(["rollout", "--terrain", "flat", "--actions", str(acts)], capfd, "not valid JSON")
    acts.write_text(json.dumps([{"grf_x": 3, "grf_z": [1], "foot_target": [0, 0]}]))
    _fails(["rollout", "--terrain", "flat", "--actions", str(acts)], capfd, "action 0")


def test_output_locations_are_checked_before_the_run(tmp_path, capfd):
    afile = tmp_path / "taken"
    afile.write_text("")
    t0 = time.perf_counter()
    _fails(["demo", "--out", str(afile)], capfd, "is a file, not a folder")
    _fails(
        ["evaluate", "--policy", "planner", "--suite", "mixed", "--out", str(afile / "sub")],
        capfd,
        "cannot write there",
    )
    _fails(
        ["plan", "--terrain", "paper-2", "--png", str(afile / "p.png")],
        capfd,
        f"--png '{afile}': is a file, not a folder",
        code=1,
    )
    assert time.perf_counter() - t0 < 10  # refused up front: no planning, no rollout


def test_plan_png_without_extension_reports_the_file_written(tmp_path, capfd):
    rc = main(["plan", "--terrain", "flat", "--jumps", "1", "--png", str(tmp_path / "plan")])
    err = capfd.readouterr().err
    assert rc == 0
    assert (tmp_path / "plan.png").stat().st_size > 1000
    assert f"wrote {tmp_path / 'plan.png'}" in err


def test_plan_beyond_the_configured_size_is_an_error(capfd):
    _fails(["plan", "--terrain", "flat", "--jumps", "20"], capfd, "jump_limit is 8", code=1)
    _fails(["plan", "--terrain", "flat", "--set", "mip_gap=-1"], capfd, "mip_gap must be", code=1)


def test_debug_shows_the_traceback(capfd):
    assert main(["--debug", "terrain", "nowhere"]) == 2
    assert "Traceback" in capfd.readouterr().err


def _signal_after_an_episode(cmd, tmp_path, sig, code) -> str:
    """Start ``cmd`` (2 evaluation workers on ``mixed``), send it ``sig`` once its progress bar
    shows an episode done; check that it exits ``code`` within 30 s and leaves no worker
    alive. Returns its stderr."""

    def ready(err: str, started: set[int]) -> bool:
        return len(started) >= 2 and bool(re.search(r"\| *[1-9][0-9]*/60", err))

    return stop_when(cmd, tmp_path / "stderr.txt", ready, sig, code, wait_s=30)


def test_sigterm_stops_a_benchmark_script_and_its_workers(tmp_path):
    """A benchmark's main under ``run_script`` (its ``__main__``): SIGTERM stops the evaluation
    workers and exits 143 with one line, not with the workers' broken-pipe tracebacks."""
    script = tmp_path / "bench.py"
    script.write_text(
        "import sys\n"
        "from agents.cli import run_script\n"
        "from agents.evaluate import iter_episodes\n"
        "from agents.suites import load_suite\n"
        "def main():\n"
        "    for _ in iter_episodes('planner:open_loop', load_suite('mixed'), None, 2):\n"
        "        pass\n"
        "if __name__ == '__main__':\n"
        "    sys.exit(run_script('bench.py', main))\n"
    )
    log = _signal_after_an_episode([sys.executable, str(script)], tmp_path, signal.SIGTERM, 143)
    assert log.splitlines()[-1] == "bench.py: terminated"
    assert "Traceback" not in log


@pytest.mark.parametrize(
    ("sig", "code"),
    [(signal.SIGTERM, 143), pytest.param(signal.SIGINT, 130, marks=pytest.mark.slow)],
)
def test_signal_stops_evaluate_workers_and_writes_partial_results(tmp_path, sig, code):
    out = tmp_path / "res"
    cmd = [sys.executable, "-m", "agents.cli", "evaluate", "--policy", "random", "--suite",
           "mixed", "--jobs", "2", "--out", str(out)]  # fmt: skip
    log = _signal_after_an_episode(cmd, tmp_path, sig, code)
    assert log.splitlines()[-1] == ("legjump evaluate: terminated" if code == 143 else
                                    "legjump evaluate: interrupted")  # fmt: skip
    summary = json.loads((out / "results.json").read_text())
    assert summary["partial"] is True and 1 <= summary["episodes"] < 60
    assert re.fullmatch(r"[0-9a-f]{40}", summary["stamp"]["git_commit"])  # which code made it


@pytest.mark.slow
def test_ctrl_c_stops_a_scip_plan_within_seconds(tmp_path):
    """SCIP solves in worker threads release the GIL and are stopped by SCIP's own interrupt:
    Ctrl-C ends the command with 130, not a 'solver SCIP failed' after the whole search."""
    log = tmp_path / "stderr.txt"
    cmd = [sys.executable, "-m", "agents.cli", "plan", "--terrain", "paper-2", "--solver", "SCIP"]
    with open(log, "wb") as err:
        proc = subprocess.Popen(cmd, stdout=subprocess.DEVNULL, stderr=err)
    deadline = time.monotonic() + 120
    while time.monotonic() < deadline and "take-off: incumbent" not in log.read_text():
        time.sleep(0.1)
    time.sleep(2.0)  # into the 2-jump search, SCIP's long part
    t0 = time.monotonic()
    proc.send_signal(signal.SIGINT)
    try:
        proc.wait(timeout=30)
    except subprocess.TimeoutExpired:
        proc.kill()
        raise
    assert proc.returncode == 130, log.read_text()
    assert time.monotonic() - t0 < 5
    assert "legjump plan: interrupted" in log.read_text()
    assert "failed" not in log.read_text()


def _catches_sigterm(pid: int) -> bool:
    """Whether process ``pid`` has a SIGTERM handler installed (Linux's /proc)."""
    with open(f"/proc/{pid}/status") as status:
        caught = next(line for line in status if line.startswith("SigCgt:"))
    return bool(int(caught.split()[1], 16) >> (signal.SIGTERM - 1) & 1)


@pytest.mark.parametrize("delay", [0.0, 0.3, 0.6])
def test_sigterm_while_the_command_loads_ends_cleanly(delay):
    """A SIGTERM while the command loads its modules (MuJoCo, the planner: about a second),
    once the command handles it, exits 143 with one line, not by the signal's default action
    nor as the ImportError a C extension's interrupted initialization raises."""
    proc = subprocess.Popen(
        [sys.executable, "-m", "agents.cli", "evaluate", "--policy", "planner", "--suite", "hard"],
        stderr=subprocess.PIPE, text=True,
    )  # fmt: skip
    deadline = time.monotonic() + 30
    while not _catches_sigterm(proc.pid) and time.monotonic() < deadline:
        time.sleep(0.01)
    time.sleep(delay)  # somewhere in the command's imports
    proc.send_signal(signal.SIGTERM)
    assert proc.wait(30) == 143
    err = proc.stderr.read()
    assert "terminated" in err
    assert "Traceback" not in err


def test_a_signal_an_import_turned_into_an_error_exits_as_the_signal(capfd):
    """MuJoCo's pybind11 modules raise ``ImportError: initialization failed`` from a signal
    raised during their import: the command exits 143 (130 for Ctrl-C), one line."""
    from agents.cli import Terminated, guarded

    def interrupted_import(signal_exc):
        def body():
            try:
                raise signal_exc
            except BaseException as exc:
                raise ImportError("initialization failed") from exc

        return body

    assert guarded(interrupted_import(Terminated()), lambda: "legjump x") == 143
    assert guarded(interrupted_import(KeyboardInterrupt()), lambda: "legjump x") == 130
    assert capfd.readouterr().err == "legjump x: terminated\nlegjump x: interrupted\n"
    with pytest.raises(ImportError):  # an import that fails by itself is still a crash
        guarded(lambda: __import__("no_such_module_anywhere"), lambda: "legjump x")


def test_parser_and_early_input_errors_load_no_heavy_module():
    """`legjump --help` and the input checks before a command's work import neither torch,
    SB3, MuJoCo, matplotlib nor the planner (each costs seconds)."""
    heavy = ("torch", "stable_baselines3", "mujoco", "matplotlib", "planners")
    code = (
        "import sys\n"
        "from agents.cli import main\n"
        "codes = [main(['imitate', '--method', 'bc', '--out', 'x', '--episodes', '0']),\n"
        "         main(['train', '--algo', 'dqn', '--out', 'x'])]\n"
        f"print(codes, [m for m in {heavy!r} if m in sys.modules])\n"
    )
    run = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, timeout=60)
    assert run.stdout.strip() == "[2, 2] []", run.stdout + run.stderr
    assert "--episodes: expected >= 1, found 0" in run.stderr
    assert "unknown algorithm 'dqn'" in run.stderr
