"""Agent decision time: one ``predict`` of each committed agent (``models/``), through the
numpy forward pass (:mod:`agents.numpy_policy`, the default) and through torch, in one run.

    python benchmarks/agent_decision.py [--calls 500]

Prints a table and writes ``benchmarks/results/agent_decision.json``.
"""

from __future__ import annotations

import argparse
import platform
import sys
import time
from pathlib import Path

import gymnasium as gym
import numpy as np

import leg_env  # noqa: F401  (registers LegJump-v3)
from agents.cli import run_script
from agents.markdown import pipe_table
from agents.policies import make_policy
from agents.stamp import write_result

ROOT = Path(__file__).resolve().parent.parent
OUT = ROOT / "benchmarks" / "results" / "agent_decision.json"


def _times(policy, obs, calls: int) -> list[float]:
    out = []
    for _ in range(calls):
        t0 = time.perf_counter()
        policy.predict(obs)
        out.append(time.perf_counter() - t0)
    return out


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--calls", type=int, default=500, help="predict calls per agent and path")
    args = parser.parse_args()
    if args.calls < 10:
        parser.error(f"--calls {args.calls}: at least 10")
    env = gym.make("LegJump-v3")
    obs, _ = env.reset(seed=0)
    rows = []
    for agent in sorted(p for p in (ROOT / "models").iterdir() if (p / "config.yaml").is_file()):
        policy = make_policy(str(agent.relative_to(ROOT)), env)
        fast = _times(policy, obs, args.calls)
        a_fast, _ = policy.predict(obs)
        forward, policy._numpy = policy._numpy, None
        slow = _times(policy, obs, args.calls)
        a_slow, _ = policy.predict(obs)
        rows.append({
            "agent": agent.name,
            "numpy_path": forward is not None,
            "numpy_ms_median": 1e3 * float(np.median(fast)),
            "numpy_ms_p95": 1e3 * float(np.percentile(fast, 95)),
            "torch_ms_median": 1e3 * float(np.median(slow)),
            "torch_ms_p95": 1e3 * float(np.percentile(slow, 95)),
            "max_action_difference": float(np.max(np.abs(a_fast - a_slow))),
        })  # fmt: skip
    result = {"machine": platform.node(), "calls": args.calls, "agents": rows}
    result["table"] = table(rows)
    print(result["table"])
    write_result(OUT, result)
    print(f"wrote {OUT}")


def table(rows: list[dict]) -> str:
    """The headline table (markdown): each agent's predict time on both paths (ms)."""
    header = ["agent", "numpy", "torch", "torch / numpy", "max action difference"]
    cells = [
        [
            r["agent"],
            f"{r['numpy_ms_median']:.3f} / {r['numpy_ms_p95']:.3f}",
            f"{r['torch_ms_median']:.3f} / {r['torch_ms_p95']:.3f}",
            f"{r['torch_ms_median'] / r['numpy_ms_median']:.1f}",
            f"{r['max_action_difference']:.1e}",
        ]
        for r in rows
    ]
    return (
        "One predict (ms), median / p95, same run; action difference in the env's units.\n\n"
        + pipe_table(header, cells)
    )


if __name__ == "__main__":
    sys.exit(run_script("agent_decision.py", main))
