"""The cells of ``legjump benchmark`` (:mod:`agents.benchmark`): one policy (one seed of it) on
one terrain set with one robot, run and kept as ``DIR/cells/ROBOT/SET/POLICY.json``, and read
back while its inputs (:func:`inputs_digest`) are unchanged."""

from __future__ import annotations

import contextlib
import functools
import hashlib
import json
import os
import platform
from collections.abc import Iterator
from pathlib import Path
from typing import Any

from agents.benchmark import CELLS, NOMINAL, RIG, PolicyRun, TerrainSet
from agents.evaluate import iter_episodes, summarise
from agents.expert_data import ROLLOUT_PACKAGES, source_digest
from leg_env.config import config_dir
from leg_env.robot import load_robot


def machine() -> dict[str, Any]:
    """The machine a cell ran on."""
    return {
        "node": platform.node(),
        "system": platform.system(),
        "machine": platform.machine(),
        "processor": platform.processor() or None,
        "cpu_count": os.cpu_count(),
    }


PLANNER_KINDS = ("planner", "nlp")
"""Policy kinds (``KIND[:ARG]``) whose episodes run the planner's code."""


def rollout_packages(spec: str) -> tuple[str, ...]:
    """The packages whose code runs an episode of the policy ``spec``: the env's (physics,
    controller, observation) for every policy, the planner's too for a planner policy."""
    kind = spec.partition(":")[0]
    return ROLLOUT_PACKAGES if kind in PLANNER_KINDS else ("leg_env",)


@functools.cache
def _code_digest(packages: tuple[str, ...]) -> str:
    """SHA-256 (hex) over the source of ``packages`` (:func:`rollout_packages`) and the
    bundled configs' YAML (names and bytes, sorted): every one, but the planner's
    (``configs/planner/``) where ``packages`` leave the planner out."""
    h = hashlib.sha256(source_digest(packages).encode())
    root = config_dir()
    for f in sorted(root.rglob("*.yaml")):
        rel = f.relative_to(root)
        if rel.parts[0] == "planner" and "planners" not in packages:
            continue
        h.update(rel.as_posix().encode() + b"\0" + f.read_bytes())
    return h.hexdigest()


def inputs_digest(spec: str) -> str:
    """SHA-256 (hex) of what a cell of the policy ``spec`` depends on besides its key's
    names: :func:`_code_digest` of its :func:`rollout_packages` (so a planner change leaves
    the learners' cells standing), and the files of the policy where ``spec`` names one (an
    agent directory's top-level files, a model file, ``ALGO:PATH``'s file)."""
    h = hashlib.sha256(_code_digest(rollout_packages(spec)).encode())
    path = Path(spec)
    if not path.exists() and ":" in spec:
        path = Path(spec.split(":", 1)[1])
    files = sorted(p for p in path.iterdir() if p.is_file()) if path.is_dir() else [path]
    for f in files:
        if f.is_file():
            h.update(f.name.encode() + b"\0" + f.read_bytes())
    return h.hexdigest()


def cell_path(out: Path, robot: str, set_name: str, run: PolicyRun) -> Path:
    return out / CELLS / robot / set_name / f"{run.tag}.json"


@contextlib.contextmanager
def rig_backend(robot_name: str = NOMINAL) -> Iterator[dict[str, Any]]:
    """``env_kwargs`` of an env on the emulated rig in lockstep, served from a thread here;
    the link and the emulator are closed on leaving (also on Ctrl-C and SIGTERM)."""
    from leg_env.env_config import load_env_config
    from leg_env.hardware.emulator import RigEmulator
    from leg_env.hardware.rig_io import RigIO

    robot = load_robot(robot_name)
    emulator = RigEmulator(robot, lockstep=True).start()
    io = None
    try:
        io = RigIO(emulator.address, robot, None, load_env_config().timestep, "emulator")
        yield {"io": io}
    finally:
        if io is not None:
            io.close()
        emulator.stop()


def run_cell(
    run: PolicyRun,
    set_name: str,
    terrain_set: TerrainSet,
    robot: str,
    episodes: int,
    jobs: int,
    out: Path,
    provenance: dict[str, Any],
    inputs: str,
) -> dict[str, Any]:
    """The summary of one cell: read from its file if that holds the same run (``inputs``:
    the policy's :func:`inputs_digest`), else evaluated and written (renamed into place, so
    an interrupted cell leaves no file)."""
    path = cell_path(out, robot, set_name, run)
    n = min(episodes, terrain_set.n_terrains)
    key = {
        "policy": run.label,
        "seed": run.seed,
        "spec": run.spec,
        "robot": robot,
        "set": set_name,
        "options": [list(o) for o in run.options],
        "requested": n,
        "inputs": inputs,
    }
    if path.is_file():
        kept = json.loads(path.read_text())
        if kept.get("cell") == json.loads(json.dumps(key)):
            return kept
    options = dict(run.options)
    with contextlib.ExitStack() as stack:
        if robot == RIG:
            env_kwargs = stack.enter_context(rig_backend())
            jobs = 1  # one emulator serves one session
        else:
            env_kwargs = {} if robot == NOMINAL else {"sim_robot": load_robot(robot)}
        episodes = iter_episodes(
            run.spec,
            terrain_set,
            n,
            jobs,
            progress=False,
            env_kwargs=env_kwargs,
            policy_options=options,
        )
        with contextlib.closing(episodes):  # Ctrl-C, SIGTERM: the workers stop here
            results = list(episodes)
    summary = summarise(run.label, set_name, results)
    summary.update(cell=key, provenance=provenance, machine=machine())
    path.parent.mkdir(parents=True, exist_ok=True)
    tmp = path.with_suffix(".tmp")
    tmp.write_text(json.dumps(summary, indent=1))
    tmp.replace(path)
    return summary


def read_cells(out: Path) -> list[dict[str, Any]]:
    """Every kept cell under ``out``, in a stable order."""
    return [json.loads(p.read_text()) for p in sorted((out / CELLS).glob("*/*/*.json"))]
