"""Output locations of the commands, checked before any work starts, so that a run is never
lost to an output path that cannot be written at its end."""

from __future__ import annotations

import contextlib
import os
import sys
import tempfile
from collections.abc import Iterator
from pathlib import Path

from agents.cli import CommandError


def output_dir(path: str | os.PathLike, flag: str) -> Path:
    """``path`` as a folder the command can write into, created if missing.

    Raises:
        CommandError: naming ``flag`` and the path when it is a file or cannot be written.
    """
    path = Path(path)
    if path.exists() and not path.is_dir():
        raise CommandError(f"{flag} {str(path)!r}: is a file, not a folder")
    try:
        path.mkdir(parents=True, exist_ok=True)
        with tempfile.TemporaryFile(dir=path):
            pass
    except OSError as exc:
        raise CommandError(f"{flag} {str(path)!r}: cannot write there ({exc.strerror})") from exc
    return path


def png_path(path: str | os.PathLike, flag: str = "--png") -> Path:
    """``path`` with ``.png`` added where it has no extension (as matplotlib saves it), in a
    folder the command can write into.

    Raises:
        CommandError: naming ``flag`` and the path when it has another extension, is a folder
            or cannot be written.
    """
    path = Path(path)
    if not path.suffix:
        path = path.with_name(path.name + ".png")
    if path.suffix.lower() != ".png":
        raise CommandError(f"{flag} {str(path)!r}: expected a .png file, found {path.suffix!r}")
    if path.is_dir():
        raise CommandError(f"{flag} {str(path)!r}: is a folder, not a file")
    output_dir(path.parent, flag)
    return path


@contextlib.contextmanager
def removed_if_failed(path: str | os.PathLike) -> Iterator[None]:
    """The folders of ``path`` that do not exist yet and that the block creates are removed
    again if the block fails while they are still empty: a failed run leaves no trace."""
    path = Path(path)
    missing = [p for p in (path, *path.parents) if not p.exists()]  # deepest first
    try:
        yield
    except BaseException:
        for folder in missing:
            try:
                folder.rmdir()
            except OSError:  # not empty (partial results), or never created
                break
        raise


def write_generated(path: Path, text: str, command: str, check: bool) -> int:
    """Write a generated page (``text``) to ``path``, or with ``check`` say whether the file
    there is stale: 0 when written or current, 1 (and a line naming ``command``, the one that
    writes it) when stale."""
    if check:
        if not path.is_file() or path.read_text() != text:
            print(f"{path} is stale: run {command}", file=sys.stderr)
            return 1
        return 0
    path.write_text(text)
    print(f"-> {path}")
    return 0
