"""The benchmarks' tables, written by :func:`agents.markdown.pipe_table`: each script that
records its table in its JSON rebuilds that table from the JSON's rows (the rule line aside:
some committed tables predate the one writer), and the scripts that only print theirs format
made-up runs as pipe tables."""

import json
import re
from pathlib import Path

import pytest
from scripts import load_script

RESULTS = Path(__file__).resolve().parents[1] / "benchmarks" / "results"
RULE = re.compile(r"\|(\s*-+\s*\|)+")
"""A markdown table's rule line, ``|---|`` or ``| --- |``."""

REBUILT = {
    "action_noise": ("action_noise", lambda m, d: m.table(d)),
    "agent_decision": ("agent_decision", lambda m, d: m.table(d["agents"])),
    "boom_flight": ("boom_flight", lambda m, d: m.table(d)),
    "boom_geometry": ("boom_geometry", lambda m, d: m.table(d["setups"], d["mixed_episodes"])),
    "course_suites": ("course_suites", lambda m, d: m.table(d["rows"])),
    "ellipsoid_samples": ("ellipsoid_samples", lambda m, d: m.table(d)),
    "margin_feasibility": ("margin_feasibility", lambda m, d: m.table(d["margins_m"], d["suites"])),
    "paper_nlp": ("paper_nlp", lambda m, d: m.table(d["rows"], d["closed_loop"])),
    "planner_ab": ("planner_ab", lambda m, d: m.table(d)),
    "planner_ab_closed_loop": ("planner_ab", lambda m, d: m.closed_loop_table(d["suites"])),
    "planner_oracle": ("planner_oracle", lambda m, d: m._table(d["rows"])),
    # the terrain of the cell sweep is the script's --terrain, which the JSON does not keep
    "planner_scaling": ("planner_scaling", lambda m, d: m.table(d, "paper-2")),
    "planner_speed": ("planner_speed", lambda m, d: m.table(d["rows"])),
    "suite_fidelity": ("suite_fidelity", lambda m, d: m.table(d["rows"])),
    "whole_course": ("whole_course", lambda m, d: m.table(d["rows"])),
}
"""Per result JSON that records its table: the script, and its table from the JSON."""


def _lines(text: str) -> list[object]:
    """``text``'s lines: a table row as its cells (stripped), a rule line as ``"rule"``."""
    out: list[object] = []
    for line in text.strip().splitlines():
        if RULE.fullmatch(line):
            out.append("rule")
        elif line.startswith("|"):
            out.append([c.strip() for c in line.strip("|").split("|")])
        else:
            out.append(line)
    return out


def _pipe_tables(text: str) -> int:
    """How many tables ``text`` holds, each checked to be pipe_table's: the ``|---|`` rule
    under a header of as many cells, rows of as many."""
    lines = text.splitlines()
    rules = [i for i, line in enumerate(lines) if RULE.fullmatch(line)]
    for i in rules:
        width = len(_lines(lines[i - 1])[0])
        assert lines[i] == "|" + "---|" * width, lines[i]
        rows = []
        for line in lines[i + 1 :]:
            if not line.startswith("|"):
                break
            rows.append(line)
        assert all(len(_lines(r)[0]) == width for r in rows), rows
    return len(rules)


@pytest.mark.parametrize("name", sorted(REBUILT))
def test_a_script_rebuilds_the_table_its_json_records(name):
    script, build = REBUILT[name]
    data = json.loads((RESULTS / f"{name}.json").read_text())
    table = build(load_script(script), data)
    assert _lines(table) == _lines(data["table"])
    assert _pipe_tables(table) == _lines(data["table"]).count("rule") >= 1


def test_every_result_that_records_a_table_is_rebuilt():
    recorded = {p.stem for p in RESULTS.glob("*.json") if "table" in json.loads(p.read_text())}
    own = {"agents_vs_planner", "scale"}  # agents.benchmark's and scale.py's own, pipe tables
    assert recorded - own == set(REBUILT)


def test_planner_memory_table_cuts_the_verdict():
    runs = [{"jumps": 9, "rc": 0, "wall_s": 12.345, "peak_rss_mib": 812.6, "verdict": "x" * 120}]
    table = load_script("planner_memory").table(runs)
    assert table == (
        "| jumps | exit | wall (s) | peak RSS (MiB) | verdict |\n|---|---|---|---|---|\n"
        f"| 9 | 0 | 12.3 | 813 | {'x' * 90} |"
    )


def test_train_throughput_table():
    rows = [
        {"n_envs": 1, "timesteps": 512, "learn_wall_s": 8.0, "jumps_per_s": 64.0, "speedup": 1.0},
        {"n_envs": 2, "timesteps": 512, "learn_wall_s": 5.0, "jumps_per_s": 102.4, "speedup": 1.6},
    ]
    assert load_script("train_throughput").table(rows).splitlines() == [
        "| n_envs | jumps | learn wall (s) | jumps/s | speed-up |",
        "|---|---|---|---|---|",
        "| 1 | 512 | 8.0 | 64.0 | 1.0 |",
        "| 2 | 512 | 5.0 | 102.4 | 1.6 |",
    ]


def test_env_speed_table():
    leg = {"jumps_per_s": 301.4, "ticks_per_s": 90210.0, "us_per_tick": 11.08}
    leg["real_time_factor"] = 90.2
    hop = {"physics_steps_per_s": 40000.0, "real_time_factor": 40.1}
    table = load_script("env_speed").table(leg, {"jumps_per_s": 350.0}, hop, {"median_ms": 4.25})
    assert _pipe_tables(table) == 1
    lines = table.splitlines()
    assert lines[0] == "| metric | value |" and len(lines) == 2 + 9
    assert "| LegJump-v3 jumps/s, stance feedback off (gain 0) | 350 |" in lines
    assert "| RTF ratio LegJump / Hopper (target >= 2) | 2.25 |" in lines
    assert lines[-1] == "| model rebuild for a new terrain, median ms | 4.2 |"


def test_rig_link_tables_of_the_committed_result():
    data = json.loads((RESULTS / "rig_link.json").read_text())
    rig_link = load_script("rig_link")
    text = rig_link.tables(data)
    assert _pipe_tables(text) == 4  # the link, the HMAC tag, the backends, the planner policy
    ping = data["ping_lockstep"]
    row = f"| PING round trip, lockstep emulator | {ping['median_ms']:.3f} ms | "
    assert row + f"{ping['p99_ms']:.3f} ms |" in text.splitlines()
    assert rig_link.hmac_table(data["hmac"]) in text
    setups = [k for k, v in data["policy"].items() if isinstance(v, dict) and "paper-1" in v]
    firsts = [line.split(" | ")[0] for line in text.splitlines()]
    assert setups and all(f"| {k}" in firsts for k in setups)
