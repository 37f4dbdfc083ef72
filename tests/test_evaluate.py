import json
import math

import numpy as np
import pytest

from agents.evaluate import evaluate, markdown_table, wilson_interval, write_results
from agents.suites import load_suite

KEYS = {
    "policy",
    "suite",
    "episodes",
    "successes",
    "success_rate",
    "no_plan",
    "success_rate_feasible",
    "per_episode",
}


@pytest.fixture(scope="module")
def tiny(tmp_path_factory):
    path = tmp_path_factory.mktemp("suite") / "tiny.yaml"
    path.write_text(
        "name: tiny\nseed: 7\nn_terrains: 3\ndifficulty: 0.2\n"
        "features: [flat, step_up, step_down]\n"
    )
    return load_suite(path)


def test_planner_beats_random_on_tiny_suite(tiny, tmp_path):
    planner = evaluate("planner", tiny, progress=False)
    rand = evaluate("random", tiny, progress=False)
    for summary in (planner, rand):
        assert KEYS <= set(summary)
        assert summary["episodes"] == 3 and len(summary["per_episode"]) == 3
    assert planner["success_rate"] > rand["success_rate"]
    assert planner["decision_time_s"]["median"] > 0
    times = [e["decision_times_s"] for e in planner["per_episode"]]
    assert planner["first_decision_time_s"]["max"] == max(t[0] for t in times)
    later = [x for t in times for x in t[1:]]
    assert planner["later_decision_time_s"]["max"] == (max(later) if later else None)
    paths = write_results(planner, tmp_path)
    data = json.loads(paths["json"].read_text())
    assert KEYS <= set(data)
    assert "| planner | tiny | 3 |" in paths["md"].read_text()
    assert paths["png"].read_bytes()[:4] == b"\x89PNG"


def test_results_do_not_depend_on_jobs(tiny):
    one = evaluate("random", tiny, progress=False, jobs=1)
    two = evaluate("random", tiny, progress=False, jobs=2)
    strip = [{k: v for k, v in e.items() if k != "decision_times_s"} for e in one["per_episode"]]
    assert strip == [
        {k: v for k, v in e.items() if k != "decision_times_s"} for e in two["per_episode"]
    ]


def test_wilson_interval_and_table():
    lo, hi = wilson_interval(8, 10)
    assert 0.44 < lo < 0.5 and 0.94 < hi < 0.97
    assert wilson_interval(0, 0) == (0.0, 1.0)
    # it contains the rate for every count (50/50 missed 1.0 by rounding: the plot's error bar
    # went negative and matplotlib refused it)
    for n in range(1, 101):
        for s in range(n + 1):
            lo, hi = wilson_interval(s, n)
            assert 0.0 <= lo <= s / n <= hi <= 1.0
    assert wilson_interval(50, 50)[1] == 1.0
    with pytest.raises(ValueError, match=r"episodes must be in \[1, 3\], found 9"):
        evaluate("random", _tiny(), episodes=9, progress=False)


def _wilson_by_hand(successes: int, n: int, z: float) -> tuple[float, float]:
    """The score interval written out (what evaluate computed before SciPy's), clamped to hold
    the rate."""
    p = successes / n
    d = 1 + z**2 / n
    centre = (p + z**2 / (2 * n)) / d
    half = z * math.sqrt(p * (1 - p) / n + z**2 / (4 * n * n)) / d
    return (min(p, max(0.0, centre - half)), max(p, min(1.0, centre + half)))


def test_wilson_interval_is_the_score_interval_written_out():
    """SciPy's interval is the formula to 1e-12 at the exact 97.5 % normal quantile; against
    the former hand-written one, whose quantile was 1.959964 (1.5e-8 off), to 5e-9."""
    from scipy.stats import norm

    z = float(norm.ppf(0.975))
    for n in range(1, 101):
        for s in range(n + 1):
            new = np.array(wilson_interval(s, n))
            assert np.abs(new - _wilson_by_hand(s, n, z)).max() < 1e-12, (s, n)
            assert np.abs(new - _wilson_by_hand(s, n, 1.959964)).max() < 5e-9, (s, n)


def _tiny():
    from agents.suites import Suite

    return Suite("t", 1, 3, 0.2, ("flat",))


def test_bad_policy_spec():
    with pytest.raises(ValueError, match=r"unknown spec 'greedy'"):
        evaluate("greedy", _tiny(), progress=False)
    assert markdown_table([]).count("\n") == 1


def test_sb3_checkpoint_policy_runs_on_suite(tmp_path):
    """A tiny-budget PPO checkpoint trained on normalised actions evaluates like any policy."""
    import gymnasium as gym
    from stable_baselines3 import PPO

    from leg_env.wrappers import normalize_action

    env = normalize_action(gym.make("LegJump-v3", terrain="flat"))
    model = PPO("MlpPolicy", env, n_steps=32, batch_size=16, n_epochs=1, seed=0, device="cpu")
    model.learn(64)
    path = tmp_path / "ppo.zip"
    model.save(path)
    summary = evaluate(
        f"ppo:{path}", _tiny(), progress=False, policy_options={"trust_pickle": True}
    )
    assert summary["episodes"] == 3 and summary["no_plan"] == 0
    assert all(e["jumps"] >= 1 for e in summary["per_episode"])
