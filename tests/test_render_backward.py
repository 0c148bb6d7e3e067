"""Backward pass against central finite differences of the float64 reference renderer.

The loss is linear in the images, L = sum(w_rgb * rgb) + sum(w_alpha * alpha) with random weights, so
dL/d(rgb) = w_rgb and dL/d(alpha) = w_alpha. The render is piecewise smooth: its discrete decisions
(alpha >= 1/255, the T stop, tile overlap, the colour clamp) make jumps. Every finite difference checks
that none of them changes between the two evaluations (the reference's decision signature), and
retries with a smaller step if one does, so each difference is of a smooth function. The reference is
evaluated at the float32-rounded scene the C++ renderer sees, in float64, so steps of 1e-6 are exact
enough.

Each check runs through a pinhole and through an orthographic camera (oblique to the world axes). For
an orthographic camera the Jacobian is constant and every Gaussian is seen along the camera's axis, so
moving a mean along that axis changes nothing but the depth order: its gradient there is zero.
"""

import numpy as np
import pytest

import arap_gs
import render_reference as ref

ATTRS = ["means", "log_scales", "rotations", "opacity", "f_dc", "f_rest"]
REL_TOL = 1e-3


def linear_loss(d, cam, bg, w_rgb, w_alpha, rect=None):
    r = ref.render(d, cam, bg, rect=rect, record=True)
    return float((r["rgb"] * w_rgb).sum() + (r["alpha"] * w_alpha).sum()), r["signature"]


def central_difference(d, key, index, cam, bg, w_rgb, w_alpha, base_signature, rect=None):
    step = 1e-6
    for _ in range(4):
        values = []
        for sign in (1, -1):
            e = {k: (v.copy() if isinstance(v, np.ndarray) else v) for k, v in d.items()}
            e[key][index] += sign * step
            loss, signature = linear_loss(e, cam, bg, w_rgb, w_alpha, rect)
            if signature != base_signature:
                break
            values.append(loss)
        if len(values) == 2:
            return (values[0] - values[1]) / (2 * step)
        step /= 8
    raise AssertionError(f"{key}{index}: a discrete decision flips within every step tried")


def assert_gradient_matches(name, got, want):
    """Relative error <= 1e-3 where the gradient is not tiny (>= 1e-3 of the attribute's largest);
    tiny entries must agree to 1e-6 of that largest value."""
    got, want = np.asarray(got, np.float64), np.asarray(want, np.float64)
    scale = np.abs(want).max()
    assert scale > 0, f"{name}: the loss does not depend on it; the test scene is wrong"
    big = np.abs(want) >= 1e-3 * scale
    rel = np.abs(got - want)[big] / np.abs(want)[big]
    assert rel.max() <= REL_TOL, f"{name}: relative error {rel.max():.3g} (got {got[big][rel.argmax()]}, " \
                                 f"finite difference {want[big][rel.argmax()]})"
    assert np.abs(got - want)[~big].max(initial=0) <= 1e-6 * scale, f"{name}: tiny entries disagree"


def gradients(d, cam, bg, w_rgb, w_alpha, rect=None):
    scene = ref.to_scene(arap_gs, d)
    r = arap_gs.Renderer()
    r.render(scene, cam.to_camera(arap_gs), background=bg, rect=rect)
    return r.backward(w_rgb.astype(np.float32), w_alpha.astype(np.float32))


def check_every_element(d, cam, bg, rng, rect=None):
    x0, y0, x1, y1 = rect if rect is not None else (0, 0, cam.width, cam.height)
    w_rgb = rng.normal(size=(y1 - y0, x1 - x0, 3))
    w_alpha = rng.normal(size=(y1 - y0, x1 - x0))
    got = gradients(d, cam, bg, w_rgb, w_alpha, rect)
    _, base_signature = linear_loss(d, cam, bg, w_rgb, w_alpha, rect)
    for key in ATTRS:
        assert got[key].shape == d[key].shape
        if d[key].size == 0:  # f_rest of a degree-0 scene
            continue
        want = np.zeros_like(d[key])
        for index in np.ndindex(*d[key].shape):
            want[index] = central_difference(d, key, index, cam, bg, w_rgb, w_alpha, base_signature, rect)
        assert_gradient_matches(key, got[key], want)


KINDS = ["pinhole", "orthographic"]
# 40x36 (3x3 tiles). The orthographic one is oblique to the world axes, at 1 world unit = 16.25 px: the
# scale of the pinhole at z = 4.
CAMERAS = {
    "pinhole": ref.look_at((0, 0, 0), (0, 0, 4), (0, -1, 0), 40, 36, 2 * np.degrees(np.arctan(0.4 / 1.3))),
    "orthographic": ref.ortho_look_at((0.8, -0.6, 0.2), (0, 0, 4), (0, -1, 0), 40, 36, 16.25),
}


