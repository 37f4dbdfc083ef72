"""Action-noise sensitivity: how a policy's success falls with Gaussian noise on its actions,
in the [-1, 1] units the RL agents act in (``normalize_action``).

    python benchmarks/action_noise.py [--policy models/dagger] [--suite mixed]
        [--episodes 40] [--stds 0,0.01,0.03,0.05,0.1,0.14]

This is what a stochastic policy's exploration costs on a task whose successes are narrow
targets in action space: it sets the fine-tuning's ``log_std_init``
(``configs/agents/ppo_finetune.yaml``) and explains why PPO from scratch, exploring with a
std of 0.6, rarely lands. The noise of each episode is seeded by (``--seed``, the episode),
on the same terrains for every std. Prints a table and writes
``benchmarks/results/action_noise.json``.
"""

from __future__ import annotations

import argparse
import platform
import sys
from pathlib import Path

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parent.parent))

from agents.cli import run_script
from agents.evaluate import wilson_interval
from agents.markdown import pipe_table
from agents.policies import make_policy
from agents.stamp import write_result
from agents.suites import load_suite
from leg_env.env import LegJumpEnv
from leg_env.episode import run_episode

OUT = Path(__file__).parent / "results" / "action_noise.json"


class NoisyPolicy:
    """``policy`` with N(0, std²) added to each action component in [-1, 1] units (clipped to
    the box, as the env would not take it otherwise); the noise of an episode is seeded by
    (``seed``, the episode's seed)."""

    def __init__(self, policy, env, std: float, seed: int) -> None:
        self.policy, self.std, self.seed = policy, std, seed
        self.low, self.high = env.action_space.low, env.action_space.high
        self.rng = np.random.default_rng(seed)

    def reseed(self, seed: int) -> None:
        self.rng = np.random.default_rng((self.seed, seed))

    def predict(self, observation, state=None, episode_start=None, deterministic=True):
        action, state = self.policy.predict(observation, state, episode_start, deterministic)
        low, high = self.low, self.high
        u = (
            2 * (action - low) / (high - low)
            - 1
            + self.std * self.rng.standard_normal(action.shape)
        )
        return (low + (np.clip(u, -1, 1) + 1) / 2 * (high - low)).astype(np.float32), state


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--policy", default="models/dagger")
    parser.add_argument("--suite", default="mixed")
    parser.add_argument("--episodes", type=int, default=40, help="first N terrains")
    parser.add_argument("--stds", default="0,0.01,0.03,0.05,0.1,0.14")
    parser.add_argument("--seed", type=int, default=0, help="seed of the noise")
    args = parser.parse_args()
    try:
        stds = [float(s) for s in args.stds.split(",")]
    except ValueError:
        parser.error(f"--stds {args.stds!r}: expected comma-separated numbers")
    if any(s < 0 for s in stds):
        parser.error(f"--stds {args.stds!r}: a std must be >= 0")
    suite = load_suite(args.suite)
    episodes = min(args.episodes, suite.n_terrains)
    if episodes < 1:
        parser.error(f"--episodes {args.episodes}: at least 1")
    env = LegJumpEnv()
    policy = make_policy(args.policy, env)
    rows = []
    for std in stds:
        noisy = NoisyPolicy(policy, env, std, args.seed)
        wins = sum(run_episode(env, noisy, i, suite.terrain(i)).success for i in range(episodes))
        lo, hi = wilson_interval(wins, episodes)
        rows.append({"std": std, "successes": wins, "episodes": episodes, "ci95": [lo, hi]})
        print(f"std {std:g}: {wins} of {episodes}", flush=True)
    env.close()
    result = {
        "python": platform.python_version(),
        "policy": args.policy,
        "suite": suite.name,
        "seed": args.seed,
        "rows": rows,
    }
    result["table"] = table(result)
    write_result(OUT, result, indent=2)
    print(result["table"])
    print(f"-> {OUT}")


def table(result: dict) -> str:
    """The headline table (markdown): the success rate and its 95 % interval per noise std."""
    header = ["noise std ([-1, 1] units)", f"{result['policy']} on {result['suite']} [95 % CI]"]
    rows = [
        [
            f"{r['std']:g}",
            f"{r['successes'] / r['episodes']:.2f} [{r['ci95'][0]:.2f}, {r['ci95'][1]:.2f}]",
        ]
        for r in result["rows"]
    ]
    return pipe_table(header, rows)


if __name__ == "__main__":
    sys.exit(run_script("action_noise", main))
