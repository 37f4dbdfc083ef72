"""Boom geometry benchmark: the planner policy through the lockstep emulator for where the
boom's pitch axis sits (``boom.pivot_height``) and the angle the leg is mounted at
(``boom.upright_height``: the base height at which its plane is vertical), rigid and roll mount,
the planner's mass the robot's or the rig's effective mass.

    python benchmarks/boom_geometry.py [--episodes N] [--setups NAME,NAME]

paper-1, paper-2 and the ``mixed`` suite per setup (``benchmarks/rig_link.py``'s episodes:
replanning, sensors and drives on). Writes ``benchmarks/results/boom_geometry.json`` (every
episode) and ``boom_geometry.md`` (the table); ``--setups`` re-runs those and keeps the others
from the last results file.

Why the pitch axis' height matters: with the foot planted, the foot's point moves radially by
(h_foot - h_pivot - ρ·tan(lean))·Δφ as the boom pitches (ρ its distance from the yaw axis, lean
the leg plane's), so unless the leg's plane points at the axis the foot must slide against
friction as the leg pushes the boom up. With the axis at the ground's height and the leg
upright when standing, that slide starts at zero and grows only with the push's own pitch.
"""

from __future__ import annotations

import argparse
import json
import math
import os
import platform
import sys
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parent.parent))

from agents.cli import run_script
from benchmarks.rig_link import CONFIG, policy_cases, run_policy
from leg_env.hardware.config import load_rig_config
from planners.policy import load_policy_config

OUT = Path(__file__).parent / "results"

SETUPS: dict[str, tuple[str, float, float, str, object]] = {
    # name: (mount, pivot height m, upright height m, planner mass, foot slide); "em": the
    # rig's effective mass, "level": the boom level with the base at the axis' height (no mount
    # angle); the slide m policy.yaml's (CONFIG), or None: no foot reach ("free")
    "rigid_h0.35_level": ("rigid", 0.35, 0.35, "robot", CONFIG),
    "rigid_h0.35_level_em": ("rigid", 0.35, 0.35, "backend", CONFIG),
    "rigid_h0.35_em": ("rigid", 0.35, 0.25, "backend", CONFIG),
    "rigid_h0.15_em": ("rigid", 0.15, 0.25, "backend", CONFIG),
    "rigid_h0": ("rigid", 0.0, 0.25, "robot", CONFIG),
    "rigid_h0_em": ("rigid", 0.0, 0.25, "backend", CONFIG),
    "rigid_ground_em": ("rigid", -0.012, 0.25, "backend", CONFIG),  # rig.yaml's, the defaults
    "rigid_ground_em_free": ("rigid", -0.012, 0.25, "backend", None),
    **{
        f"rigid_ground_em_slide{1e3 * slide:g}": ("rigid", -0.012, 0.25, "backend", slide)
        for slide in (0.006, 0.0075, 0.0105, 0.012, 0.016)
    },
    "roll_h0.35_level_em": ("roll", 0.35, 0.35, "backend", CONFIG),
    "roll_h0.2_em": ("roll", 0.2, 0.25, "backend", CONFIG),
    "roll_h0_em": ("roll", 0.0, 0.25, "backend", CONFIG),
}
"""The setups measured; an upright height of 0.25 m puts the leg's plane vertical at the env's
stand height over z = 0. The slide rows sweep the foot reach of rig.yaml's rigid boom
(``touchdown_reach``: 0.121, 0.135, 0.160, 0.171, 0.198 m; policy.yaml's 9 mm: 0.148 m)."""


def run_setup(name: str, cases: list) -> dict:
    mount, pivot, upright, mass, slide = SETUPS[name]
    boom = load_rig_config(
        boom={"mount": mount, "pivot_height": pivot, "upright_height": upright}
    ).boom
    args = ["--lockstep", "--mount", mount, "--pivot-height", str(pivot)]
    args += ["--upright-height", str(upright)]
    load = os.getloadavg()[0]
    if slide == CONFIG:
        slide = load_policy_config().backend_foot_slide
    reach = None if slide is None or mount == "roll" else boom.geometry.touchdown_reach(slide)
    row = run_policy(name, cases, (args, mass, slide))
    return {
        "mount": mount,
        "pivot_height_m": pivot,
        "upright_height_m": upright,
        "mount_angle_deg": math.degrees(boom.mount_angle),
        "planner_mass": mass,
        "foot_slide_m": slide,
        "foot_reach_m": reach,
        "load_1min": [load, os.getloadavg()[0]],
        **row,
    }


def _reach(row: dict) -> str:
    reach = row.get("foot_reach_m")
    return "–" if reach is None else f"{reach:.3f} m ({1e3 * row['foot_slide_m']:g} mm)"


def table(rows: dict, n_mixed: int) -> str:
    lines = [
        "| setup | pitch axis | mount angle | planner mass | foot reach | paper-1 | paper-2 | "
        f"mixed ({n_mixed}) | landing error median | failures |",
        "| --- | --- | --- | --- | --- | --- | --- | --- | --- | --- |",
    ]
    for name, r in rows.items():
        fails = ", ".join(f"{k} {v}" for k, v in r["failures"].items()) or "–"
        lines.append(
            f"| {name} ({r['mount']}) | {r['pivot_height_m']:.3f} m | "
            f"{r['mount_angle_deg']:.1f}° | "
            f"{r['planner_mass']} | {_reach(r)} | {'ok' if r['paper-1'] else 'fail'} | "
            f"{'ok' if r['paper-2'] else 'fail'} | {r['mixed_success']}/{n_mixed} | "
            f"{1e3 * r['landing_error_median_m']:.1f} mm | {fails} |"
        )
    return "\n".join(lines)


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--episodes", type=int, default=None, help="mixed terrains (default all)")
    parser.add_argument("--setups", default=None, help="comma-separated names of SETUPS")
    args = parser.parse_args()
    names = list(SETUPS) if args.setups is None else args.setups.split(",")
    unknown = [n for n in names if n not in SETUPS]
    if unknown:
        parser.error(f"unknown setups {unknown}; known: {list(SETUPS)}")
    cases = policy_cases(args.episodes)
    path = OUT / "boom_geometry.json"
    rows = json.loads(path.read_text())["setups"] if args.setups and path.is_file() else {}
    for name in names:
        rows[name] = run_setup(name, cases)
    rows = {n: rows[n] for n in SETUPS if n in rows}
    md = table(rows, len(cases) - 2)
    result = {
        "python": platform.python_version(),
        "machine": platform.machine(),
        "cpus": os.cpu_count(),
        "mixed_episodes": len(cases) - 2,
        "setups": rows,
        "table": md,
    }
    OUT.mkdir(parents=True, exist_ok=True)
    path.write_text(json.dumps(result, indent=1))
    (OUT / "boom_geometry.md").write_text(md + "\n")
    print("\n" + md + f"\n-> {path}")


if __name__ == "__main__":
    sys.exit(run_script("boom_geometry.py", main))
