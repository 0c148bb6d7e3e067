"""kNN search against brute force."""

import numpy as np
import pytest

import arap_gs


def brute_force_knn(points, queries, k):
    d2 = ((queries[:, None, :].astype(np.float64) - points[None, :, :]) ** 2).sum(-1)
    order = np.lexsort((np.broadcast_to(np.arange(len(points)), d2.shape), d2), axis=1)[:, :k]
    return order, np.take_along_axis(d2, order, axis=1)


@pytest.mark.parametrize("n, m, k", [(1, 5, 1), (50, 40, 8), (2000, 500, 32), (3000, 1000, 9)])
def test_knn_equals_brute_force(n, m, k):
    rng = np.random.default_rng(n)
    points = rng.normal(size=(n, 3)).astype(np.float32)
    queries = rng.normal(size=(m, 3)).astype(np.float32)
    idx, d2 = arap_gs.knn(points, queries, k)
    ref_idx, ref_d2 = brute_force_knn(points, queries, k)
    np.testing.assert_allclose(d2, ref_d2, rtol=1e-5, atol=1e-6)
    # Indices agree wherever the distances are not tied within float precision.
    gaps = np.diff(np.concatenate([ref_d2, np.full((m, 1), np.inf)], axis=1), axis=1)
    distinct = (gaps > 1e-5) & np.concatenate([np.full((m, 1), True), gaps[:, :-1] > 1e-5], axis=1)
    assert (idx[distinct] == ref_idx[distinct]).all()
    assert (np.diff(d2, axis=1) >= 0).all(), "neighbours come in ascending distance"


def test_exact_ties_are_ordered_by_index_and_deterministic():
    # Points on a lattice, queried at lattice points: many exact ties.
    g = np.arange(4, dtype=np.float32)
    points = np.stack(np.meshgrid(g, g, g, indexing="ij"), -1).reshape(-1, 3)
    idx, d2 = arap_gs.knn(points, points, 7)
    _, ref_d2 = brute_force_knn(points, points, 7)
    np.testing.assert_array_equal(d2, ref_d2)
    tied = np.diff(d2, axis=1) == 0
    assert (np.diff(idx, axis=1)[tied] > 0).all(), "equal distances list the lower index first"
    again, _ = arap_gs.knn(points, points, 7)
    assert (again == idx).all()


def test_duplicate_points_and_self_queries():
    points = np.zeros((5, 3), np.float32)
    idx, d2 = arap_gs.knn(points, points[:2], 5)
    assert (idx == np.arange(5)).all() and (d2 == 0).all()


def test_knn_rejects_bad_arguments():
    p = np.zeros((4, 3), np.float32)
    with pytest.raises(ValueError, match=r"k must be in 1..4, got 5"):
        arap_gs.knn(p, p, 5)
    with pytest.raises(ValueError, match=r"k must be in 1..4, got 0"):
        arap_gs.knn(p, p, 0)
    with pytest.raises(ValueError, match=r"points: expected an array of shape \(N, 3\), got \(4, 2\)"):
        arap_gs.knn(np.zeros((4, 2)), p, 1)
    with pytest.raises(ValueError, match="needs at least one point"):
        arap_gs.knn(np.zeros((0, 3)), p, 1)
