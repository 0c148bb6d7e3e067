"""The adaptive interpolation (native/deform/stretch_blend.*): the affine part only where the solved
deformation stretches or compresses, the rigid blend elsewhere, SH always turned by the rigid blend's
rotation. Compared with the rigid and affine modes of the same solve, which are independent paths."""

import numpy as np

import arap_gs
from helpers import bar_scene, covariances
from test_deform import bend_recipe


def stretch_recipe(interpolation, pull=0.5):
    """A bar of length 2 along x: both end balls held rigid and pulled apart by `pull` each."""
    return {"nodes": 1500, "interpolation": interpolation, "handles": [
        {"kind": "drag", "center": [-0.9, 0, 0], "radius": 0.2, "translate": [-pull, 0, 0]},
        {"kind": "drag", "center": [0.9, 0, 0], "radius": 0.2, "translate": [pull, 0, 0]}]}


def deform_modes(scene, make_recipe):
    return {mode: arap_gs.deform(scene, make_recipe(mode))[0] for mode in ("rigid", "affine", "adaptive")}


def test_a_stretched_middle_stretches_as_affine_does_and_the_rigid_ends_stay_rigid():
    scene = bar_scene(4000, length=2.0)
    out = deform_modes(scene, stretch_recipe)
    middle = np.abs(scene.means[:, 0]) < 0.3
    ends = np.abs(scene.means[:, 0]) > 0.97  # inside the handles' balls, far from the stretch
    along = {m: np.sqrt(covariances(s)[middle, 0, 0] / covariances(scene)[middle, 0, 0]) for m, s in out.items()}
    gap = np.ptp(out["adaptive"].means[middle, 0]) / np.ptp(scene.means[middle, 0])
    # The bar is stretched 1.5x: the middle's Gaussians grow along it by the spacing's growth (as affine).
    assert 1.3 < np.median(along["adaptive"]) and abs(np.median(along["adaptive"]) - gap) < 0.1, (along, gap)
    assert abs(np.median(along["adaptive"]) - np.median(along["affine"])) < 0.05
    np.testing.assert_allclose(along["rigid"], 1.0, atol=1e-6)
    # Across the bar nothing is stretched: no Gaussian widens by more than affine lets it.
    across = covariances(out["adaptive"])[middle, 1, 1] / covariances(scene)[middle, 1, 1]
    assert np.abs(across - 1).max() < 0.2
    # Inside the rigidly moved ends every node is unstretched: exactly the rigid mode's result.
    for field in ("means", "rotations", "log_scales", "f_rest"):
        np.testing.assert_array_equal(getattr(out["adaptive"], field)[ends], getattr(out["rigid"], field)[ends],
                                      err_msg=field)


def test_sh_turn_with_the_rigid_rotation_everywhere_even_where_the_gaussians_stretch():
    scene = bar_scene(4000, length=2.0, degree=3)
    out = deform_modes(scene, lambda mode: dict(bend_recipe(scene, degrees=70.0, nodes=1500), interpolation=mode))
    np.testing.assert_array_equal(out["adaptive"].f_rest, out["rigid"].f_rest)
    stretched = np.abs(out["adaptive"].log_scales - scene.log_scales).max(axis=1) > 1e-3
    assert stretched.any(), "the bend stretches the bar's outer side"
    assert not stretched.all(), "and leaves the anchored end rigid"


def test_a_small_bend_that_stretches_nothing_is_the_rigid_mode_bit_for_bit():
    # Below the stretch range's start (5 %) no node takes any affine part.
    scene = bar_scene(3000, length=2.0)
    out = deform_modes(scene, lambda mode: dict(bend_recipe(scene, degrees=2.0, nodes=1000), interpolation=mode))
    for field in ("means", "rotations", "log_scales", "f_rest"):
        np.testing.assert_array_equal(getattr(out["adaptive"], field), getattr(out["rigid"], field), err_msg=field)
    assert np.abs(out["affine"].means - out["rigid"].means).max() > 0, "affine is a different path"


def test_compression_shrinks_the_gaussians_along_the_squeeze():
    scene = bar_scene(4000, length=2.0)
    out = deform_modes(scene, lambda mode: stretch_recipe(mode, pull=-0.3))
    middle = np.abs(scene.means[:, 0]) < 0.2
    along = np.sqrt(covariances(out["adaptive"])[middle, 0, 0] / covariances(scene)[middle, 0, 0])
    gap = np.ptp(out["adaptive"].means[middle, 0]) / np.ptp(scene.means[middle, 0])
    assert np.median(along) < 0.85 and abs(np.median(along) - gap) < 0.1, (np.median(along), gap)
