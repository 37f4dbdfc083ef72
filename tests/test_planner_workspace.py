import math

import numpy as np
import pytest

from leg_env.robot import in_workspace, knee_disc
from planners.miqcp.workspace import boundary_rows, build_workspace


@pytest.mark.parametrize("slope_deg", [0.0, 20.0, 36.87, -15.0])
def test_cells_inside_omega_and_cover_most(robot, slope_deg):
    ws = build_workspace(robot, math.radians(slope_deg), 3, 5)
    pts = np.random.default_rng(0).uniform(-0.4, 0.4, (100_000, 2))
    in_cells = np.zeros(len(pts), bool)
    for c in ws.cells:
        in_cells |= c.contains(pts)
    in_omega = in_workspace(robot, pts, math.radians(slope_deg))
    assert not np.any(in_cells & ~in_omega)
    assert in_cells.sum() / in_omega.sum() >= 0.9  # stated coverage: 90 % of Ω at 3 x 5
    for c in ws.cells:  # hull rows contain every cell vertex
        assert np.all(c.vertices @ ws.hull_a.T - ws.hull_b <= 1e-9)


@pytest.mark.parametrize("slope_deg", [0.0, 20.0])
def test_boundary_rows_cut_off_exactly_the_points_outside_omega(robot, slope_deg):
    """Rows of Ω's boundary (the refinement's rows for candidates): none inside Ω; outside,
    rows the point violates, and for the knee disc (3b) a tangent half-plane that keeps every
    point meeting it the inset clear of the disc."""
    slope = math.radians(slope_deg)
    rng = np.random.default_rng(2)
    pts = rng.uniform(-0.4, 0.4, size=(600, 2))
    inside = in_workspace(robot, pts, slope)
    assert 50 < inside.sum() < 550
    for p, ok in zip(pts, inside, strict=True):
        a, b = boundary_rows(robot, slope, p, 0.002)
        assert (len(b) == 0) == ok
        if not ok:
            assert np.any(a @ p > b)
    centre, radius = knee_disc(robot, slope)
    p = centre + np.array([0.02, radius - 0.03])  # 3 cm inside the knee disc
    a, b = boundary_rows(robot, slope, p, 0.002)
    q = rng.uniform(-0.5, 0.5, size=(4000, 2))
    q = q[np.all(q @ a.T <= b, axis=1)]
    assert len(q) > 100
    assert np.linalg.norm(q - centre, axis=1).min() >= radius + 0.002 - 1e-12
