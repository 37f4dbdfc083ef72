"""``legjump log FILE --png out.png``: plot a hardware episode's per-tick log."""

from __future__ import annotations

import argparse


def register(sub: argparse._SubParsersAction) -> None:
    p = sub.add_parser("log", help="summarise and plot a rig episode's log (.npz)")
    p.add_argument("file", help="a log written by LegJumpHardware-v0 (log_dir=...)")
    p.add_argument("--png", default=None, help="plot joints, torques, base path, link to a PNG")
    p.set_defaults(func=run)


def run(args: argparse.Namespace) -> int:
    import numpy as np

    from agents.outputs import png_path
    from leg_env.hardware.log import load_log, plot_log

    png = png_path(args.png) if args.png else None
    cols, meta = load_log(args.file)
    t = cols["t"]
    lat = cols["latency_ms"][np.isfinite(cols["latency_ms"])]
    terrain = (meta.get("terrain") or {}).get("name", "?")
    print(
        f"{args.file}: {len(t)} ticks, {t[-1] if len(t) else 0:.3f} s on {terrain}, "
        f"outcome {meta.get('outcome') or '?'}"
    )
    if len(t):
        print(
            f"lost {int(cols['lost'][-1])}, rejected {int(cols['rejected'][-1])}, clamped ticks "
            f"{int(np.nansum(cols['clamped']))}, latency median "
            f"{np.median(lat) if len(lat) else float('nan'):.3f} ms"
        )
    if png is not None:
        print(f"plot -> {plot_log(args.file, png)}")
    return 0
