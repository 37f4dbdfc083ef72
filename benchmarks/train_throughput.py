"""Training throughput of ``legjump train``: jumps per second with K worker envs against one.

Runs PPO (``configs/agents/ppo.yaml``, curriculum and all) for a fixed budget per K, with
evaluation and checkpoints pushed past the budget so that only rollouts and updates are timed.
Prints a table and writes ``benchmarks/results/train_throughput.json``.

    python benchmarks/train_throughput.py [--timesteps 2048] [--n-envs 1,2]
"""

from __future__ import annotations

import argparse
import os
import sys
import tempfile
import time
from pathlib import Path

import yaml

from agents.cli import run_script
from agents.markdown import pipe_table
from agents.stamp import write_result
from agents.train import TrainSettings, train
from leg_env.config import config_dir

OUT = Path(__file__).resolve().parent / "results" / "train_throughput.json"


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--timesteps", type=int, default=2048)
    parser.add_argument("--n-envs", default="1,2")
    parser.add_argument("--algo", default="ppo")
    args = parser.parse_args()
    rows = []
    with tempfile.TemporaryDirectory() as tmp:
        training = yaml.safe_load((config_dir() / "agents" / "training.yaml").read_text())
        training["eval"]["freq"] = training["checkpoint_freq"] = 10 * args.timesteps
        path = Path(tmp) / "training.yaml"
        path.write_text(yaml.safe_dump(training))
        for k in (int(x) for x in args.n_envs.split(",")):
            t0 = time.perf_counter()
            result = train(
                TrainSettings(args.algo, Path(tmp) / f"k{k}", args.timesteps, k, training=path)
            )
            wall = time.perf_counter() - t0
            rows.append(
                {
                    "n_envs": k,
                    "timesteps": result.timesteps,
                    "learn_wall_s": round(result.wall_time_s, 1),
                    "jumps_per_s": round(result.timesteps / result.wall_time_s, 1),
                    "total_wall_s": round(wall, 1),
                }
            )
    base = rows[0]["jumps_per_s"]
    for r in rows:
        r["speedup"] = round(r["jumps_per_s"] / base, 2)
    print(f"{os.cpu_count()} cores:\n{table(rows)}")
    write_result(OUT, {"algo": args.algo, "cpu_count": os.cpu_count(), "rows": rows})
    print(f"-> {OUT}")


def table(rows: list[dict]) -> str:
    """The runs (markdown): per worker count, the jumps, the learning's wall time (s), jumps
    per second and the speed-up over the first."""
    header = ["n_envs", "jumps", "learn wall (s)", "jumps/s", "speed-up"]
    keys = ("n_envs", "timesteps", "learn_wall_s", "jumps_per_s", "speedup")
    return pipe_table(header, [[r[k] for k in keys] for r in rows])


if __name__ == "__main__":
    sys.exit(run_script("train_throughput.py", main))
