"""The on-disk cache of the torque SDP's matrices X_d, which checks every entry it reads.

An entry is one ``.npz`` file holding the matrices, the key they were computed for, the cache
format version and a SHA-256 checksum of the matrices. On load the entry must match all three,
and the matrices must have the expected shape, be finite and dominate G Gᵀ at every sample
point of their cell (the SDP's own constraint). A truncated, random or edited file is
recomputed and replaced, with a warning naming it. Writers rename a finished temporary file
into place, so concurrent planners never read half a file. A cache location that cannot be used
(read-only, a file, missing permissions) falls back to a cache in memory, with one warning;
entries on disk are read and checked afresh by every model build.
"""

from __future__ import annotations

import logging
import os
import threading
from collections.abc import Callable
from pathlib import Path

import numpy as np

from leg_env.checked_npz import read_entry, write_entry

log = logging.getLogger(__name__)

FORMAT_VERSION = 4
"""Bumped whenever the cell or SDP construction or the file layout changes (4: the checksum of
:mod:`leg_env.checked_npz`)."""

LMI_TOLERANCE = 1e-9
"""Largest eigenvalue of G Gᵀ − X_d accepted on load: the solver's X_d is lifted to meet the
constraint exactly, so anything above this is a corrupted entry."""

_memory: dict[tuple[str, str], np.ndarray] = {}
"""Entries of unusable cache locations, by (location, key)."""
_lock = threading.Lock()
_warned: set[str] = set()


def cache_dir() -> Path:
    """``$LEGJUMP_CACHE`` (an empty value counts as unset) or ``~/.cache/legjump``."""
    return Path(os.environ.get("LEGJUMP_CACHE") or Path.home() / ".cache" / "legjump")


def _problem(x: np.ndarray, shape: tuple[int, ...], gram: list[np.ndarray]) -> str | None:
    """Why matrices ``x`` are not a valid entry, or None."""
    if x.shape != shape:
        return f"shape {x.shape}, expected {shape}"
    if not np.all(np.isfinite(x)):
        return "non-finite values"
    for d, grams in enumerate(gram):
        worst = float(np.linalg.eigvalsh(grams - x[d]).max())
        if worst > LMI_TOLERANCE:
            return f"cell {d} does not bound the torque at its sample points (by {worst:.3g})"
    return None


def _read(path: Path, key: str, shape: tuple[int, ...], gram: list[np.ndarray]) -> np.ndarray:
    """The entry's matrices; raises ValueError saying what is wrong with it."""
    x = read_entry(path, key, FORMAT_VERSION, ("x",))["x"]
    problem = _problem(x, shape, gram)
    if problem:
        raise ValueError(problem)
    return x


def _warn_once(message: str) -> None:
    if message not in _warned:
        _warned.add(message)
        log.warning(message)


def cached_matrices(
    key: str,
    shape: tuple[int, ...],
    gram: list[np.ndarray],
    compute: Callable[[], np.ndarray],
) -> np.ndarray:
    """The matrices of entry ``key``: from a valid file, or ``compute()``d and stored.

    Args:
        key: what the matrices depend on (a hash of robot, slope and resolution).
        shape: the matrices' shape, (N_d, 2, 2).
        gram: per cell, the stacked G Gᵀ of its sample points, shape (n, 2, 2): each
            entry must dominate them.
        compute: solves the SDP when no valid entry exists.
    """
    directory = cache_dir()
    with _lock:
        if (str(directory), key) in _memory:
            return _memory[str(directory), key]
    path = directory / f"torque-{key}.npz"
    x = None
    if path.is_file():
        try:
            x = _read(path, key, shape, gram)
        except ValueError as exc:
            log.warning("SDP cache entry %s is invalid (%s): recomputing it", path, exc)
    if x is None:
        x = compute()
        try:
            write_entry(path, key, FORMAT_VERSION, {"x": x})
        except OSError as exc:
            _warn_once(f"SDP cache {directory} is not usable ({exc}): caching in memory only")
            with _lock:
                _memory[str(directory), key] = x
    return x
