"""The search against the oracle: on the program of the samples (the planner with
``refine=False``), the foothold-sequence search and the one-MILP oracle
(:mod:`planners.miqcp.oracle`) must reach the same optimum within the MIP gap, or both say
infeasible, on every terrain, config and jump count.

Beside them, the default planner (with the dense refinement) on each case: its plan must pass
``check_plan`` and its optimum cannot be below the samples'; the table shows how much the
refinement raised it (the refinement gap).

Terrains: the bundled ones and ``--terrains`` generated ones (:func:`terrain_sample`: every
difficulty with every feature set), each with the ``miqcp`` and ``paper-only`` configs and 1
to ``--max-jumps`` jumps. Per case the JSON has both statuses, objectives and times; the table
gives the agreement and the time of each side per config and jump count. Disagreements are
listed by name and are bugs. Rows are written as they finish (``--out``), so an interrupted
run keeps what it did.

    python benchmarks/planner_oracle.py [--terrains 300] [--max-jumps 3] [--seed 0]
"""

from __future__ import annotations

import argparse
import dataclasses
import platform
import statistics
import sys
from pathlib import Path

from agents.cli import run_script
from agents.markdown import pipe_table
from agents.stamp import write_result
from leg_env.env_config import load_env_config
from leg_env.robot import load_robot
from leg_env.terrain import bundled_terrains, load_terrain
from planners import load_planner_config
from planners.miqcp.oracle import compare, terrain_sample

OUT = Path(__file__).parent / "results" / "planner_oracle.json"
CONFIGS = ("miqcp", "paper-only")


def refinement_gap(row: dict) -> float | None:
    """How much the dense refinement raised the optimum over the samples' (a share), where
    both have one."""
    if row["refined_objective"] is None or row["oracle_objective"] is None:
        return None
    return row["refined_objective"] / row["oracle_objective"] - 1.0


def refined_consistent(row: dict) -> bool:
    """The refined plan passes check_plan and its optimum is not below the samples' (its
    program only adds rows to theirs), equal where its search added no refinement row, and
    there is none where the samples have none."""
    if row["refined_objective"] is None:
        return True  # the refinement may leave no plan (tightened torque, Ω)
    gap = refinement_gap(row)
    if not row["refined_check_ok"] or gap is None or gap < -2e-4:
        return False
    return row["refined_program"] == "refined" or gap < 2e-4  # no rows added: the same optimum


def _table(rows: list[dict]) -> str:
    """The headline table (markdown): per config and jump count, the cases where the search
    and the oracle agree, their times (s), and the refined plans against the samples'."""
    header = ["config", "jumps", "cases", "agree", "both infeasible", "search median (s)"]
    header += ["oracle median (s)", "oracle / search (total)", "refined: plans, consistent"]
    header += ["refinement gap median, max"]
    cells = []
    for config, n in sorted({(r["config"], r["n_jumps"]) for r in rows}):
        sel = [r for r in rows if r["config"] == config and r["n_jumps"] == n]
        s = [r["search_time_s"] for r in sel]
        o = [r["oracle_time_s"] for r in sel]
        infeasible = sum(r["search_status"] == r["oracle_status"] == "infeasible" for r in sel)
        plans = sum(r["refined_objective"] is not None for r in sel)
        gaps = [g for r in sel if (g := refinement_gap(r)) is not None]
        cells.append(
            [
                config,
                n,
                len(sel),
                sum(r["agree"] for r in sel),
                infeasible,
                f"{statistics.median(s):.3f}",
                f"{statistics.median(o):.3f}",
                f"{sum(o) / max(sum(s), 1e-9):.2f}",
                f"{plans}, {sum(refined_consistent(r) for r in sel)}",
                f"{statistics.median(gaps):.2%}, {max(gaps):.2%}" if gaps else "–",
            ]
        )
    return pipe_table(header, cells)


def main() -> int:
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--terrains", type=int, default=300, help="generated terrains (default 300)")
    p.add_argument("--max-jumps", type=int, default=3, help="jump counts 1..N (default 3)")
    p.add_argument("--seed", type=int, default=0, help="terrain sample seed (default 0)")
    p.add_argument("--out", type=Path, default=OUT, help=f"JSON (default {OUT})")
    args = p.parse_args()
    if args.terrains < 0 or args.max_jumps < 1 or args.seed < 0:
        raise SystemExit(
            f"planner_oracle: error: --terrains {args.terrains}, --max-jumps {args.max_jumps},"
            f" --seed {args.seed}: need terrains >= 0, max-jumps >= 1, seed >= 0"
        )
    robot = load_robot("leg")
    stand = load_env_config().stand_height
    terrains = [load_terrain(n) for n in bundled_terrains()] + terrain_sample(
        args.terrains, args.seed
    )
    configs = {name: load_planner_config(name) for name in CONFIGS}
    rows: list[dict] = []
    total = len(terrains) * len(configs) * args.max_jumps

    def write() -> None:
        payload = {
            "machine": platform.processor() or platform.machine(),
            "terrains": len(terrains),
            "generated": args.terrains,
            "seed": args.seed,
            "max_jumps": args.max_jumps,
            "done": len(rows),
            "cases": total,
            "disagreements": [r for r in rows if not (r["agree"] and refined_consistent(r))],
            "rows": rows,
            "table": _table(rows) if rows else "",
        }
        write_result(args.out, payload)

    for terrain in terrains:
        for name, cfg in configs.items():
            for n in range(1, args.max_jumps + 1):
                row = dataclasses.asdict(compare(robot, terrain, cfg, n, stand, name))
                rows.append(row)
                mark = "ok" if row["agree"] else f"DISAGREE: {row['why']}"
                if not refined_consistent(row):
                    mark += " REFINED INCONSISTENT"
                print(
                    f"[{len(rows)}/{total}] {terrain.name} {name} {n}: {row['search_status']} "
                    f"{row['search_time_s']:.2f} s / {row['oracle_status']} "
                    f"{row['oracle_time_s']:.2f} s {mark}",
                    file=sys.stderr,
                    flush=True,
                )
                if len(rows) % 10 == 0:
                    write()
    write()
    print(_table(rows))
    bad = [r for r in rows if not (r["agree"] and refined_consistent(r))]
    print(f"{len(rows) - len(bad)} of {len(rows)} agree; wrote {args.out}")
    return 1 if bad else 0


if __name__ == "__main__":
    sys.exit(run_script("planner_oracle.py", main))
