"""Checked ``.npz`` cache entries: named arrays saved with the key they were computed for, a
format version and a SHA-256 checksum, so that a reader tells a valid entry from a truncated,
foreign or edited file without unpickling anything. The SDP cache
(:mod:`planners.miqcp.sdp_cache`) and the expert-data cache (:mod:`agents.expert_data`) store
their entries so."""

from __future__ import annotations

import hashlib
import os
import threading
import zipfile
from pathlib import Path

import numpy as np


def checksum(arrays: dict[str, np.ndarray]) -> str:
    """SHA-256 over every array's name, dtype, shape and bytes, in the order given."""
    h = hashlib.sha256()
    for name, value in arrays.items():
        a = np.ascontiguousarray(value)
        h.update(f"{name}:{a.dtype.str}:{a.shape}".encode())
        h.update(a.tobytes())
    return h.hexdigest()


def write_entry(
    path: Path, key: str, version: int, arrays: dict[str, np.ndarray], compress: bool = False
) -> None:
    """Write ``arrays`` with ``key``, ``version`` and their checksum to a temporary file of
    this process and thread, renamed into place: no reader sees half a file."""
    path.parent.mkdir(parents=True, exist_ok=True)
    tmp = path.with_name(f".{path.name}.{os.getpid()}.{threading.get_ident()}.tmp")
    meta = {"key": key, "version": version, "checksum": checksum(arrays)}
    try:
        with open(tmp, "wb") as f:
            (np.savez_compressed if compress else np.savez)(f, **arrays, **meta)
        tmp.replace(path)
    finally:
        tmp.unlink(missing_ok=True)


def read_entry(path: Path, key: str, version: int, names: tuple[str, ...]) -> dict[str, np.ndarray]:
    """The arrays ``names`` of the entry at ``path``, checked against ``key``, ``version`` and
    their checksum.

    Raises:
        ValueError: saying what is wrong with the file (unreadable, a missing array, another
            key or version, a checksum mismatch).
    """
    try:
        with np.load(path, allow_pickle=False) as f:
            arrays = {name: f[name] for name in names}
            stored_key, stored_version = str(f["key"]), int(f["version"])
            stored_sum = str(f["checksum"])
    except (OSError, ValueError, KeyError, EOFError, zipfile.BadZipFile) as exc:
        raise ValueError(f"unreadable ({type(exc).__name__}: {exc})") from exc
    if stored_version != version:
        raise ValueError(f"format version {stored_version}, expected {version}")
    if stored_key != key:
        raise ValueError(f"key {stored_key!r}, expected {key!r}")
    if checksum(arrays) != stored_sum:
        raise ValueError("checksum mismatch")
    return arrays
