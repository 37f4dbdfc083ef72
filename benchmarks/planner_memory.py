"""Planner memory: the peak resident memory of ``legjump plan --jumps N`` on a terrain, per N.

Each count runs as its own process (``python -m agents.cli plan``) and its peak RSS comes from
``wait4``, so one count's allocations do not hide another's. Counts beyond the configured
``jump_limit`` or ``max_sequences`` are refused at once, which the table shows too. Prints a
markdown table and writes ``benchmarks/results/planner_memory.json``.

    python benchmarks/planner_memory.py [--terrain paper-2] [--jumps 1 2 3 4 5 6 9]
"""

from __future__ import annotations

import argparse
import os
import subprocess
import sys
import tempfile
import time
from pathlib import Path

from agents.markdown import pipe_table
from agents.stamp import write_result

OUT = Path(__file__).parent / "results" / "planner_memory.json"


def measure(terrain: str, jumps: int) -> dict:
    """One plan in a child process: exit status, wall time (s), peak RSS (MiB), its verdict."""
    cmd = [sys.executable, "-m", "agents.cli", "plan", "--terrain", terrain, "--jumps", str(jumps)]
    with tempfile.TemporaryFile("w+") as out, tempfile.TemporaryFile("w+") as err:
        t0 = time.perf_counter()
        proc = subprocess.Popen(cmd, stdout=out, stderr=err, text=True)
        try:
            _, status, usage = os.wait4(proc.pid, 0)
        except BaseException:
            proc.kill()
            raise
        proc.returncode = os.waitstatus_to_exitcode(status)
        wall = time.perf_counter() - t0
        out.seek(0)
        err.seek(0)
        lines = out.read().strip().splitlines() or [
            line
            for line in err.read().splitlines()
            if line.startswith(("legjump", "infeasible", "time_limit", "error"))
        ]
    verdict = lines[-1] if lines else ""
    return {
        "jumps": jumps,
        "rc": proc.returncode,
        "wall_s": wall,
        "peak_rss_mib": usage.ru_maxrss / 1024,  # Linux: kB
        "verdict": verdict,
    }


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--terrain", default="paper-2")
    ap.add_argument("--jumps", type=int, nargs="+", default=[1, 2, 3, 4, 5, 6, 9])
    args = ap.parse_args()
    rows = []
    for n in args.jumps:
        rows.append(measure(args.terrain, n))
        print(f"{n} jump(s): exit {rows[-1]['rc']}", flush=True)
    print(table(rows))
    write_result(OUT, {"terrain": args.terrain, "runs": rows}, indent=2)
    print(f"wrote {OUT}")


def table(runs: list[dict]) -> str:
    """The runs (markdown): per jump count, the exit status, wall time (s), peak RSS (MiB) and
    the verdict's first 90 characters."""
    header = ["jumps", "exit", "wall (s)", "peak RSS (MiB)", "verdict"]
    rows = [
        [r["jumps"], r["rc"], f"{r['wall_s']:.1f}", f"{r['peak_rss_mib']:.0f}", r["verdict"][:90]]
        for r in runs
    ]
    return pipe_table(header, rows)


if __name__ == "__main__":
    main()
