"""Deformer.transform_points: arbitrary points (a mesh, a camera) follow a splat edit exactly as a
Gaussian at their place follows it."""

import numpy as np
import pytest

import arap_gs
from helpers import bar_scene, random_rotation, random_scene
from test_deform import bend_recipe, rigid_recipe


@pytest.mark.parametrize("interpolation", ["paper", "rigid", "affine", "adaptive"])
def test_points_at_the_gaussians_move_as_the_gaussians_do(interpolation):
    scene = bar_scene(4000)
    d = arap_gs.Deformer(scene, bend_recipe(scene, interpolation=interpolation))
    d.solve()
    out = scene.copy()
    d.apply(out)
    moved = d.transform_points(scene.means.astype(np.float64))
    # apply computes in double and stores float32: the same point in double agrees to that rounding.
    np.testing.assert_allclose(moved, out.means, rtol=0, atol=2e-6)
    assert np.abs(moved - scene.means).max() > 0.3, "the bend moves the tip"


def test_points_between_gaussians_follow_a_rigid_motion_of_the_whole_scene():
    # An independent reference: when every handle moves rigidly, the solution is that motion, so any
    # point in the scene (not only the Gaussians' centres) must move by it.
    rng = np.random.default_rng(3)
    scene = random_scene(3000, degree=1, seed=3)
    R, t = random_rotation(rng), np.array([0.3, -0.7, 0.2])
    d = arap_gs.Deformer(scene, rigid_recipe(scene, R, t))
    d.solve()
    lo, hi = scene.means.min(0), scene.means.max(0)
    points = rng.uniform(lo, hi, size=(5000, 3))
    np.testing.assert_allclose(d.transform_points(points), points @ R.T + t, atol=1e-9)


def test_points_outside_the_region_keep_their_place_bit_for_bit():
    scene = bar_scene(4000)
    recipe = {"nodes": 1000, "region": {"box_min": [0.0, -1, -1], "box_max": [1.5, 1, 1]}, "handles": [
        {"kind": "anchor", "center": [0.1, 0, 0], "radius": 0.15},
        {"kind": "drag", "center": [0.9, 0, 0], "radius": 0.15, "translate": [0, 0.3, 0]}]}
    d = arap_gs.Deformer(scene, recipe)
    d.solve()
    rng = np.random.default_rng(4)
    points = np.column_stack([rng.uniform(-1.2, 1.2, 4000), rng.uniform(-0.1, 0.1, (4000, 2))])
    moved = d.transform_points(points)
    outside = points[:, 0] < 0.0
    assert moved[outside].tobytes() == points[outside].tobytes()
    tip = points[:, 0] > 0.85
    np.testing.assert_allclose(moved[tip] - points[tip], np.broadcast_to([0, 0.3, 0], (tip.sum(), 3)), atol=0.02)


def test_before_a_solve_points_stay_and_the_input_is_not_modified():
    scene = bar_scene(2000)
    d = arap_gs.Deformer(scene, bend_recipe(scene))
    points = np.ascontiguousarray(scene.means[::7], dtype=np.float64)
    before = points.copy()
    np.testing.assert_allclose(d.transform_points(points), points, atol=1e-12)
    d.solve()
    d.transform_points(points)
    assert points.tobytes() == before.tobytes()
    assert d.transform_points(np.zeros((0, 3))).shape == (0, 3)


@pytest.mark.parametrize("points, message", [
    (np.zeros((4, 2)), r"points must be an \(n, 3\) array"),
    (np.zeros(3), r"points must be an \(n, 3\) array"),
    (np.array([[0.0, np.nan, 0.0]]), "points row 0 is NaN or Inf"),
])
def test_bad_points_are_refused_with_the_argument_named(points, message):
    scene = bar_scene(2000)
    d = arap_gs.Deformer(scene, bend_recipe(scene))
    d.solve()
    with pytest.raises(ValueError, match=message):
        d.transform_points(points)
