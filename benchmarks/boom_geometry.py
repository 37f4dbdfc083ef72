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
The foot reach (policy.yaml's ``backend_foot_slide``) bounds the other slide, from the plane
turning with the yaw; the rigid mount's give (emulator.yaml's ``mount_stiffness``) lets a planted
foot take a little of either without sliding.
"""

from __future__ import annotations

import argparse
import json
import math
import os
import platform
import sys
from pathlib import Path
from typing import NamedTuple

sys.path.insert(0, str(Path(__file__).resolve().parent.parent))

from agents.cli import run_script
from agents.markdown import pipe_table
from agents.stamp import stamped, write_result
from benchmarks.rig_link import CONFIG, policy_cases, run_policy
from leg_env.hardware.config import load_rig_config
from planners.policy_config import load_policy_config

OUT = Path(__file__).parent / "results"


class Setup(NamedTuple):
    """One measured setup: the mount, the pitch axis' height and the upright height (m), the
    planner's mass ("robot" or "backend": the rig's effective mass), the foot slide (m; None:
    no foot reach) and the rigid mount's give (N m/rad; None: perfectly rigid); CONFIG:
    policy.yaml's or rig.yaml's."""

    mount: str
    pivot: float
    upright: float
    mass: str
    slide: object = CONFIG
    stiffness: object = CONFIG


SETUPS: dict[str, Setup] = {
    # "em": the rig's effective mass, "level": the boom level with the base at the axis' height
    # (no mount angle), "free": no foot reach, "no_give": perfectly rigid
    "rigid_h0.35_level": Setup("rigid", 0.35, 0.35, "robot"),
    "rigid_h0.35_level_em": Setup("rigid", 0.35, 0.35, "backend"),
    "rigid_h0.35_em": Setup("rigid", 0.35, 0.25, "backend"),
    "rigid_h0.15_em": Setup("rigid", 0.15, 0.25, "backend"),
    "rigid_h0": Setup("rigid", 0.0, 0.25, "robot"),
    "rigid_h0_em": Setup("rigid", 0.0, 0.25, "backend"),
    "rigid_ground_em": Setup("rigid", -0.012, 0.25, "backend"),  # rig.yaml's, the defaults
    "rigid_ground_em_free": Setup("rigid", -0.012, 0.25, "backend", None),
    **{
        f"rigid_ground_em_slide{1e3 * slide:g}": Setup("rigid", -0.012, 0.25, "backend", slide)
        for slide in (0.006, 0.0075, 0.0105, 0.012, 0.016)
    },
    "rigid_ground_em_no_give": Setup("rigid", -0.012, 0.25, "backend", CONFIG, None),
    "rigid_ground_em_free_no_give": Setup("rigid", -0.012, 0.25, "backend", None, None),
    "roll_h0.35_level_em": Setup("roll", 0.35, 0.35, "backend"),
    "roll_h0.2_em": Setup("roll", 0.2, 0.25, "backend"),
    "roll_h0_em": Setup("roll", 0.0, 0.25, "backend"),
}
"""The setups measured; an upright height of 0.25 m puts the leg's plane vertical at the env's
stand height over z = 0. The slide rows sweep the foot reach of rig.yaml's rigid boom
(``touchdown_reach``: 0.121, 0.135, 0.160, 0.171, 0.198 m; policy.yaml's 9 mm: 0.148 m)."""


def run_setup(name: str, cases: list) -> dict:
    setup = SETUPS[name]
    mount, pivot, upright, mass, slide, stiffness = setup
    boom = {"mount": mount, "pivot_height": pivot, "upright_height": upright}
    args = ["--lockstep", "--mount", mount, "--pivot-height", str(pivot)]
    args += ["--upright-height", str(upright)]
    physics = {}
    if stiffness != CONFIG:
        physics["mount_stiffness"] = stiffness
        args += ["--mount-stiffness", "none" if stiffness is None else str(stiffness)]
    rig = load_rig_config(boom=boom, boom_physics=physics)
    boom = rig.boom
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
        "mount_stiffness": rig.boom_physics.mount_stiffness if mount == "rigid" else None,
        "planner_mass": mass,
        "foot_slide_m": slide,
        "foot_reach_m": reach,
        "load_1min": [load, os.getloadavg()[0]],
        **row,
    }


def _give(row: dict) -> str:
    if row["mount"] != "rigid":
        return "hinge"
    k = row.get("mount_stiffness")
    return "none" if k is None else f"{k:g} N m/rad"


def _reach(row: dict) -> str:
    reach = row.get("foot_reach_m")
    return "–" if reach is None else f"{reach:.3f} m ({1e3 * row['foot_slide_m']:g} mm)"


def table(rows: dict, n_mixed: int) -> str:
    """The headline table (markdown): each setup's geometry and the planner policy on it."""
    header = ["setup", "pitch axis", "mount angle", "give", "planner mass", "foot reach"]
    header += ["paper-1", "paper-2", f"mixed ({n_mixed})", "landing error median", "failures"]
    cells = [
        [
            f"{name} ({r['mount']})",
            f"{r['pivot_height_m']:.3f} m",
            f"{r['mount_angle_deg']:.1f}°",
            _give(r),
            r["planner_mass"],
            _reach(r),
            "ok" if r["paper-1"] else "fail",
            "ok" if r["paper-2"] else "fail",
            f"{r['mixed_success']}/{n_mixed}",
            f"{1e3 * r['landing_error_median_m']:.1f} mm",
            ", ".join(f"{k} {v}" for k, v in r["failures"].items()) or "–",
        ]
        for name, r in rows.items()
    ]
    return pipe_table(header, cells)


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
        rows[name] = stamped(run_setup(name, cases))  # merged beside kept setups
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
    write_result(path, result)
    (OUT / "boom_geometry.md").write_text(md + "\n")
    print("\n" + md + f"\n-> {path}")


if __name__ == "__main__":
    sys.exit(run_script("boom_geometry.py", main))
