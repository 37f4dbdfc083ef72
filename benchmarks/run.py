"""Run the benchmarks: ``python benchmarks/run.py`` lists them, ``NAME [ARGS...]`` runs one
(with its own arguments), ``--all`` runs every one in turn with its defaults.

A benchmark is a script ``benchmarks/NAME.py`` that writes its stamped JSON under
``benchmarks/results/`` (:func:`agents.stamp.write_result`); the generators of the pages
(``GENERATORS``) are not benchmarks. After ``--all`` the results README is regenerated.
An unknown name fails with one line.
"""

from __future__ import annotations

import ast
import subprocess
import sys
from pathlib import Path

HERE = Path(__file__).resolve().parent
GENERATORS = ("paper_page", "results_readme", "run")
"""Scripts here that write pages from the results, or run the others: not benchmarks."""


def benchmarks() -> dict[str, str]:
    """Each benchmark's name and the first line of its docstring, sorted by name."""
    out = {}
    for path in sorted(HERE.glob("*.py")):
        if path.stem not in GENERATORS:
            doc = ast.get_docstring(ast.parse(path.read_text())) or ""
            out[path.stem] = doc.split("\n\n")[0].replace("\n", " ")
    return out


def _run(name: str, args: list[str]) -> int:
    print(f"== {name}", flush=True)
    return subprocess.run([sys.executable, str(HERE / f"{name}.py"), *args]).returncode


def main(argv: list[str] | None = None) -> int:
    argv = sys.argv[1:] if argv is None else argv
    known = benchmarks()
    if not argv or argv[0] in ("-h", "--help", "--list"):
        width = max(map(len, known))
        print("\n".join(f"{name.ljust(width)}  {doc}" for name, doc in known.items()))
        return 0
    if argv[0] == "--all":
        failed = [name for name in known if _run(name, argv[1:])]
        if not failed:
            _run("results_readme", [])
        print(f"{len(known) - len(failed)} of {len(known)} ran; failed: {failed or 'none'}")
        return 1 if failed else 0
    if argv[0] not in known:
        print(
            f"run.py: error: unknown benchmark {argv[0]!r}; use one of {list(known)}",
            file=sys.stderr,
        )
        return 2
    return _run(argv[0], argv[1:])


if __name__ == "__main__":
    sys.exit(main())
