"""``legjump terrain FILE --png out.png``: draw a terrain (segments, gaps, goal, start)."""

from __future__ import annotations

import argparse


def register(sub: argparse._SubParsersAction) -> None:
    p = sub.add_parser("terrain", help="draw a terrain to PNG")
    p.add_argument("terrain", help="terrain YAML path or bundled name (e.g. paper-2)")
    p.add_argument("--png", default=None, help="output PNG (default: <name>.png)")
    p.set_defaults(func=run)


def run(args: argparse.Namespace) -> int:
    from agents.outputs import png_path
    from leg_env.plot import save_terrain_png
    from leg_env.terrain import load_terrain

    terrain = load_terrain(args.terrain)
    path = save_terrain_png(terrain, png_path(args.png or f"{terrain.name}.png"))
    lo, hi = terrain.goal
    print(
        f"{terrain.name}: {len(terrain.segments)} segments, goal x in [{lo}, {hi}], "
        f"start x = {terrain.start} -> {path}"
    )
    return 0
