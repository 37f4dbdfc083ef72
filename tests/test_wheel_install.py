"""The project installs as a wheel (not editable) and runs from any directory: the bundled
robots, terrains, suites, settings and committed models travel as package data.

A wheel is built from a copy of the source tree (so no stale ``build/`` leaks in), installed
with ``--no-deps`` into a fresh venv that reaches the heavy dependencies through
``PYTHONPATH`` (offline and quick: nothing is downloaded), and run from an empty directory.
"""

import os
import shutil
import subprocess
import sys
import sysconfig
import textwrap
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]
SKIP = shutil.ignore_patterns(
    ".git", ".venv", "build", "*.egg-info", "__pycache__", ".*_cache", "out", "results", "demo"
)

CHECK = textwrap.dedent(
    """
    import gymnasium as gym
    import leg_env, planners

    from agents.policies import make_policy
    from leg_env.config import config_dir
    from planners.policy import PlannerPolicy

    assert "site-packages" in leg_env.__file__, leg_env.__file__
    assert "site-packages" in str(config_dir()), config_dir()
    env = gym.make("LegJump-v3", terrain="paper-2")
    obs, _ = env.reset(seed=0)
    PlannerPolicy(env.unwrapped)
    make_policy("models/ppo", env.unwrapped).predict(obs)
    print("ok")
    """
)


def _run(cmd: list[str], cwd: Path, env: dict[str, str]) -> str:
    run = subprocess.run(cmd, cwd=cwd, env=env, capture_output=True, text=True, timeout=600)
    assert run.returncode == 0, f"{cmd}: {run.stdout[-2000:]}{run.stderr[-2000:]}"
    return run.stdout


@pytest.mark.slow
def test_wheel_runs_from_an_empty_directory(tmp_path):
    src = tmp_path / "src"
    shutil.copytree(ROOT, src, ignore=SKIP)
    wheels = tmp_path / "wheels"
    pip = [sys.executable, "-m", "pip"]
    base = {k: v for k, v in os.environ.items() if k not in ("PYTHONPATH", "LEGJUMP_CONFIGS")}
    quiet = ["-q", "--disable-pip-version-check", "--no-input"]
    build = ["wheel", *quiet, "--no-deps", "--no-build-isolation", "-w", str(wheels), str(src)]
    _run([*pip, *build], tmp_path, base)
    (wheel,) = wheels.glob("legjump-*.whl")

    venv = tmp_path / "venv"
    _run([sys.executable, "-m", "venv", "--without-pip", str(venv)], tmp_path, base)
    python = venv / "bin" / "python"
    install = ["--python", str(python), "install", *quiet, "--no-deps", str(wheel)]
    _run([*pip, *install], tmp_path, base)
    deps = "\n".join(dict.fromkeys(sysconfig.get_paths()[k] for k in ("purelib", "platlib")))
    # The dependencies come after the venv's own site-packages, so the wheel's legjump wins.
    env = {**base, "PYTHONPATH": "", "MUJOCO_GL": base.get("MUJOCO_GL", "egl")}
    site = _run([str(python), "-c", "import site; print(site.getsitepackages()[0])"], tmp_path, env)
    (Path(site.strip()) / "legjump_deps.pth").write_text(deps + "\n")

    empty = tmp_path / "empty"
    empty.mkdir()
    assert _run([str(python), "-c", CHECK], empty, env).strip().endswith("ok")
    _run([str(venv / "bin" / "legjump"), "demo", "--out", "demo", "--no-video"], empty, env)
    assert (empty / "demo" / "demo.png").is_file()
