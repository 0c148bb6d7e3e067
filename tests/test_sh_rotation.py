"""SH rotation: equivariance against an independent SH evaluator."""

import numpy as np
import pytest

import arap_gs
from helpers import quat_to_matrix, random_rotation, sh_colour


def random_dirs(rng, n):
    d = rng.normal(size=(n, 3))
    return d / np.linalg.norm(d, axis=1, keepdims=True)


@pytest.mark.parametrize("degree", [1, 2, 3])
def test_rotated_sh_seen_from_rotated_direction_matches_original(degree):
    rng = np.random.default_rng(degree)
    n = 200
    m = (degree + 1) ** 2 - 1
    f_dc = rng.normal(size=(n, 3)).astype(np.float32)
    f_rest = rng.normal(size=(n, 3 * m)).astype(np.float32)
    R = np.stack([random_rotation(rng) for _ in range(n)])
    rotated = arap_gs.rotate_sh(f_rest, R)
    for _ in range(5):
        d = random_dirs(rng, n)
        before = sh_colour(f_dc, f_rest, d, degree)
        after = sh_colour(f_dc, rotated, np.einsum("nij,nj->ni", R, d), degree)
        np.testing.assert_allclose(after, before, atol=1e-5)


def test_single_rotation_broadcasts_and_identity_is_exact():
    rng = np.random.default_rng(0)
    f_rest = rng.normal(size=(30, 45)).astype(np.float32)
    out = arap_gs.rotate_sh(f_rest, np.eye(3))
    np.testing.assert_allclose(out, f_rest, atol=1e-6)
    R = random_rotation(rng)
    np.testing.assert_array_equal(arap_gs.rotate_sh(f_rest, R), arap_gs.rotate_sh(f_rest, np.tile(R, (30, 1, 1))))


def test_rotations_compose():
    rng = np.random.default_rng(1)
    f_rest = rng.normal(size=(10, 45)).astype(np.float32)
    A, B = random_rotation(rng), random_rotation(rng)
    twice = arap_gs.rotate_sh(arap_gs.rotate_sh(f_rest, A), B)
    once = arap_gs.rotate_sh(f_rest, B @ A)
    np.testing.assert_allclose(twice, once, atol=2e-5)


def test_band_one_is_the_closed_form():
    # Band 1 in the 3DGS basis (-y, z, -x): s' = P R P^T s.
    rng = np.random.default_rng(2)
    R = random_rotation(rng)
    P = np.array([[0, -1, 0], [0, 0, 1], [-1, 0, 0]], dtype=float)
    s = rng.normal(size=(1, 9)).astype(np.float32)
    out = arap_gs.rotate_sh(s, R).reshape(3, 3)
    ref = (P @ R @ P.T @ s.reshape(3, 3).T).T
    np.testing.assert_allclose(out, ref, atol=1e-6)


def test_rotate_sh_rejects_bad_shapes():
    with pytest.raises(ValueError, match="expected 9, 24 or 45 columns"):
        arap_gs.rotate_sh(np.zeros((2, 10), np.float32), np.eye(3))
    with pytest.raises(ValueError, match=r"R: expected a \(3,3\) rotation or \(N,3,3\) rotations, got \(3, 3, 3\)"):
        arap_gs.rotate_sh(np.zeros((2, 9), np.float32), np.zeros((3, 3, 3)))


def test_quaternion_helper_is_a_rotation():
    R = quat_to_matrix(np.array([0.3, -1.0, 2.0, 0.5]))
    np.testing.assert_allclose(R @ R.T, np.eye(3), atol=1e-12)
    assert np.linalg.det(R) == pytest.approx(1.0)
