"""planners.miqcp.config: the named planner configs, ``extends``, overrides and the errors."""

import dataclasses

import numpy as np
import pytest

from leg_env.config import ConfigError
from planners.miqcp.config import load_planner_config, planner_configs
from planners.miqcp.groups import GROUPS, PAPER_GROUPS


def test_config_errors_name_the_key():
    with pytest.raises(ConfigError, match="n_rr"):
        load_planner_config(overrides={"n_rr": 3})
    with pytest.raises(ConfigError, match="quadratic"):
        load_planner_config(overrides={"torque_model": "quadratic", "solver": "HIGHS"})
    assert load_planner_config(overrides={"flight_time": "[0.1, 0.5]"}).flight_time == (0.1, 0.5)
    with pytest.raises(ConfigError, match="flight_time_step"):
        load_planner_config(overrides={"flight_time_step": 0})
    assert np.isclose(load_planner_config().mip_gap, 1e-4)


def test_bundled_configs_are_the_default_and_the_papers_program():
    """``miqcp`` (the default) lists every group; ``paper-only`` extends it with the paper's
    groups only and the 3 cm edge margin, every other value the same."""
    assert planner_configs() == ["miqcp", "paper-only"]
    default, paper = load_planner_config(), load_planner_config("paper-only")
    assert default == load_planner_config("miqcp")
    assert set(default.groups) == set(GROUPS)
    assert set(paper.groups) == set(PAPER_GROUPS)
    assert paper.edge_margin == 0.03 < default.edge_margin  # legjump's landing-error margin
    same = dataclasses.replace(paper, groups=default.groups, edge_margin=default.edge_margin)
    assert same == default


def test_a_config_file_extends_another_and_overrides_apply_on_top(tmp_path):
    (tmp_path / "base.yaml").write_text("extends: paper-only\nn_r: 4\n")
    (tmp_path / "mine.yaml").write_text("extends: base.yaml\nworkers: 1\n")
    cfg = load_planner_config(tmp_path / "mine.yaml", overrides={"n_theta": 6})
    assert (cfg.n_r, cfg.n_theta, cfg.workers) == (4, 6, 1)
    assert set(cfg.groups) == set(PAPER_GROUPS)


@pytest.mark.parametrize(
    ("text", "message"),
    [
        ("extends: nowhere\n", r"unknown planner config 'nowhere'"),
        ("extends: [miqcp]\n", r"extends: a config name or path, found \['miqcp'\]"),
        ("extends: self.yaml\n", r"extends: a cycle through"),
        ("extends: miqcp\ngroups: [dynamics, flight, footholds, swirl]\n",
         r"groups: unknown group 'swirl'"),
        ("extends: miqcp\ngroups: [dynamics, flight, footholds, torque]\n",
         r"groups: 'torque' needs \['cells'\]"),
        ("extends: miqcp\ngroups: [dynamics, flight, footholds, flight]\n",
         r"groups: a group is listed twice"),
        ("extends: miqcp\ngroups: [flight, footholds]\n", r"groups: 'dynamics' is needed"),
        ("extends: miqcp\nflight_model_iterations: 0\n",
         r"flight_model_iterations must be >= 1, found 0"),
        ("extends: miqcp\nflight_model_tolerance: 0.0\n",
         r"flight_model_tolerance must be > 0 m, found 0.0"),
    ],
)  # fmt: skip
def test_bad_config_files_are_named(tmp_path, text, message):
    path = tmp_path / "self.yaml"
    path.write_text(text)
    with pytest.raises((ConfigError, ValueError), match=message):
        load_planner_config(path)


def test_unknown_and_non_planner_names_are_refused():
    with pytest.raises(
        ConfigError, match=r"unknown planner config 'fast'.*\['miqcp', 'paper-only'\]"
    ):
        load_planner_config("fast")
    with pytest.raises(ConfigError, match=r"unknown planner config 'policy'"):
        load_planner_config("policy")
