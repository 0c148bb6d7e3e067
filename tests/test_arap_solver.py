"""The ARAP solver on explicit and kNN graphs: exactness, monotone energy, reuse of the factorisation."""

import numpy as np
import pytest

import arap_gs
from helpers import random_rotation


def grid_points(nx=12, ny=4, nz=4, spacing=0.1, seed=0):
    rng = np.random.default_rng(seed)
    g = np.stack(np.meshgrid(np.arange(nx), np.arange(ny), np.arange(nz), indexing="ij"), -1).reshape(-1, 3)
    return g * spacing + rng.normal(scale=0.01, size=g.shape)


def ends(points, axis=0, frac=0.15):
    lo, hi = points[:, axis].min(), points[:, axis].max()
    span = hi - lo
    return (np.flatnonzero(points[:, axis] < lo + frac * span), np.flatnonzero(points[:, axis] > hi - frac * span))


def bent_targets(points, left, right, angle=60.0):
    R = np.array([[np.cos(np.radians(angle)), -np.sin(np.radians(angle)), 0],
                  [np.sin(np.radians(angle)), np.cos(np.radians(angle)), 0], [0, 0, 1]])
    c = points[right].mean(0)
    return np.concatenate([points[left], (points[right] - c) @ R.T + c + [0, 0.3, 0]])


@pytest.mark.parametrize("fit", ["svd", "iterative"])
@pytest.mark.parametrize("weights", ["uniform", "gaussian"])
def test_energy_never_rises(fit, weights):
    p = grid_points()
    left, right = ends(p)
    s = arap_gs.ArapSolver.knn_graph(p, k=10, weights=weights)
    s.set_fixed(list(np.concatenate([left, right])))
    for start in ["rest", "harmonic"]:
        st = s.solve(bent_targets(p, left, right), iterations=30, tolerance=0.0, rotation_fit=fit, start=start)
        e = np.array([st["initial_energy"]] + st["energy"])
        assert len(st["energy"]) == 30
        assert (np.diff(e) <= 1e-12 * e[0]).all(), f"energy rose: {e}"
        assert e[-1] < 0.9 * e[0], "the iterations make progress"


def test_constraints_are_met_exactly_and_global_step_is_optimal():
    p = grid_points(8, 3, 3)
    left, right = ends(p)
    fixed = np.concatenate([left, right])
    s = arap_gs.ArapSolver.knn_graph(p, k=8, weights="gaussian")
    s.set_fixed(list(fixed))
    t = bent_targets(p, left, right)
    s.solve(t, iterations=400, tolerance=0.0, rotation_fit="svd")
    x = s.positions
    np.testing.assert_array_equal(x[fixed], t)
    # Independent check of both steps at the converged state: the rotations are the SVD optimum for
    # the positions (checked in test_energy_of_matches_the_definition's reference), and the free
    # positions minimise E for those rotations (dense normal equations built here from the edge list).
    edges, w = s.edges
    edges, w = np.array(edges), np.array(w)
    R = s.rotations
    n = len(p)
    L = np.zeros((n, n))
    b = np.zeros((n, 3))
    for (i, j), wij in zip(edges, w):
        L[i, i] += wij; L[j, j] += wij; L[i, j] -= wij; L[j, i] -= wij
        e = p[i] - p[j]
        b[i] += 0.5 * wij * (R[i] + R[j]) @ e
        b[j] -= 0.5 * wij * (R[i] + R[j]) @ e
    free = np.setdiff1d(np.arange(n), fixed)
    rhs = b[free] - L[np.ix_(free, fixed)] @ x[fixed]
    ref = np.linalg.solve(L[np.ix_(free, free)], rhs)
    np.testing.assert_allclose(x[free], ref, atol=1e-7)
    assert s.energy() == pytest.approx(s.energy_of(x), rel=1e-12), "rotations are optimal for the positions"


def test_a_common_rigid_motion_of_all_constraints_moves_everything_rigidly():
    rng = np.random.default_rng(4)
    p = grid_points()
    left, right = ends(p)
    fixed = np.concatenate([left, right])
    R = random_rotation(rng)
    t = np.array([0.3, -1.0, 2.0])
    s = arap_gs.ArapSolver.knn_graph(p, k=10)
    s.set_fixed(list(fixed))
    for fit in ["svd", "iterative"]:
        st = s.solve(p[fixed] @ R.T + t, iterations=16, rotation_fit=fit)
        np.testing.assert_allclose(s.positions, p @ R.T + t, atol=1e-9)
        np.testing.assert_allclose(s.rotations, np.broadcast_to(R, s.rotations.shape), atol=1e-9)
        assert st["energy"][-1] < 1e-15


