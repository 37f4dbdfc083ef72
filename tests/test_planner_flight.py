import numpy as np

from planners.miqcp.config import load_planner_config
from planners.miqcp.flight import flight_grid, mccormick_bounds, secant_square


def test_mccormick_envelopes_bound_the_product():
    v, t = np.meshgrid(np.linspace(-1.5, 3.5, 41), np.linspace(0.05, 0.8, 41))
    lo, hi = mccormick_bounds(v, t, -1.5, 3.5, 0.05, 0.8)
    assert np.all(lo <= v * t + 1e-12) and np.all(v * t <= hi + 1e-12)
    # worst gap of one cell: Δv·Δt/4
    assert np.max(hi - lo) <= 5.0 * 0.75 / 2 + 1e-9


def test_piecewise_square_error():
    breaks = np.linspace(0.05, 0.8, 9)
    t = np.linspace(0.05, 0.8, 2001)
    err = secant_square(t, breaks) - t**2
    assert np.all(err >= -1e-12)
    assert np.max(err) <= (breaks[1] - breaks[0]) ** 2 / 4 + 1e-12


def test_envelope_is_exact_at_grid_points():
    # the planner's flight: T on grid points, where the McCormick envelope collapses to t·v
    v = np.linspace(-1.5, 3.5, 101)
    for t in flight_grid(load_planner_config()):
        lo, hi = mccormick_bounds(v, np.full_like(v, t), -1.5, 3.5, t, t)
        np.testing.assert_allclose(lo, v * t, atol=1e-12)
        np.testing.assert_allclose(hi, v * t, atol=1e-12)


def test_flight_grid_spans_range_at_step():
    cfg = load_planner_config(overrides={"flight_time_step": 0.05})
    grid = flight_grid(cfg)
    assert grid[0] == cfg.flight_time[0] and grid[-1] == cfg.flight_time[1]
    assert np.allclose(np.diff(grid), 0.05)
