"""Process-tree helpers for the signal tests: who a command started, who is still alive, one
way to stop a command with a signal and check that it left nothing behind, and a poll."""

import subprocess
import time
from collections.abc import Callable
from pathlib import Path


def _parents() -> dict[int, int]:
    """Each live PID's parent, from /proc."""
    out = {}
    for stat in Path("/proc").glob("[0-9]*/stat"):
        try:
            out[int(stat.parent.name)] = int(stat.read_text().rsplit(")", 1)[1].split()[1])
        except (OSError, IndexError, ValueError):
            continue
    return out


def children(pid: int) -> set[int]:
    """PIDs whose parent is ``pid``."""
    return {p for p, parent in _parents().items() if parent == pid}


def descendants(pid: int) -> set[int]:
    """PIDs below ``pid`` in the process tree."""
    parents = _parents()
    found, frontier = set(), {pid}
    while frontier:
        frontier = {p for p, parent in parents.items() if parent in frontier} - found
        found |= frontier
    return found


def alive(pid: int) -> bool:
    """Whether ``pid`` runs (a zombie does not)."""
    try:
        state = Path(f"/proc/{pid}/stat").read_text().rsplit(")", 1)[1].split()[0]
    except OSError:
        return False
    return state != "Z"


def wait_until(cond: Callable[[], bool], timeout: float = 2.0) -> bool:
    """Whether ``cond()`` holds within ``timeout`` (s), polled every 5 ms."""
    end = time.monotonic() + timeout
    while time.monotonic() < end:
        if cond():
            return True
        time.sleep(0.005)
    return cond()


def stop_when(
    cmd: list[str],
    log: Path,
    ready: Callable[[str, set[int]], bool],
    sig: int,
    code: int,
    cwd: Path | None = None,
    wait_s: float = 60.0,
) -> str:
    """Start ``cmd`` (stderr to ``log``), send it ``sig`` once ``ready(stderr, processes it
    started)`` is true; check that it exits ``code`` within ``wait_s`` and that none of the
    processes it started outlives it. Returns its stderr."""
    with open(log, "wb") as err:
        proc = subprocess.Popen(cmd, stdout=subprocess.DEVNULL, stderr=err, cwd=cwd)
    started: set[int] = set()
    deadline = time.monotonic() + 180
    while time.monotonic() < deadline and not ready(log.read_text(), started):
        assert proc.poll() is None, log.read_text()
        time.sleep(0.2)
        started |= descendants(proc.pid)
    started |= descendants(proc.pid)
    assert ready(log.read_text(), started), "the command never got ready"
    proc.send_signal(sig)
    try:
        proc.wait(timeout=wait_s)
    except subprocess.TimeoutExpired:
        proc.kill()
        raise
    assert proc.returncode == code, log.read_text()
    deadline = time.monotonic() + 15
    while time.monotonic() < deadline and any(alive(p) for p in started):
        time.sleep(0.1)
    assert not [p for p in started if alive(p)], "a process outlived the command"
    return log.read_text()