def test_zero_displacement_is_the_identity():
    p = grid_points()
    s = arap_gs.ArapSolver.knn_graph(p, k=10)
    left, _ = ends(p)
    s.set_fixed(list(left))
    st = s.solve(p[left], iterations=16)
    np.testing.assert_allclose(s.positions, p, atol=1e-12)
    np.testing.assert_allclose(s.rotations, np.broadcast_to(np.eye(3), s.rotations.shape), atol=1e-15)
    assert st["iterations"] == 1 and st["energy"][-1] < 1e-20


def test_new_targets_for_the_same_nodes_reuse_the_factorisation():
    p = grid_points()
    left, right = ends(p)
    fixed = list(np.concatenate([left, right]))
    s = arap_gs.ArapSolver.knn_graph(p, k=10)
    assert s.set_fixed(fixed) is True
    assert s.set_fixed(fixed) is False
    s.solve(bent_targets(p, left, right, 30), iterations=50, tolerance=1e-12)
    s.solve(bent_targets(p, left, right, 45), iterations=50, tolerance=1e-12, start="previous")
    fresh = arap_gs.ArapSolver.knn_graph(p, k=10)
    fresh.set_fixed(fixed)
    fresh.solve(bent_targets(p, left, right, 45), iterations=50, tolerance=1e-12)
    # Both converge to the same local minimum.
    np.testing.assert_allclose(s.positions, fresh.positions, atol=1e-4)
    assert s.set_fixed(fixed[:-1]) is True


def test_explicit_graph_validation():
    p = np.zeros((3, 3))
    with pytest.raises(ValueError, match=r"edge 1 = \(1, 5\) has a node index outside 0..2"):
        arap_gs.ArapSolver(p, np.array([[0, 1], [1, 5]]), np.ones(2))
    with pytest.raises(ValueError, match="edge 0 is a self loop on node 1"):
        arap_gs.ArapSolver(p, np.array([[1, 1]]), np.ones(1))
    with pytest.raises(ValueError, match="weight of edge 0 must be finite and > 0"):
        arap_gs.ArapSolver(p, np.array([[0, 1]]), np.array([-1.0]))
    with pytest.raises(ValueError, match="duplicate edges"):
        arap_gs.ArapSolver(p, np.array([[0, 1], [1, 0]]), np.ones(2))
    with pytest.raises(ValueError, match=r"weights: expected an array of shape \(2,\), got \(3,\)"):
        arap_gs.ArapSolver(p, np.array([[0, 1], [1, 2]]), np.ones(3))


def test_a_piece_without_fixed_nodes_is_a_solver_error():
    p = np.array([[0, 0, 0], [1, 0, 0], [5, 0, 0], [6, 0, 0]], float)
    s = arap_gs.ArapSolver(p, np.array([[0, 1], [2, 3]]), np.ones(2))
    with pytest.raises(arap_gs.SolverError, match="a connected piece of 2 nodes .containing node 2. has no fixed node"):
        s.set_fixed([0])
    with pytest.raises(ValueError, match="node 0 is fixed twice"):
        s.set_fixed([0, 0, 2])
    s.set_fixed([0, 2])
    with pytest.raises(ValueError, match="1 targets for 2 fixed nodes"):
        s.solve(np.zeros((1, 3)))
    with pytest.raises(ValueError, match="target 0 is not finite"):
        s.solve(np.array([[np.nan, 0, 0], [5, 0, 0]]))


def test_energy_of_matches_the_definition():
    rng = np.random.default_rng(7)
    p = rng.normal(size=(30, 3))
    s = arap_gs.ArapSolver.knn_graph(p, k=5, weights="gaussian")
    edges, w = s.edges
    q = p + rng.normal(scale=0.05, size=p.shape)
    # Reference: optimal R_i by SVD, then the energy sum over both directions of every edge.
    nbrs = {i: [] for i in range(len(p))}
    for (i, j), wij in zip(edges, w):
        nbrs[i].append((j, wij)); nbrs[j].append((i, wij))
    total = 0.0
    for i, lst in nbrs.items():
        S = sum(wij * np.outer(p[i] - p[j], q[i] - q[j]) for j, wij in lst)
        U, _, Vt = np.linalg.svd(S)
        R = Vt.T @ U.T
        if np.linalg.det(R) < 0:
            U[:, -1] *= -1
            R = Vt.T @ U.T
        total += sum(wij * np.sum((q[i] - q[j] - R @ (p[i] - p[j])) ** 2) for j, wij in lst)
    assert s.energy_of(q) == pytest.approx(total, rel=1e-10)
