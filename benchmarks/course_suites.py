"""The planner policy (replanning) on the course suites (long, wild, the gallery) and the
generator's seven suites: before and after the base clearance, with the policy's check
that the controller lands each planned jump where the plan does, with the stance torques that
take the leg's own inertia into account, with the swing's lift kept within reach, and with
the hop that brakes a touchdown where no plan is found, with the knee clearance, with the
swing-leg retraction, with the rescue planner alone and beside the retraction
(``LegJump-v3``), with the receding horizon's targets in terminal-cost order, with the
controller's touchdown prediction finding the apex landings it had missed, and with a
touchdown off Ω moved onto it as far as the stale plan is off, and with such a
course's first decision receding where its first jump progresses.

Summarises the ``legjump evaluate`` outputs kept under ``benchmarks/results/course_suites/``
(``SUITE--TAG/results.json``), each made by

    legjump evaluate --policy planner --suite SUITE --jobs 2 \
        --out benchmarks/results/course_suites/SUITE--TAG

at the commit the tag names: ``before`` is 70315c1 (no base clearance; receding windows end at
their target's segment; a replan without a plan plays the last plan's next jump), ``after`` is
5550fb6 (the base clearance group for the base box and the tucked foot, windows that hold the
ground within reach past their target, a failed replan goes on receding), ``checked`` is
644ea70 (``PlannerPolicy.lands_as_planned``: a plan whose first jump the controller would put
down elsewhere sends that decision to the receding horizon), ``inertia`` is bf224e1 (the stance
adds the torques the leg's links and rotors take, :mod:`leg_env.leg_dynamics`), ``swing`` is
b30450e (the swing's lift keeps the trailing foot within ``r_max``; measured at 9fe465d on
branch ``swing-only``, the same controller and policy with a take-off tolerance check at 0,
which checks the nominal prediction only), ``recovery`` is 5cd9eaf (where no plan is found, the
hop brakes the touchdown: ``PlannerPolicy.recovery_action``), ``knee`` is 042c774 (the
``knee_clearance`` group: a flight past a step-down corner lets the leg extend only where its
trailing knee cannot reach the corner), ``retraction`` is 9eb6148 (branch ``retract``: 6b12828,
the knee row's planner refactored without a plan changing, with the swing's
``touchdown_retraction`` on, which main kept off then; long and wild only), ``rescue-only``
is 525190b (the planner policy's rescue planner where a touchdown has no plan, the swing
without the retraction as in ``LegJump-v2``; long only), ``rescue`` is 8d1a155
(``LegJump-v3``: the retraction on and the rescue; every suite), ``targets`` is fb8c6ef (the
receding horizon tries its targets in terminal-cost order, each segment's best first within a
cost, and where no cell has a plan a segment's run of cells of one cost as one span; every
suite, measured beside another benchmark on the same two cores, so its decision times are
longer than a quiet machine's and not comparable with the other rows), ``apex`` is 55df9ac
(the controller's touchdown prediction lands a held foot that peaks on a surface between two
of its ticks, or meets it within its apex's tick, at its apex, where it had found no
touchdown and timed the swing for ``max_flight_time``; every suite, on a quiet machine),
``allowance`` is 3c8209b (a touchdown outside Ω is moved onto it before replanning by as much
as the followed plan's next jump is off the measured state, not only ``start_into_workspace``;
and ``wild`` rebuilt by ``python -m agents.suite_check`` with that planner, which dropped four
more draws, so from wild-007 on its terrains are later draws than in the earlier rows; every
suite, on a quiet machine that is not the earlier rows' one: decision times are not comparable
with theirs), ``progress`` is 050c5b7 (the first decision of a course the graph puts beyond
``horizon_jumps`` but within ``max_jumps`` recedes where its first jump lands nearer the goal
by the graph; every suite, on the ``allowance`` row's machine).
Writes
``benchmarks/results/course_suites.json`` with one row per run.

    python benchmarks/course_suites.py
"""

from __future__ import annotations

import json
from pathlib import Path

from agents.markdown import pipe_table
from agents.stamp import write_result

RESULTS = Path(__file__).parent / "results"
RUNS = RESULTS / "course_suites"
OUT = RESULTS / "course_suites.json"
TAGS = {
    "before": "70315c1",
    "after": "5550fb6",
    "checked": "644ea70",
    "inertia": "bf224e1",
    "swing": "b30450e",
    "recovery": "5cd9eaf",
    "knee": "042c774",
    "retraction": "9eb6148",
    "rescue-only": "525190b",
    "rescue": "8d1a155",
    "targets": "fb8c6ef",
    "apex": "55df9ac",
    "allowance": "3c8209b",
    "progress": "050c5b7",
}
"""Each run's tag and the commit it was measured at (the docstring says what each holds)."""


def row(path: Path) -> dict:
    """The headline numbers of one ``results.json``."""
    r = json.loads(path.read_text())
    suite, tag = path.parent.name.split("--")
    land, dec = r["landing_error_m"], r["decision_time_s"]
    return {
        "suite": suite, "tag": tag, "commit": TAGS[tag],
        "episodes": r["episodes"], "successes": r["successes"],
        "success_rate": r["success_rate"], "ci95": r["success_ci95"], "no_plan": r["no_plan"],
        "success_rate_feasible": r["success_rate_feasible"], "failures": r["failures"],
        "landing_error_median_m": land["median"], "landing_error_p95_m": land["p95"],
        "decision_median_s": dec["median"], "decision_p95_s": dec["p95"],
        "decision_max_s": dec["max"],
        "failed": [e["terrain"] for e in r["per_episode"] if not e["success"]],
    }  # fmt: skip


def _failed(names: list[str]) -> str:
    """The failed terrains, or how many where they are more than five (all are in the JSON)."""
    return (", ".join(names) or "–") if len(names) <= 5 else f"{len(names)} terrains"


def table(rows: list[dict]) -> str:
    """The headline table (markdown): one row per suite and run."""
    header = ["suite", "run", "episodes", "success [95 % CI]", "no plan"]
    header += ["landing error median / p95 (m)", "decision median / p95 (s)", "failed"]
    cells = [
        [
            r["suite"],
            f"{r['tag']} ({r['commit']})",
            r["episodes"],
            f"{r['success_rate']:.2f} [{r['ci95'][0]:.2f}, {r['ci95'][1]:.2f}]",
            r["no_plan"],
            f"{r['landing_error_median_m']:.4f} / {r['landing_error_p95_m']:.4f}",
            f"{r['decision_median_s']:.3f} / {r['decision_p95_s']:.3f}",
            _failed(r["failed"]),
        ]
        for r in rows
    ]
    return pipe_table(header, cells)


def main() -> None:
    rows = sorted(
        (row(p) for p in RUNS.glob("*/results.json")),
        key=lambda r: (r["suite"], list(TAGS).index(r["tag"])),
    )
    text = table(rows)
    write_result(OUT, {"rows": rows, "table": text})
    print(text)


if __name__ == "__main__":
    main()
