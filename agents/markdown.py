"""Markdown tables: the one writer of the ``| a | b |`` tables that evaluations, benchmarks and
the generated pages print (GitHub's pipe tables, rule ``|---|``)."""

from __future__ import annotations

from collections.abc import Iterable


def pipe_table(header: Iterable[str], rows: Iterable[Iterable[object]]) -> str:
    """The header line, the ``|---|`` rule and one line per row, each cell as ``str`` gives it
    (already formatted: a table holds no units or rounding of its own); no trailing newline."""
    header = list(header)
    lines = ["| " + " | ".join(header) + " |", "|" + "---|" * len(header)]
    lines += ["| " + " | ".join(map(str, row)) + " |" for row in rows]
    return "\n".join(lines)