def world_point(cam, p_cam):
    return cam.R.T @ (np.asarray(p_cam, np.float64) - cam.t)


def small_scene(kind, rng, sh_degree):
    """Six Gaussians in view of the kind's camera: one near the right edge, one whose centre lies
    outside the image (for the pinhole, beyond the 1.3 tan(fov/2) clamp) but whose footprint reaches
    into it, one with a colour clamped at 0."""
    d = ref.random_scene(rng, 6, sh_degree, spread=0.6, log_scale=(-2.6, -1.6), opacity=(-1.5, 1.5))
    if kind == "pinhole":
        d["means"][4] = (0.95, 0.1, 4.0)  # near the right edge
        d["means"][5] = (1.9, -0.2, 4.0)  # x/z = 0.475 > 1.3 * tan(fov/2) = 0.4
    else:
        cam, depth = CAMERAS[kind], np.linalg.norm(np.subtract((0, 0, 4), (0.8, -0.6, 0.2)))
        d["means"][4] = world_point(cam, (0.95, 0.1, depth))     # u = 35.4
        d["means"][5] = world_point(cam, (1.55, -0.2, depth))    # u = 45.2 > 40
    d["log_scales"][5] = (np.log(0.35), np.log(0.3), np.log(0.2))
    d["f_dc"][2] = (-2.5, 0.4, 0.6)  # red clamps at 0
    return ref.rounded(d)


@pytest.mark.parametrize("kind", KINDS)
@pytest.mark.parametrize("sh_degree", [0, 3])
def test_every_gradient_matches_finite_differences(kind, sh_degree):
    rng = np.random.default_rng({"pinhole": 100, "orthographic": 200}[kind] + sh_degree)
    cam = CAMERAS[kind]
    d = small_scene(kind, rng, sh_degree)
    p = ref.project(d, cam)
    assert p["ok"].all()
    if kind == "pinhole":
        assert abs(p["u"][5] - 0.5 * cam.width) / cam.fx > 1.3 * 0.5 * cam.width / cam.fx
    else:
        assert p["u"][5] > cam.width
    check_every_element(d, cam, (0.3, 0.6, 0.9), rng)


@pytest.mark.parametrize("kind", KINDS)
def test_gradients_of_a_sub_rectangle_match_finite_differences(kind):
    rng = np.random.default_rng({"pinhole": 7, "orthographic": 207}[kind])
    d = small_scene(kind, rng, 1)
    check_every_element(d, CAMERAS[kind], (0.0, 0.0, 0.0), rng, rect=(5, 9, 33, 30))


def test_moving_a_mean_along_the_orthographic_view_axis_has_no_gradient():
    # A pinhole's means get gradient along its axis (depth scales the footprint and moves off-axis centres);
    # an orthographic camera's do not, so a leaked pinhole term (dJ/dz, 1/z in the centre) shows here. (A
    # leaked SH direction term would be perpendicular to the axis: the finite differences above catch it.)
    rng = np.random.default_rng(208)
    d = small_scene("orthographic", rng, 3)
    cam = CAMERAS["orthographic"]
    w_rgb, w_alpha = rng.normal(size=(36, 40, 3)), rng.normal(size=(36, 40))
    got = gradients(d, cam, (0.2, 0.2, 0.2), w_rgb, w_alpha)["means"].astype(np.float64)
    axis = cam.R[2]
    assert np.abs(got).max() > 1.0
    assert np.abs(got @ axis).max() <= 1e-5 * np.abs(got).max()
    pinhole = ref.RefCamera(40, 36, 65.0, 65.0, 20.0, 18.0, cam.R, cam.t)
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


@pytest.mark.parametrize("kind", KINDS)
def test_many_layers_directional_derivatives(kind):
    # 40 overlapping Gaussians: long per-pixel lists, so the back-to-front recursion over the colour
    # behind each splat is exercised; one random direction per attribute.
    rng = np.random.default_rng({"pinhole": 11, "orthographic": 211}[kind])
    d = ref.rounded(ref.random_scene(rng, 40, 2, spread=0.5, log_scale=(-2.4, -1.6), opacity=(-1.0, 2.0)))
    if kind == "pinhole":
        cam = ref.look_at((0, 0, 0), (0, 0, 4), (0, -1, 0), 32, 32, 14)
    else:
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
