"""Learned agents against the MIQCP planner on the five evaluation suites.

Every committed agent (``models/*/``) plus ``random``, ``planner:open_loop`` and ``planner``
on each suite: success rate with its 95 % interval, success on the feasible terrains (those
where the planner found a plan), median landing error (planned vs actual foothold: the
planner's only), jumps used, worst torque ratio, decision time (median and p95 of every
``predict`` call, one process), and for the learned agents their training budget.

Writes ``benchmarks/results/agents_vs_planner.{json,md,png}``; each (policy, suite) summary is
also kept under ``benchmarks/results/agents_vs_planner/`` and, with ``--reuse``, read from
there instead of evaluated again (the planner's take minutes per suite). ``--rerun P,Q``
evaluates only those policies again and reads every other row from its kept summary, e.g.
after retraining ``models/bc`` and ``models/dagger``.

    python benchmarks/agents_vs_planner.py [--jobs 2] [--episodes N] [--planner-episodes N]
        [--policies random,planner,models/dagger,...] [--suites easy,mixed,...]
        [--reuse | --rerun models/bc,models/dagger]

Targets: DAgger >= 95 % of the planner's success on mixed and on a suite it was not
trained on, deciding in < 1 ms (median); dagger_ppo above open-loop planning; the best pure RL
agent >= 80 % on mixed.
"""

from __future__ import annotations

import argparse
import json
import sys
from pathlib import Path
from typing import Any

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt
import numpy as np
import yaml

from agents.cli import run_script
from agents.evaluate import evaluate
from agents.stamp import stamped, write_result
from agents.suites import bundled_suites, load_suite

ROOT = Path(__file__).resolve().parent.parent
OUT = ROOT / "benchmarks" / "results"
MODELS = ("bc", "dagger", "dagger_ppo", "ppo", "sac", "td3")
BASELINES = ("random", "planner:open_loop", "planner")


def default_policies() -> list[str]:
    agents = [f"models/{m}" for m in MODELS if (ROOT / "models" / m / "config.yaml").is_file()]
    return [*BASELINES, *agents]


def budget(spec: str) -> dict[str, Any] | None:
    """The training budget recorded in an agent directory's ``config.yaml`` (None otherwise)."""
    path = ROOT / spec / "config.yaml"
    if not path.is_file():
        return None
    cfg = yaml.safe_load(path.read_text())
    b = dict(cfg.get("budget") or {})
    if cfg.get("init"):
        b["init"] = cfg["init"]
    if cfg.get("method"):
        b["method"] = cfg["method"]
    return b


def budget_text(b: dict[str, Any] | None) -> str:
    if not b:
        return "–"
    wall = f"{b.get('wall_time_s', 0) / 60:.0f} min"
    if "expert_episodes" in b:
        return f"{b['expert_episodes']} expert episodes ({b['labelled_states']} states), {wall}"
    text = f"{b['timesteps']} jumps, {wall}"
    return text + (f" (from {b['init']})" if b.get("init") else "")


def slim(summary: dict[str, Any]) -> dict[str, Any]:
    """The summary without per-episode records, but with each episode's success (to compare
    policies on the same first terrains when the planner ran on fewer)."""
    out = {k: v for k, v in summary.items() if k != "per_episode"}
    out["episode_success"] = [e["success"] for e in summary["per_episode"]]
    return out


def same_terrains(summaries: list[dict[str, Any]]) -> str:
    """Success of every policy on the terrains the planner ran on, per suite (the first N)."""
    suites = list(dict.fromkeys(s["suite"] for s in summaries))
    policies = list(dict.fromkeys(s["policy"] for s in summaries))
    by = {(s["policy"], s["suite"]): s["episode_success"] for s in summaries}
    n = {u: min(len(by[(p, u)]) for p in policies if (p, u) in by) for u in suites}
    lines = [
        "| policy | " + " | ".join(f"{u} (first {n[u]})" for u in suites) + " |",
        "|---|" + "---|" * len(suites),
    ]
    for p in policies:
        cells = [f"{np.mean(by[(p, u)][: n[u]]):.2f}" if (p, u) in by else "–" for u in suites]
        lines.append(f"| {p} | " + " | ".join(cells) + " |")
    return "\n".join(lines)


def run(
    spec: str, suite_name: str, episodes: int | None, jobs: int, reuse: bool, required: bool
) -> dict:
    """The summary of ``spec`` on the suite: the kept one if ``reuse`` and there is one, else
    evaluated (and kept). ``required``: a missing kept summary is an error (``--rerun``'s
    other rows must not start an unplanned evaluation)."""
    cache = (
        OUT / "agents_vs_planner" / f"{suite_name}-{spec.replace(':', '-').replace('/', '_')}.json"
    )
    if reuse and cache.is_file():
        return json.loads(cache.read_text())
    if required:
        raise FileNotFoundError(f"{spec} on {suite_name}: no kept summary {cache} to reuse")
    suite = load_suite(suite_name)
    n = None if episodes is None else min(episodes, suite.n_terrains)
    summary = slim(evaluate(spec, suite, n, jobs))
    summary["budget"] = budget(spec)
    summary = stamped(summary)  # a kept row, merged into later runs' tables
    cache.parent.mkdir(parents=True, exist_ok=True)
    cache.write_text(json.dumps(summary, indent=1))
    return summary


def fmt(v: float | None, spec: str) -> str:
    return "–" if v is None else format(v, spec)


