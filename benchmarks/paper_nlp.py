"""The paper's Fig. 9: its canonical NLP (IPOPT through CasADi, :mod:`planners.nlp`) from three
initializations against the MIQCP, on paper-1, paper-2 and the gallery, and both as closed-loop
policies.

Per terrain the MIQCP (the NLP config's ``miqcp_config`` with its ``miqcp_overrides``: the
paper's groups, N_t = 6, N_r = 3, N_θ = 4) plans with fewest jumps from rest; the NLP from
``zeros``, ``heuristic`` and ``miqcp`` plans the same number of jumps. Times are medians of
``--repeats`` fresh planners (the NLP's: build plus IPOPT; the warm start's MIQCP time is
reported beside). The objective is the GRF impulse (N s) of the plan's coefficients for both;
the gap is (NLP − MIQCP) / MIQCP, negative where the NLP's local optimum is below the MIQCP's
(whose program is more conservative: cells and torque ellipses, a flight-time grid).

The gallery's other terrains get table rows from ``--gallery-repeats`` planners (default one:
the long courses' fewest-jumps searches take minutes); the figures show the paper's two.

Closed loop: ``legjump evaluate``'s episodes of the MIQCP policy (``planner``) and the NLP
policy (``nlp:heuristic``) on every terrain of ``mixed`` and ``stones``, or the first
``--episodes`` (the JSON says how many of how many).

Writes ``benchmarks/results/paper_nlp.json``, ``paper_nlp.png`` (solve times, Fig. 9(a)) and
``paper_nlp_plans.png`` (the plans over the terrain, the smooth ground and the edge penalty,
Fig. 9(b)).

    python benchmarks/paper_nlp.py [--repeats 3] [--episodes 10]
"""

from __future__ import annotations

import argparse
import platform
import statistics
import sys
from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt
import numpy as np

from agents.cli import run_script
from agents.evaluate import iter_episodes, summarise
from agents.markdown import pipe_table
from agents.stamp import write_result
from agents.suites import load_suite
from leg_env.env_config import load_env_config
from leg_env.robot import load_robot
from leg_env.terrain import Terrain, load_terrain
from planners import MiqcpPlanner
from planners.nlp import INITS, NlpPlanner, load_nlp_config
from planners.nlp.terrain import SmoothTerrain
from planners.plan import flight_arc, stance_profile

OUT = Path(__file__).parent / "results" / "paper_nlp.json"
TERRAINS = ("paper-1", "paper-2")
"""The paper's terrains: the figures' and the median-of-repeats rows."""
GALLERY = "gallery"
"""The suite whose other terrains get rows in the table."""
SUITES = ("mixed", "stones")
POLICIES = ("planner", "nlp:heuristic")
STAND_HEIGHT = load_env_config().stand_height


def _row(terrain: str, method: str, plans, miqcp_obj: float | None) -> dict:
    """One table row of the median over ``plans`` (repeats of one method)."""
    p = plans[0]
    row = {
        "terrain": terrain,
        "method": method,
        "time_s": statistics.median(q.solve_time_s + q.build_time_s for q in plans),
        "status": p.status,
        "nlp_status": p.stats.nlp_status,
        "ipopt_status": p.stats.ipopt_status,
        "iterations": p.stats.iterations,
        "jumps": len(p.jumps),
        "segments": [j.segment for j in p.jumps] + ([p.final["segment"]] if p.final else []),
        "objective": p.objective,
        "message": p.message,
    }
    if p.stats.init_time_s is not None:
        row["init_time_s"] = statistics.median(q.stats.init_time_s for q in plans)
    if p.objective is not None and miqcp_obj is not None:
        row["gap"] = (p.objective - miqcp_obj) / miqcp_obj
    return row


