import numpy as np

from planners.miqcp.config import load_planner_config
from planners.miqcp.flight import flight_grid


def test_flight_grid_spans_range_at_step():
    cfg = load_planner_config(overrides={"flight_time_step": 0.05})
    grid = flight_grid(cfg)
    assert grid[0] == cfg.flight_time[0] and grid[-1] == cfg.flight_time[1]
    assert np.allclose(np.diff(grid), 0.05)
