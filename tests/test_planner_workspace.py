import math

import numpy as np
import pytest

from leg_env.robot import in_workspace
from planners.miqcp.workspace import build_workspace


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
