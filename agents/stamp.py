"""The stamp every result JSON carries: what produced it, where and when.

:func:`stamp` is :func:`agents.agent_dir.provenance` (git commit and dirty flag, package
versions, Python, the command) plus the solver packages, the CPU, the argv and the date.
:func:`write_result` writes a benchmark's JSON with it; a script that merges new rows into
the kept ones of an earlier run stamps each new row with :func:`stamped`, so that a table
mixing revisions says which row came from which.
"""

from __future__ import annotations

import datetime
import json
import os
import platform
import sys
from pathlib import Path
from typing import Any

from agents.agent_dir import PACKAGES, provenance

SOLVERS = ("scipy", "cvxpy", "highspy", "pyscipopt", "clarabel", "casadi")
"""Packages beside :data:`agents.agent_dir.PACKAGES` whose versions a result records."""


def cpu_name() -> str:
    """The CPU's model name (``/proc/cpuinfo``), else what :mod:`platform` says."""
    try:
        for line in Path("/proc/cpuinfo").read_text().splitlines():
            if line.startswith("model name"):
                return line.split(":", 1)[1].strip()
    except OSError:
        pass
    return platform.processor() or platform.machine()


def stamp() -> dict[str, Any]:
    """Commit, dirty flag, package versions, Python, CPU, argv and UTC date of this run."""
    return {
        **provenance(PACKAGES + SOLVERS),
        "argv": list(sys.argv),
        "cpu": cpu_name(),
        "cpus": os.cpu_count(),
        "machine": platform.machine(),
        "date": datetime.datetime.now(datetime.timezone.utc).isoformat(timespec="seconds"),
    }


def stamped(row: dict[str, Any]) -> dict[str, Any]:
    """``row`` with this run's ``stamp`` as its first key, so a reader of the file's head
    sees the commit (a row that later runs merge beside their own)."""
    return {"stamp": stamp(), **{k: v for k, v in row.items() if k != "stamp"}}


def write_result(path: str | os.PathLike, result: dict[str, Any], indent: int = 1) -> Path:
    """Write ``result`` with this run's ``stamp`` as JSON to ``path`` (folders made)."""
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    path.write_text(json.dumps(stamped(result), indent=indent) + "\n")
    return path
