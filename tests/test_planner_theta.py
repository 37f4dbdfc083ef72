"""planners.miqcp.theta: θ's parts lie end to end, and a round's θ sets exactly them."""

import numpy as np

from planners.miqcp.theta import START_SIZE, ThetaLayout

LAYOUT = ThetaLayout(n_points=7, n_segments=4, n_choices=3, n_jumps=2, n_flight=5, n_fractions=2)
PARTS = (
    "start",
    "hull_off",
    "exact_off",
    "kappa",
    "shrink",
    "start_segment",
    "segment_off",
    "flight_off",
    "flight_shift",
)


def test_parts_lie_end_to_end_and_fill_theta():
    stops = 0
    for name in PARTS:
        sl = LAYOUT.slice(name)
        assert sl.start == stops
        stops = sl.stop
    assert stops == LAYOUT.size == START_SIZE + 4 * 7 + 4 + 1 * 3 + 2 * 5 + 2 * (4 + 2)
    assert np.array_equal(LAYOUT.index("kappa"), np.arange(6 + 14, 6 + 21))


def test_a_rounds_theta_sets_its_levels_segments_and_flights():
    base = LAYOUT.at_start((0.1, 0.3), (0.5, -0.2), (0.0, 0.05), 2)
    assert base[:6].tolist() == [0.1, 0.3, 0.5, -0.2, 0.0, 0.05]
    assert base[LAYOUT.slice("start_segment")].tolist() == [0, 0, 1, 0]
    hull = np.array([0, 1, 1, 0, 1, 1, 1.0])
    exact = np.array([0, 0, 1, 0, 0, 0, 1.0])
    kappa, shrink = np.full(7, 0.9), np.full(7, 0.002)
    theta = LAYOUT.for_round(base, hull, exact, kappa, shrink, (1,), flights=np.array([3, 0]))
    assert np.array_equal(theta[LAYOUT.slice("hull_off")], 1 - hull)
    assert np.array_equal(theta[LAYOUT.slice("exact_off")], 1 - exact)
    assert np.array_equal(theta[LAYOUT.slice("kappa")], kappa)
    assert theta[LAYOUT.slice("segment_off")].tolist() == [1, 0, 1]
    off = theta[LAYOUT.slice("flight_off")].reshape(2, 5)
    assert off.tolist() == [[1, 1, 1, 0, 1], [0, 1, 1, 1, 1]]
    assert np.array_equal(theta[:6], base[:6]) and not np.shares_memory(theta, base)
    free = LAYOUT.for_round(base, hull, exact, kappa, shrink, (1,))
    assert not free[LAYOUT.slice("flight_off")].any()


def test_a_start_carries_the_flights_shift_and_fixed_flight_times_into_every_round():
    """A search with a flight model plans with θ's flight_shift and, after its first plan, at
    that plan's flight times: both come from the start's θ and no round drops them."""
    shift = np.arange(12.0).reshape(2, 6) / 100
    base = LAYOUT.at_start((0.1, 0.3), (0.5, -0.2), (0.0, 0.05), 2, shift, np.array([4, 1]))
    assert np.array_equal(LAYOUT.flight_shift(base), shift)
    levels = np.ones(7), np.zeros(7), np.ones(7), np.zeros(7)
    theta = LAYOUT.for_round(base, *levels, (1,))
    assert np.array_equal(LAYOUT.flight_shift(theta), shift)
    off = theta[LAYOUT.slice("flight_off")].reshape(2, 5)
    assert off.tolist() == [[1, 1, 1, 1, 0], [1, 0, 1, 1, 1]]
    repair = LAYOUT.for_round(base, *levels, (1,), flights=np.array([4, 1]))
    assert np.array_equal(repair[LAYOUT.slice("flight_off")], theta[LAYOUT.slice("flight_off")])


def test_a_split_rounds_halves_cover_the_first_flights_grid_once():
    theta = np.zeros(LAYOUT.size)
    low = LAYOUT.flights_only(theta, 2, above=False)[LAYOUT.slice("flight_off")][:5]
    high = LAYOUT.flights_only(theta, 2, above=True)[LAYOUT.slice("flight_off")][:5]
    assert low.tolist() == [0, 0, 0, 1, 1] and high.tolist() == [1, 1, 1, 0, 0]