def compare(terrain: Terrain, repeats: int) -> tuple[list[dict], dict]:
    """The MIQCP's row and each init's on one terrain, and the plans (for the figure)."""
    robot, cfg, terrain_name = load_robot(), load_nlp_config(), terrain.name
    runs = [
        MiqcpPlanner(robot, terrain, cfg.miqcp(), stand_height=STAND_HEIGHT).plan()
        for _ in range(repeats)
    ]
    miqcp = runs[0]
    rows = [_row(terrain_name, "MIQCP", runs, None)]
    plans = {"MIQCP": miqcp}
    n = len(miqcp.jumps) if miqcp.feasible else 2
    for init in INITS:
        runs = [
            NlpPlanner(robot, terrain, init, cfg, stand_height=STAND_HEIGHT).plan(n_jumps=n)
            for _ in range(repeats)
        ]
        rows.append(_row(terrain_name, f"NLP {init}", runs, miqcp.objective))
        plans[f"NLP {init}"] = runs[0]
        print(f"{terrain_name} NLP {init}: {rows[-1]['nlp_status']}", flush=True)
    return rows, plans


def closed_loop(episodes: int | None) -> list[dict]:
    """Success of each policy on the first ``episodes`` terrains of each suite (None: all)."""
    out = []
    for suite_name in SUITES:
        suite = load_suite(suite_name)
        n = suite.n_terrains if episodes is None else min(episodes, suite.n_terrains)
        for spec in POLICIES:
            results = list(iter_episodes(spec, suite, n, 1, 0, progress=False))
            s = summarise(spec, suite.name, results)
            out.append({"policy": spec, "suite": suite.name, "episodes": n,
                        "suite_terrains": suite.n_terrains, "success_rate": s["success_rate"],
                        "no_plan": s.get("no_plan"), "failures": s["failures"]})  # fmt: skip
            print(f"{spec} on {suite.name}: {s['success_rate']:.2f} of {n}", flush=True)
    return out


def _fmt(v, spec: str) -> str:
    return "–" if v is None else format(v, spec)


def table(rows: list[dict], loop: list[dict]) -> str:
    """The headline tables (markdown): each method per terrain, and each policy per suite."""
    header = ["terrain", "method", "time s", "status", "NLP status", "IPOPT", "objective N s"]
    methods = [
        [
            r["terrain"],
            r["method"],
            f"{r['time_s']:.3f}",
            r["status"],
            r["nlp_status"] or "–",
            r["ipopt_status"] or "–",
            _fmt(r["objective"], ".4f"),
            "–" if "gap" not in r else f"{100 * r['gap']:+.2f} %",
        ]
        for r in rows
    ]
    policies = [
        [
            c["policy"],
            c["suite"],
            f"{c['episodes']} of {c['suite_terrains']}",
            f"{c['success_rate']:.2f}",
        ]
        for c in loop
    ]
    return (
        pipe_table([*header, "gap"], methods)
        + "\n\n"
        + pipe_table(["policy", "suite", "episodes", "success"], policies)
    )


def bar_chart(rows: list[dict], path: Path) -> None:
    """Fig. 9(a): time per method and terrain, each bar labelled with its outcome."""
    methods = list(dict.fromkeys(r["method"] for r in rows))
    fig, ax = plt.subplots(figsize=(8, 4))
    width = 0.8 / len(TERRAINS)
    for k, terrain in enumerate(TERRAINS):
        by = {r["method"]: r for r in rows if r["terrain"] == terrain}
        xs = np.arange(len(methods)) + (k - (len(TERRAINS) - 1) / 2) * width
        ts = [by[m]["time_s"] for m in methods]
        ax.bar(xs, ts, width, label=terrain)
        for x, m, t in zip(xs, methods, ts, strict=True):
            r = by[m]
            label = r["nlp_status"] or r["status"]
            if r.get("gap") is not None:
                label += f"\n{100 * r['gap']:+.1f} %"
            ax.text(x, t, label, ha="center", va="bottom", fontsize=6)
    ax.set_xticks(np.arange(len(methods)), methods)
    ax.set_ylabel("solve time, build included (s)")
    ax.set_title("NLP (IPOPT) from three initializations against the MIQCP (HiGHS)")
    ax.legend(fontsize=8)
    ax.margins(y=0.25)
    fig.tight_layout()
    fig.savefig(path, dpi=100)
    plt.close(fig)


