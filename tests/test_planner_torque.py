import numpy as np

from planners.miqcp import torque
from planners.miqcp.workspace import build_workspace, sample_cell


def test_bounding_matrices_dominate_and_are_small(robot):
    ws = build_workspace(robot, 0.3, 3, 5)
    xs = torque.solve_bounding_matrices(robot, ws)
    for x, cell in zip(xs, ws.cells):
        gs = torque.normalized_jacobians(robot, sample_cell(cell, 0), ws.slope_rad)
        simple = max(np.linalg.eigvalsh(g @ g.T).max() for g in gs)  # λ_max·I is feasible
        for g in gs:
            assert np.linalg.eigvalsh(x - g @ g.T).min() >= -1e-12
        assert np.trace(x) <= 2 * simple + 1e-9


def test_polygon_inside_ellipse(robot):
    ws = build_workspace(robot, 0.0, 3, 5)
    x = torque.solve_bounding_matrices(robot, ws)[0]
    c, c0 = torque.polygon_rows(x, 16)
    f = np.random.default_rng(1).uniform(-80, 80, (20000, 2))
    inside = np.all(f @ c.T <= c0, axis=1)
    assert np.all(np.einsum("ni,ij,nj->n", f[inside], x, f[inside]) <= 1 + 1e-9)


def test_cache_key_changes_with_inputs(robot, tmp_path, monkeypatch):
    monkeypatch.setenv("LEGJUMP_CACHE", str(tmp_path))
    ws = build_workspace(robot, 0.0, 3, 5)
    x1 = torque.bounding_matrices(robot, ws, 3, 5)
    assert len(list(tmp_path.glob("torque-*.npz"))) == 1
    np.testing.assert_array_equal(torque.bounding_matrices(robot, ws, 3, 5), x1)
    ws2 = build_workspace(robot, 0.2, 3, 5)
    torque.bounding_matrices(robot, ws2, 3, 5)
    assert len(list(tmp_path.glob("torque-*.npz"))) == 2
