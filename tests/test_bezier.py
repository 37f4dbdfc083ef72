import numpy as np
from scipy.integrate import quad

from leg_env.bezier import (
    bernstein,
    evaluate,
    integrate,
    integration_matrix,
    phi_matrix,
)


def test_bernstein_partition_of_unity():
    s = np.linspace(0, 1, 11)
    np.testing.assert_allclose(bernstein(5, s).sum(-1), 1.0)


def test_integration_matches_numerical_quadrature(rng):
    T = 0.15
    a = rng.normal(0, 10, 6)
    x0 = 0.3
    c = integrate(a, T, x0)
    for t in np.linspace(0, T, 9):
        expected = x0 + quad(lambda u: evaluate(a, u, T), 0, t)[0]
        assert abs(evaluate(c, t, T) - expected) < 1e-10


def test_integration_matrix_and_phi_agree(rng):
    T, M = 0.15, 5
    a = rng.normal(size=M + 1)
    A, e = integration_matrix(M, T)
    c = A @ a + e * 1.5
    np.testing.assert_allclose(c, integrate(a, T, 1.5))
    # the paper's (1): (M+1)/T · Φ · c = [a; x0]
    np.testing.assert_allclose((M + 1) / T * phi_matrix(M, T) @ c, [*a, 1.5])


def test_double_integration_gives_position(rng):
    """GRF → velocity → position: a constant acceleration gives x0 + v0 t + a t²/2."""
    T = 0.2
    acc = np.full(6, 3.0)
    v = integrate(acc, T, 0.5)
    p = integrate(v, T, 0.1)
    t = 0.13
    assert abs(evaluate(p, t, T) - (0.1 + 0.5 * t + 1.5 * t * t)) < 1e-12
