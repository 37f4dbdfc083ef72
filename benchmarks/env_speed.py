"""Env speed: jumps/s and physics ticks/s of LegJump-v3 next to Gymnasium's Hopper-v5.

Both run in this process, one after the other, with valid random actions; the comparison is
the real-time factor (simulated seconds per wall-clock second), so the different physics
steps (1 ms here, 2 ms × frame_skip 4 for Hopper) do not bias it. Prints a table and writes
``benchmarks/results/env_speed.json``.

    python benchmarks/env_speed.py [--seconds 10]
"""

from __future__ import annotations

import argparse
import platform
import time
from pathlib import Path

import gymnasium as gym
import numpy as np

import leg_env  # noqa: F401  (registers LegJump-v3)
from agents.markdown import pipe_table
from agents.stamp import write_result

OUT = Path(__file__).parent / "results" / "env_speed.json"


def bench_legjump(seconds: float, seed: int, controller: dict | None = None) -> dict:
    """Random valid jumps on flat ground; ``controller``: overrides of the env's controller
    settings (the stance feedback's gains, for its cost)."""
    extra = {} if controller is None else {"controller": controller}
    env = gym.make("LegJump-v3", terrain="flat", **extra).unwrapped
    rng = np.random.default_rng(seed)
    low, high = env.action_space.low, env.action_space.high
    # a valid random jump: modest forces so most jumps land and episodes continue
    scale = np.array([0.15] * 4 + [0.35] * 4 + [1.0, 1.0], np.float32)
    env.reset(seed=seed)
    jumps = ticks = 0
    sim_time = 0.0
    wall = 0.0
    while wall < seconds:
        a = (low + (high - low) * rng.random(10) * scale).astype(np.float32)
        a[0:4] = rng.uniform(-0.15, 0.15, 4) * high[0:4]
        a[8:10] = rng.uniform([-0.1, -0.3], [0.15, -0.22])
        t_sim0 = env.io.data.time
        t0 = time.perf_counter()
        _, _, terminated, truncated, _ = env.step(a)
        wall += time.perf_counter() - t0
        dt_sim = env.io.data.time - t_sim0
        sim_time += dt_sim
        ticks += round(dt_sim / env.config.timestep)
        jumps += 1
        if terminated or truncated:
            env.reset(seed=int(rng.integers(1 << 31)))
    return {
        "jumps_per_s": jumps / wall,
        "ticks_per_s": ticks / wall,
        "real_time_factor": sim_time / wall,
        "us_per_tick": 1e6 * wall / ticks,
        "mean_jump_duration_s": sim_time / jumps,
        "jumps": jumps,
    }


def bench_rebuild(n: int, seed: int) -> dict:
    """Cost of a new terrain: MjSpec generation + compile + MjData (``MujocoIO``) per reset."""
    from leg_env.robot import load_robot
    from leg_env.sim import MujocoIO
    from leg_env.terrain import generate_terrain

    robot = load_robot()
    rng = np.random.default_rng(seed)
    terrains = [generate_terrain(rng, 1.0) for _ in range(n)]
    times = []
    for t in terrains:
        t0 = time.perf_counter()
        MujocoIO(robot, t, 0.001)
        times.append(time.perf_counter() - t0)
    return {"median_ms": 1e3 * float(np.median(times)), "max_ms": 1e3 * float(np.max(times))}


def bench_hopper(seconds: float, seed: int) -> dict:
    env = gym.make("Hopper-v5")
    env.reset(seed=seed)
    env.action_space.seed(seed)
    dt = env.unwrapped.dt  # s of simulated time per env step
    frame_skip = env.unwrapped.frame_skip
    steps = 0
    wall = 0.0
    while wall < seconds:
        a = env.action_space.sample()
        t0 = time.perf_counter()
        _, _, terminated, truncated, _ = env.step(a)
        wall += time.perf_counter() - t0
        steps += 1
        if terminated or truncated:
            env.reset()
    return {
        "env_steps_per_s": steps / wall,
        "physics_steps_per_s": steps * frame_skip / wall,
        "real_time_factor": steps * dt / wall,
    }


def table(leg: dict, feedforward: dict, hop: dict, rebuild: dict) -> str:
    """The measurements (markdown): LegJump-v3 with and without its stance feedback, Hopper-v5,
    and the model rebuild of :func:`bench_rebuild`."""
    ratio = leg["real_time_factor"] / hop["real_time_factor"]
    rows = [
        ("LegJump-v3 jumps/s", f"{leg['jumps_per_s']:.0f}"),
        ("LegJump-v3 jumps/s, stance feedback off (gain 0)", f"{feedforward['jumps_per_s']:.0f}"),
        ("LegJump-v3 physics ticks/s (1 kHz)", f"{leg['ticks_per_s']:.0f}"),
        ("LegJump-v3 µs per tick", f"{leg['us_per_tick']:.1f}"),
        ("LegJump-v3 real-time factor", f"{leg['real_time_factor']:.1f}"),
        ("Hopper-v5 physics steps/s", f"{hop['physics_steps_per_s']:.0f}"),
        ("Hopper-v5 real-time factor", f"{hop['real_time_factor']:.1f}"),
        ("RTF ratio LegJump / Hopper (target >= 2)", f"{ratio:.2f}"),
        ("model rebuild for a new terrain, median ms", f"{rebuild['median_ms']:.1f}"),
    ]
    return pipe_table(["metric", "value"], rows)


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--seconds", type=float, default=10.0, help="wall time per env (s)")
    parser.add_argument("--seed", type=int, default=0)
    args = parser.parse_args()
    print(f"measuring LegJump-v3 and Hopper-v5, {args.seconds:.0f} s each ...", flush=True)
    leg = bench_legjump(args.seconds, args.seed)
    feedforward = bench_legjump(args.seconds, args.seed, {"stance_kp": 0.0, "stance_kd": 0.0})
    hop = bench_hopper(args.seconds, args.seed)
    rebuild = bench_rebuild(50, args.seed)
    ratio = leg["real_time_factor"] / hop["real_time_factor"]
    print(table(leg, feedforward, hop, rebuild))
    write_result(
        OUT,
        {
            "legjump": leg,
            "legjump_feedforward": feedforward,
            "hopper_v5": hop,
            "rtf_ratio": ratio,
            "python": platform.python_version(),
            "machine": platform.machine(),
            "seconds_per_env": args.seconds,
        },
        indent=2,
    )
    print(f"-> {OUT}")


if __name__ == "__main__":
    main()