def plans_figure(all_plans: dict, path: Path) -> None:
    """Fig. 9(b): each terrain, its smooth ground, the edge penalty, the MIQCP's and the
    NLP's CoM paths and footholds."""
    robot, cfg = load_robot(), load_nlp_config()
    fig, axes = plt.subplots(len(TERRAINS), 1, figsize=(9, 4 * len(TERRAINS)))
    for ax, name in zip(np.atleast_1d(axes), TERRAINS, strict=True):
        terrain = load_terrain(name)
        ground = SmoothTerrain(terrain, cfg)
        xs = np.linspace(*terrain.x_range, 1500)
        h, _, e = ground.at(xs)
        for s in terrain.segments:
            ax.plot([s.x0, s.x1], [s.z0, s.z1], "k-", lw=2)
        ax.plot(xs, h, "0.5", lw=1, ls=":", label="smooth ground (NLP)")
        ax.plot(xs, terrain.z_range[0] - 0.25 + 0.1 * e, color="darkgreen", ls="--", lw=1,
                label="edge penalty (NLP, 0 to 1 scaled)")  # fmt: skip
        colours = ("C0", "C1", "C3", "C4")  # C2 is near the penalty's green
        for colour, (label, plan) in zip(colours, all_plans[name].items(), strict=True):
            if not plan.jumps:
                continue
            path_pts = []
            for j in plan.jumps:
                p = stance_profile(robot, j, np.linspace(0, j.stance_time, 40))[0]
                path_pts += [p, flight_arc(j, np.linspace(0, j.flight_time, 40))]
            pts = np.concatenate(path_pts)
            ok = "" if plan.feasible else f" ({plan.stats.nlp_status or plan.status})"
            ax.plot(pts[:, 0], pts[:, 1], "-", color=colour, lw=1.5, label=f"{label}{ok}")
            feet = [j.foothold for j in plan.jumps] + [tuple(plan.final["foothold"])]
            ax.plot(*np.array(feet).T, "o", color=colour, ms=5)
        ax.axvspan(*terrain.goal, color="g", alpha=0.1)
        ax.set_aspect("equal")
        ax.set_title(f"{name}: CoM paths and footholds")
        ax.legend(fontsize=7, loc="upper left", framealpha=0.5)
    fig.tight_layout()
    fig.savefig(path, dpi=100)
    plt.close(fig)


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--repeats", type=int, default=3, help="fresh planners per method")
    ap.add_argument("--episodes", type=int, default=None,
                    help="first N terrains of each suite (default: all)")  # fmt: skip
    ap.add_argument("--gallery-repeats", type=int, default=1,
                    help="fresh planners per method on the gallery's other terrains")  # fmt: skip
    args = ap.parse_args()
    if args.repeats < 1 or args.gallery_repeats < 1 or (args.episodes or 1) < 1:
        raise ValueError(f"--repeats, --gallery-repeats and --episodes must be >= 1, found "
                         f"{args.repeats}, {args.gallery_repeats}, {args.episodes}")  # fmt: skip
    rows, all_plans = [], {}
    for name in TERRAINS:
        r, all_plans[name] = compare(load_terrain(name), args.repeats)
        rows += r
    for terrain in load_suite(GALLERY).terrains():  # the table only: figures are the paper's
        if terrain.name not in TERRAINS:
            rows += compare(terrain, args.gallery_repeats)[0]
    loop = closed_loop(args.episodes)
    text = table(rows, loop)
    print(text)
    OUT.parent.mkdir(parents=True, exist_ok=True)
    bar_chart(rows, OUT.with_suffix(".png"))
    plans_figure(all_plans, OUT.with_name("paper_nlp_plans.png"))
    cfg = load_nlp_config()
    write_result(OUT, {
        "machine": platform.processor() or platform.machine(), "repeats": args.repeats,
        "miqcp_config": cfg.miqcp_config, "miqcp_overrides": cfg.miqcp_overrides,
        "nlp_n_t": cfg.n_t, "rows": rows, "closed_loop": loop,
        "gallery_repeats": args.gallery_repeats,
        "closed_loop_note": "every terrain of each suite" if args.episodes is None
        else f"first {args.episodes} terrains of each suite (2-core machine)",
        "table": text,
    })  # fmt: skip
    print(f"wrote {OUT}, {OUT.with_suffix('.png')} and paper_nlp_plans.png")


if __name__ == "__main__":
    sys.exit(run_script("paper_nlp.py", main))
