"""``legjump rollout``: run given jump actions on a terrain and show what happened.

The actions file is JSON: a list of actions, each either a flat list of 10 numbers (the env's
layout) or an object ``{"grf_x": [4], "grf_z": [4], "foot_target": [2]}``; a plan JSON (with
``"jumps"``) is accepted too once the planner is installed.
"""

from __future__ import annotations

import argparse
import json
from pathlib import Path
from typing import TYPE_CHECKING

if TYPE_CHECKING:
    import numpy as np


def register(sub: argparse._SubParsersAction) -> None:
    p = sub.add_parser("rollout", help="run jump actions from a JSON file in MuJoCo")
    p.add_argument("--terrain", required=True, help="terrain YAML path or bundled name")
    p.add_argument("--actions", required=True, help="JSON file with a list of jump actions")
    p.add_argument("--video", default=None, help="write an MP4 (or .gif) of the rollout")
    p.add_argument("--png", default=None, help="write a plot of CoM, footholds, GRF, torque")
    p.set_defaults(func=run)


def load_actions(path: str | Path) -> list[np.ndarray]:
    """Parse an actions file (see the module docstring) into flat arrays."""
    import numpy as np

    from leg_env.action import JumpAction

    text = Path(path).read_text()
    try:
        data = json.loads(text)
    except json.JSONDecodeError as exc:
        raise ValueError(f"{path}: not valid JSON ({exc})") from exc
    except RecursionError as exc:
        raise ValueError(f"{path}: not valid JSON (nested too deep for Python's parser)") from exc
    if isinstance(data, dict) and "jumps" in data:
        from planners import load_planner_config  # the planner layer is optional here
        from planners.plan import Plan

        try:
            plan = Plan.from_json(text)
        except ValueError as exc:
            raise ValueError(f"{path}: {exc}") from exc
        if not plan.jumps:
            raise ValueError(f"{path}: the plan has no jumps (status {plan.status!r})")
        limit = load_planner_config().jump_limit
        if len(plan.jumps) > limit:
            raise ValueError(
                f"{path}: the plan has {len(plan.jumps)} jumps; the planner config's jump_limit "
                f"is {limit}"
            )
        return [a.to_array() for a in plan.actions()]
    if not isinstance(data, list) or not data:
        raise ValueError(
            f"{path}: expected a non-empty list of actions, found {type(data).__name__}"
        )
    out = []
    for i, item in enumerate(data):
        try:
            if isinstance(item, dict):
                missing = {"grf_x", "grf_z", "foot_target"} - set(item)
                if missing:
                    raise ValueError(f"lacks {sorted(missing)}")
                item = [*item["grf_x"], *item["grf_z"], *item["foot_target"]]
            out.append(JumpAction.from_array(np.asarray(item, dtype=float)).to_array())
        except (TypeError, ValueError) as exc:
            raise ValueError(f"{path}: action {i}: {exc}") from exc
    return out


def run(args: argparse.Namespace) -> int:
    import numpy as np

    from agents.outputs import output_dir, png_path
    from leg_env.control import Trajectory
    from leg_env.env import LegJumpEnv
    from leg_env.plot import save_rollout_png
    from leg_env.video import write_video

    actions = load_actions(args.actions)
    png = png_path(args.png) if args.png else None
    if args.video:
        output_dir(Path(args.video).parent, "--video")
    env = LegJumpEnv(
        terrain=args.terrain,
        record_trajectory=True,
        render_mode="rgb_array" if args.video else None,
    )
    env.reset(seed=0)
    parts: list[Trajectory] = []
    footholds = [env.foothold]
    info: dict = {}
    for i, action in enumerate(actions):
        _, reward, terminated, truncated, info = env.step(action.astype(np.float32))
        parts.append(info["trajectory"])
        footholds.append(tuple(info["foothold"]))
        fx, fz = info["foothold"]
        print(
            f"jump {i + 1}: foothold ({fx:.3f}, {fz:.3f}) segment {info['segment']} "
            f"flight {info['flight_time']:.3f} s torque ratio {info['max_torque_ratio']:.2f} "
            f"reward {reward:.2f} failure {info['failure']}"
        )
        if terminated or truncated:
            break
    outcome = "success" if info.get("is_success") else f"no success ({info.get('failure')})"
    print(f"{env.terrain.name}: {outcome} after {len(parts)} jump(s)")
    trajectory = Trajectory.concatenate(parts)
    if png is not None:
        save_rollout_png(
            env.terrain,
            trajectory,
            footholds,
            png,
            env.robot.tau_max,
            title=f"{env.terrain.name}: {outcome}",
        )
        print(f"plot -> {png}")
    if args.video:
        path = write_video(env.render_trajectory(trajectory), args.video, fps=30)
        print(f"video -> {path}")
    return 0 if info.get("is_success") else 1
