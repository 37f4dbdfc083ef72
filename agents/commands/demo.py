"""``legjump demo``: plan a terrain, roll the plan out in MuJoCo with replanning, show it.

Prints a per-jump summary (segment, foothold, solve time, landing error, torque ratio) and the
outcome, and writes ``demo.png`` (plan vs simulation), ``demo.mp4`` (or ``demo.gif`` without
an encoder) and ``summary.txt`` into ``--out``.
"""

from __future__ import annotations

import argparse
import time

VIDEO_FPS = 30
"""Frames per second of simulated time in the video (played back in real time)."""


def register(sub: argparse._SubParsersAction) -> None:
    p = sub.add_parser("demo", help="plan paper-2, roll it out in MuJoCo, write a plot + video")
    p.add_argument("--terrain", default="paper-2", help="bundled name or YAML path")
    p.add_argument(
        "--seed",
        type=int,
        default=None,
        help="use a random terrain from this seed instead of --terrain",
    )
    p.add_argument("--difficulty", type=float, default=0.5, help="random terrain difficulty")
    p.add_argument(
        "--mode", default="replan", help="planner policy mode: replan (default) or open_loop"
    )
    p.add_argument("--out", default="demo", help="output directory (default: ./demo)")
    p.add_argument("--width", type=int, default=640, help="video width (px)")
    p.add_argument("--height", type=int, default=360, help="video height (px)")
    p.add_argument("--no-video", action="store_true", help="skip rendering the video")
    p.set_defaults(func=run)


def run(args: argparse.Namespace) -> int:
    import numpy as np

    from agents.cli import CommandError
    from agents.outputs import output_dir
    from leg_env.env import LegJumpEnv
    from leg_env.episode import run_episode
    from leg_env.terrain import generate_terrain
    from leg_env.video import write_video
    from planners.policy import MODES, PlannerPolicy
    from planners.rollout import plot_rollout, summary_lines

    if args.mode not in MODES:
        raise CommandError(f"--mode: expected one of {list(MODES)}, found {args.mode!r}")
    t_start = time.perf_counter()
    out = output_dir(args.out, "--out")
    terrain = args.terrain
    if args.seed is not None:
        terrain = generate_terrain(np.random.default_rng(args.seed), args.difficulty)
    env = LegJumpEnv(
        terrain=terrain,
        record_trajectory=True,
        render_mode="rgb_array",
        render_width=args.width,
        render_height=args.height,
    )
    policy = PlannerPolicy(env, mode=args.mode)
    print(f"planning and rolling out {env.fixed_terrain.name} ({args.mode}) ...", flush=True)
    result = run_episode(
        env, policy, seed=args.seed or 0, video_fps=None if args.no_video else VIDEO_FPS
    )
    lines = summary_lines(result)
    if policy.initial_plan is not None:
        p = policy.initial_plan
        lines.insert(
            1,
            f"initial plan: {p.status}, {len(p.jumps)} jump(s), solver {p.solver}, "
            f"build {p.build_time_s:.2f} s, solve {p.solve_time_s:.2f} s",
        )
    print("\n".join(lines))
    (out / "summary.txt").write_text("\n".join(lines) + "\n")
    png = plot_rollout(result, env.robot, out / "demo.png", policy.executed)
    print(f"plot  -> {png}")
    if result.frames:
        video = write_video(result.frames, out / "demo.mp4", fps=VIDEO_FPS)
        print(f"video -> {video}")
    print(f"done in {time.perf_counter() - t_start:.1f} s")
    return 0 if result.success else 1