def table(summaries: list[dict[str, Any]]) -> str:
    lines = [
        "| policy | suite | episodes | success [95 % CI] | success (feasible) | landing error "
        "median (m) | jumps (median) | torque ratio max | decision median / p95 (ms) | "
        "training budget |",
        "|---|---|---|---|---|---|---|---|---|---|",
    ]
    for s in summaries:
        lo, hi = s["success_ci95"]
        dt = s["decision_time_s"]
        ms = (
            fmt(dt["median"] and dt["median"] * 1e3, ".2f"),
            fmt(dt["p95"] and dt["p95"] * 1e3, ".2f"),
        )
        lines.append(
            f"| {s['policy']} | {s['suite']} | {s['episodes']} | {s['success_rate']:.2f} "
            f"[{lo:.2f}, {hi:.2f}] | {fmt(s['success_rate_feasible'], '.2f')} | "
            f"{fmt(s['landing_error_m']['median'], '.3f')} | "
            f"{fmt(s['jumps_used']['median'], '.0f')} | "
            f"{fmt(s['max_torque_ratio']['max'], '.2f')} | {ms[0]} / {ms[1]} | "
            f"{budget_text(s.get('budget'))} |"
        )
    return "\n".join(lines)


def plot(summaries: list[dict[str, Any]], policies: list[str], suites: list[str], path: Path):
    """Success per suite per policy (bars with 95 % CI); success on mixed (or the first suite)
    against median decision time."""
    by = {(s["policy"], s["suite"]): s for s in summaries}
    fig, (a1, a2) = plt.subplots(1, 2, figsize=(15, 5), gridspec_kw={"width_ratios": [2, 1]})
    width = 0.8 / len(policies)
    for k, p in enumerate(policies):
        xs = [i + (k - (len(policies) - 1) / 2) * width for i in range(len(suites))]
        rates = [by[(p, s)]["success_rate"] if (p, s) in by else np.nan for s in suites]
        err = np.array(
            [
                [r - by[(p, s)]["success_ci95"][0], by[(p, s)]["success_ci95"][1] - r]
                if (p, s) in by
                else [0, 0]
                for r, s in zip(rates, suites)
            ]
        ).T
        a1.bar(xs, rates, width, yerr=err, capsize=2, label=p)
    a1.set_xticks(range(len(suites)), suites)
    a1.set_ylim(0, 1.05)
    a1.set_ylabel("success rate (95 % CI)")
    a1.legend(fontsize=8, ncol=3, loc="lower left")
    a1.set_title("success per suite")
    ref = "mixed" if "mixed" in suites else suites[0]
    for p in policies:
        s = by.get((p, ref))
        if s and s["decision_time_s"]["median"]:
            a2.scatter(s["decision_time_s"]["median"] * 1e3, s["success_rate"], s=50)
            a2.annotate(
                p,
                (s["decision_time_s"]["median"] * 1e3, s["success_rate"]),
                fontsize=8,
                xytext=(4, 4),
                textcoords="offset points",
            )
    a2.set_xscale("log")
    a2.set_xlabel("median decision time (ms, log)")
    a2.set_ylabel(f"success rate on {ref}")
    a2.set_ylim(-0.05, 1.05)
    a2.grid(alpha=0.3)
    a2.set_title("success against decision time")
    fig.tight_layout()
    fig.savefig(path, dpi=90)
    plt.close(fig)


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--policies", default=",".join(default_policies()))
    parser.add_argument("--suites", default=",".join(bundled_suites()))
    parser.add_argument("--episodes", type=int, default=None, help="first N terrains per suite")
    parser.add_argument(
        "--planner-episodes",
        type=int,
        default=None,
        help="first N terrains per suite for the planner policies",
    )
    parser.add_argument("--jobs", type=int, default=2)
    parser.add_argument("--reuse", action="store_true", help="reuse kept summaries")
    parser.add_argument(
        "--rerun",
        default=None,
        help="evaluate only these policies (comma-separated) again; the other rows from their "
        "kept summaries",
    )
    args = parser.parse_args()
    policies, suites = args.policies.split(","), args.suites.split(",")
    rerun = set() if args.rerun is None else set(args.rerun.split(","))
    if args.reuse and rerun:
        parser.error("--reuse and --rerun: give one (--rerun reuses every row it does not name)")
    if rerun - set(policies):
        parser.error(f"--rerun: {sorted(rerun - set(policies))} are not in --policies")
    summaries = []
    for spec in policies:
        n = args.planner_episodes if spec.startswith("planner") else args.episodes
        # agents decide in one process: decision times are comparable without pool overhead
        jobs = args.jobs if spec.startswith("planner") else 1
        kept_only = bool(rerun) and spec not in rerun
        for suite in suites:
            summaries.append(
                run(spec, suite, n or args.episodes, jobs, args.reuse or kept_only, kept_only)
            )
    md = table(summaries) + "\n\nSuccess on the same terrains:\n\n" + same_terrains(summaries)
    print(md)
    (OUT / "agents_vs_planner.md").write_text(md + "\n")
    write_result(OUT / "agents_vs_planner.json", {"summaries": summaries})
    plot(summaries, policies, suites, OUT / "agents_vs_planner.png")
    print(f"-> {OUT / 'agents_vs_planner.md'}, .json, .png")


if __name__ == "__main__":
    sys.exit(run_script("agents_vs_planner.py", main))
