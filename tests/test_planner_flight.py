import numpy as np

from planners.miqcp.flight import mccormick_bounds, secant_square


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
