"""Backward pass through an orthographic camera against central finite differences of the float64
reference (tests/render_reference.py), as tests/test_render_backward.py does for the pinhole: every
element of small scenes, a sub-rectangle, and directional derivatives of a many-layer scene.

For an orthographic camera the Jacobian is constant and every Gaussian is seen along the camera's axis,
so moving a mean along that axis changes nothing but the depth order: its gradient there is zero."""

import numpy as np
import pytest

import arap_gs
import render_reference as ref
from test_render_backward import ATTRS, REL_TOL, check_every_element, gradients, linear_loss

# Oblique to the world axes; 1 world unit = 16.25 px, the scale of the pinhole tests' camera at z = 4.
CAMERA = ref.ortho_look_at((0.8, -0.6, 0.2), (0, 0, 4), (0, -1, 0), 40, 36, 16.25)


def world_point(cam, p_cam):
    return cam.R.T @ (np.asarray(p_cam, np.float64) - cam.t)


def small_scene(rng, sh_degree):
    """Six Gaussians in view of a 40x36 camera (3x3 tiles): one near the right edge, one whose centre
    lies outside the image but whose footprint reaches into it, one with a colour clamped at 0."""
    d = ref.random_scene(rng, 6, sh_degree, spread=0.6, log_scale=(-2.6, -1.6), opacity=(-1.5, 1.5))
    depth = np.linalg.norm(np.subtract((0, 0, 4), (0.8, -0.6, 0.2)))
    d["means"][4] = world_point(CAMERA, (0.95, 0.1, depth))     # u = 35.4
    d["means"][5] = world_point(CAMERA, (1.55, -0.2, depth))    # u = 45.2 > 40
    d["log_scales"][5] = (np.log(0.35), np.log(0.3), np.log(0.2))
    d["f_dc"][2] = (-2.5, 0.4, 0.6)  # red clamps at 0
    return ref.rounded(d)


@pytest.mark.parametrize("sh_degree", [0, 3])
def test_every_gradient_matches_finite_differences(sh_degree):
    rng = np.random.default_rng(200 + sh_degree)
    d = small_scene(rng, sh_degree)
    p = ref.project(d, CAMERA)
    assert p["ok"].all() and p["u"][5] > CAMERA.width
    check_every_element(d, CAMERA, (0.3, 0.6, 0.9), rng)


def test_gradients_of_a_sub_rectangle_match_finite_differences():
    rng = np.random.default_rng(207)
    d = small_scene(rng, 1)
    check_every_element(d, CAMERA, (0.0, 0.0, 0.0), rng, rect=(5, 9, 33, 30))


def test_moving_a_mean_along_the_view_axis_has_no_gradient():
    # A pinhole's means get gradient along its axis (depth scales the footprint and moves off-axis centres);
    # an orthographic camera's do not, so a leaked pinhole term (dJ/dz, 1/z in the centre) shows here. (A
    # leaked SH direction term would be perpendicular to the axis: the finite differences above catch it.)
    rng = np.random.default_rng(208)
    d = small_scene(rng, 3)
    w_rgb, w_alpha = rng.normal(size=(36, 40, 3)), rng.normal(size=(36, 40))
    got = gradients(d, CAMERA, (0.2, 0.2, 0.2), w_rgb, w_alpha)["means"].astype(np.float64)
    axis = CAMERA.R[2]
    assert np.abs(got).max() > 1.0
    assert np.abs(got @ axis).max() <= 1e-5 * np.abs(got).max()
    pinhole = ref.RefCamera(40, 36, 65.0, 65.0, 20.0, 18.0, CAMERA.R, CAMERA.t)
    along = gradients(d, pinhole, (0.2, 0.2, 0.2), w_rgb, w_alpha)["means"] @ pinhole.R[2]
    assert np.abs(along).max() > 0.1  # the same check on a pinhole does see a gradient


def directional_derivative(d, cam, bg, w_rgb, w_alpha, key, direction, signature):
    """Central difference of the reference's linear loss along ``direction`` of attribute ``key``, with
    a step small enough that no discrete decision changes."""
    step = 1e-6
    for _ in range(4):
        plus = {**d, key: d[key] + step * direction}
        minus = {**d, key: d[key] - step * direction}
        (lp, sp), (lm, sm) = (linear_loss(e, cam, bg, w_rgb, w_alpha) for e in (plus, minus))
        if sp == signature and sm == signature:
            return (lp - lm) / (2 * step)
        step /= 8
    raise AssertionError(f"{key}: a discrete decision flips within every step tried")


def test_many_layers_directional_derivatives():
    rng = np.random.default_rng(211)
    d = ref.rounded(ref.random_scene(rng, 40, 2, spread=0.5, log_scale=(-2.4, -1.6), opacity=(-1.0, 2.0)))
    cam = ref.ortho_look_at((0.5, 0.3, -0.4), (0, 0, 4), (0, -1, 0), 32, 32, 34.0)
    bg = (0.5, 0.2, 0.1)
    w_rgb, w_alpha = rng.normal(size=(32, 32, 3)), rng.normal(size=(32, 32))
    got = gradients(d, cam, bg, w_rgb, w_alpha)
    _, signature = linear_loss(d, cam, bg, w_rgb, w_alpha)
    assert ref.render(d, cam, bg)["alpha"].mean() > 0.8
    for key in ATTRS:
        assert got[key].shape == d[key].shape
        direction = rng.normal(size=d[key].shape)
        fd = directional_derivative(d, cam, bg, w_rgb, w_alpha, key, direction, signature)
        analytic = float((got[key].astype(np.float64) * direction).sum())
        assert abs(analytic - fd) <= REL_TOL * abs(fd), f"{key}: {analytic} vs finite difference {fd}"
