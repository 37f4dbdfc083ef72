"""Every file the README, docs/ and the code's docstrings point at exists: markdown links and
repository paths written in backticks or prose (``docs/planner.md``, ``tests/test_env.py``,
``configs/robot/leg.yaml``)."""

import re
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]
TOP = ("agents", "benchmarks", "configs", "docs", "leg_env", "models", "planners", "tests")
ALTERNATIVES = "|".join(TOP)
PATH = re.compile(rf"(?<![\w/.-])((?:{ALTERNATIVES})/[\w./-]*\w(?:\.\w+))")
"""A repository path with a file ending."""
LINK = re.compile(r"\]\(([^)#\s]+)(?:#[^)]*)?\)")
PLACEHOLDER = re.compile(r"[*<>{}]|NAME|ALGO|\.\.\.")
WRITTEN = ("benchmarks/results/", "runs/", "demo/", "rig-logs/")
"""Prefixes of paths that commands write (they need not exist in a clone)."""


def _sources() -> list[Path]:
    docs = [ROOT / "README.md", *sorted((ROOT / "docs").glob("*.md"))]
    code = [
        p
        for top in ("agents", "leg_env", "planners", "benchmarks")
        for p in (ROOT / top).rglob("*.py")
    ]
    return docs + sorted(code) + sorted((ROOT / "configs").rglob("*.yaml"))


def _missing(source: Path) -> list[str]:
    text = source.read_text()
    bad = []
    for m in LINK.finditer(text) if source.suffix == ".md" else ():
        target = m.group(1)
        if "://" in target or target.startswith("mailto:"):
            continue
        if not (source.parent / target).exists():
            bad.append(f"link {target}")
    for m in PATH.finditer(text):
        path = m.group(1).rstrip(".")
        if PLACEHOLDER.search(path) or path.startswith(WRITTEN):
            continue
        if not (ROOT / path).exists():
            bad.append(path)
    return bad


@pytest.mark.parametrize("source", _sources(), ids=lambda p: str(p.relative_to(ROOT)))
def test_every_referenced_file_exists(source):
    assert not _missing(source), f"{source.relative_to(ROOT)} points at missing files"


def test_the_checker_finds_a_missing_file(tmp_path):
    page = tmp_path / "page.md"
    page.write_text("See [the guide](nowhere.md) and `docs/no-such-page.md`, not docs/planner.md.")
    assert _missing(page) == ["link nowhere.md", "docs/no-such-page.md"]
