"""The refinement's building blocks, each against an independent reference: masks (scipy),
the mask-guided merge, view cycles, the 3DGS loss (the metrics module's SSIM and its gradient),
and the gradients through the rasterizer autograd function (finite differences). The reduced-
resolution camera and the autograd function's chain rule are checked for a pinhole and for an
orthographic camera; tests/test_refine_ortho.py has what only orthographic cameras do."""

import numpy as np
import pytest
import scipy.ndimage

import arap_gs
from arap_gs.native import refine_core
from refine_scenes import object_on_ground

R = refine_core()


def _random_mask(h, w, density, seed):
    return np.random.default_rng(seed).random((h, w)) < density


# --- masks ----------------------------------------------------------------------------------------

@pytest.mark.parametrize("radius", [0, 1, 3, 7])
def test_dilation_equals_scipy_square_dilation(radius):
    mask = _random_mask(37, 53, 0.02, radius)
    mask[0, 0] = mask[-1, -1] = True  # corners exercise the borders
    expected = mask if radius == 0 else scipy.ndimage.binary_dilation(
        mask, structure=np.ones((2 * radius + 1, 2 * radius + 1), bool))
    np.testing.assert_array_equal(R.dilate_mask(mask, radius), expected)


def test_mask_rect_is_tile_aligned_and_covers_the_grown_mask():
    mask = np.zeros((100, 120), bool)
    mask[40:45, 50:53] = True
    x0, y0, x1, y1 = R.mask_rect(mask, 5)
    assert (x0, y0, x1, y1) == (32, 32, 64, 64)  # [45, 58) x [35, 50) widened to 16-pixel tiles
    assert R.mask_rect(mask, 200) == (0, 0, 120, 100)  # clipped to the image, last tile partial
    assert R.mask_rect(np.zeros((20, 20), bool), 3)[2] == 0  # empty


def test_footprint_mask_is_the_subset_alpha_threshold():
    scene = object_on_ground(600, 400)
    cam = arap_gs.look_at([2.0, -1.5, 1.2], [0, 0, 0.4], up=(0, 0, 1), width=80, height=64)
    rows = list(range(0, 600, 3))
    alpha = arap_gs.render(scene, cam, subset=np.array(rows))["alpha"]
    mask = R.footprint_mask(scene, rows, cam, 0.05)
    np.testing.assert_array_equal(mask, alpha > 0.05)
    assert 0 < mask.sum() < mask.size


# --- merge and view cycles ----------------------------------------------------------------------

def test_merge_takes_sr_inside_the_mask_and_gt_outside():
    rng = np.random.default_rng(3)
    h, w = 48, 64
    gt, old = rng.random((h, w, 3), np.float32), rng.random((h, w, 3), np.float32)
    mask = _random_mask(h, w, 0.4, 4)
    rect = (16, 16, 48, 48)
    sr = rng.random((40, 40, 3), np.float32)  # covers the rect from pixel (12, 10)
    merged = R.merge_supervision(old, gt, mask, sr, 12, 10, rect)
    inside = np.zeros((h, w), bool)
    inside[16:48, 16:48] = True
    np.testing.assert_array_equal(merged[~inside], old[~inside])  # outside the rect: untouched
    m = mask & inside
    np.testing.assert_array_equal(merged[inside & ~mask], gt[inside & ~mask])
    ys, xs = np.nonzero(m)
    np.testing.assert_array_equal(merged[ys, xs], sr[ys - 10, xs - 12])


def test_merge_rejects_an_sr_that_does_not_cover_the_rect():
    z = np.zeros((32, 32, 3), np.float32)
    with pytest.raises(ValueError, match="inside sr"):
        R.merge_supervision(z, z, np.ones((32, 32), bool), np.zeros((8, 8, 3), np.float32), 0, 0, (0, 0, 16, 16))


def test_view_cycle_visits_every_view_equally_often():
    views = [2, 5, 7, 11, 13]
    draws = R.view_cycle(views, 42, 2, 50)
    assert all(len(d) == 2 and d[0] != d[1] for d in draws)
    flat = [v for d in draws for v in d]
    counts = {v: flat.count(v) for v in views}
    assert set(counts) == set(views) and max(counts.values()) - min(counts.values()) <= 1
    singles = [d[0] for d in R.view_cycle(views, 42, 1, 10)]
    assert sorted(singles[:5]) == views and sorted(singles[5:]) == views  # passes are permutations
    assert R.view_cycle(views, 42, 1, 10) == R.view_cycle(views, 42, 1, 10)
    assert R.view_cycle(views, 42, 1, 10) != R.view_cycle(views, 43, 1, 10)


KINDS = ["pinhole", "orthographic"]


@pytest.mark.parametrize("kind", KINDS)
def test_downscaled_camera_maps_pixel_blocks(kind):
    if kind == "pinhole":
        cam = arap_gs.look_at([2.0, -1.5, 1.2], [0, 0, 0.4], up=(0, 0, 1), width=101, height=64)
    else:
        cam = arap_gs.Camera(101, 64, 30.0, 31.0, 50.2, 31.7, np.eye(3), [0.1, 0.0, 5.0], orthographic=True)
    low = R.downscaled_camera(cam, 2)
    assert low.orthographic == (kind == "orthographic")  # the reduced-resolution camera keeps its kind
    assert (low.width, low.height) == (51, 32)
    p = np.array([[0.1, 0.2, 0.3], [-0.4, 0.1, 0.9]])
    np.testing.assert_allclose(2 * low.project(p)[:, :2], cam.project(p)[:, :2], rtol=1e-12)


# --- loss ---------------------------------------------------------------------------------------

def test_ssim_matches_the_metrics_module():
    rng = np.random.default_rng(5)
    a = rng.random((30, 41, 3)).astype(np.float32)
    b = np.clip(a + rng.normal(0, 0.1, a.shape), 0, 1).astype(np.float32)
    assert R.ssim(a, b) == pytest.approx(arap_gs.ssim(a, b), abs=2e-6)
    assert R.ssim(a, a) == pytest.approx(1.0, abs=1e-6)


def test_photometric_loss_and_gradient():
    rng = np.random.default_rng(6)
    render = rng.random((24, 31, 3)).astype(np.float32)
    target = rng.random((24, 31, 3)).astype(np.float32)
    loss, grad = R.photometric_loss(render, target, 0.2)
    s, ds = arap_gs.ssim_backward(render, target)
    assert loss == pytest.approx(0.8 * np.abs(render - target).mean() + 0.2 * (1 - s), rel=1e-5)
    expected = 0.8 * np.sign(render - target) / render.size - 0.2 * ds
    np.testing.assert_allclose(grad, expected, rtol=1e-3, atol=1e-9)


# --- gradients through the rasterizer -------------------------------------------------------------

def _tiny_scene():
    rng = np.random.default_rng(8)
    n = 12
    means = np.c_[rng.uniform(-0.4, 0.4, (n, 2)), rng.uniform(-0.2, 0.2, n)].astype(np.float32)
    return arap_gs.scene_from_arrays(
        means=means, f_dc=rng.normal(0, 1, (n, 3)).astype(np.float32),
        opacity=rng.normal(0, 1, n).astype(np.float32),
        log_scales=np.log(rng.uniform(0.05, 0.15, (n, 3))).astype(np.float32),
        rotations=rng.normal(0, 1, (n, 4)).astype(np.float32),
        f_rest=rng.normal(0, 0.3, (n, 9)).astype(np.float32))


def _step_inputs(kind="pinhole"):
    scene = _tiny_scene()
    if kind == "pinhole":
        cam = arap_gs.look_at([0.3, -0.2, 2.5], [0, 0, 0], up=(0, 1, 0), width=40, height=36, fov_x_deg=40)
    else:
        cam = arap_gs.Camera(40, 36, 40.0, 40.0, 20.0, 18.0, np.eye(3), [0.05, -0.1, 3.0], orthographic=True)
    rows = [1, 4, 5, 9]
    rect = (0, 16, 32, 36)
    target = np.random.default_rng(9).random((20, 32, 3)).astype(np.float32)
    return scene, cam, rows, rect, target


BACKGROUND = (0.1, 0.2, 0.3)


@pytest.mark.parametrize("kind", KINDS)
def test_refinement_gradients_are_the_chain_rule_through_the_renderer(kind):
    """Rows optimised, the others fixed, over a rect: the autograd function must route
    dL/d(render) through the rasterizer's backward to exactly the optimised rows."""
    scene, cam, rows, rect, target = _step_inputs(kind)
    loss, grads = R.refinement_loss_gradients(scene, rows, cam, target, rect, 0.2, BACKGROUND)
    assert grads["means"].shape == (4, 3) and grads["f_rest"].shape == (4, 9) and grads["opacity"].shape == (4,)
    render = arap_gs.render(scene, cam, background=BACKGROUND, rect=rect)["rgb"]
    expected_loss, v_rgb = R.photometric_loss(render, target, 0.2)
    assert loss == pytest.approx(expected_loss, rel=1e-6)
    full = arap_gs.render_backward(scene, cam, v_rgb, background=BACKGROUND, rect=rect)
    for name, g in grads.items():
        np.testing.assert_allclose(g, full[name][rows], rtol=1e-4, atol=1e-8, err_msg=name)
    assert np.abs(grads["means"]).max() > 0 and np.abs(grads["f_dc"]).max() > 0


def test_refinement_gradients_of_colour_and_opacity_match_finite_differences():
    """Colour and opacity enter the render smoothly (the geometry crosses the rasterizer's alpha and
    extent cut-offs, which makes finite differences of positions meaningless at this size)."""
    scene, cam, rows, rect, target = _step_inputs()
    _, grads = R.refinement_loss_gradients(scene, rows, cam, target, rect, 0.2, BACKGROUND)
    checked = 0
    # eps: large against the float32 loss's resolution, small against the kinks of L1 and the clamp
    for name, eps in [("f_dc", 3e-3), ("f_rest", 3e-3), ("opacity", 3e-3)]:
        base = getattr(scene, name).copy()
        g = grads[name].reshape(len(rows), -1)
        for i, row in enumerate(rows):
            for k in range(g.shape[1]):
                if abs(g[i, k]) < 1e-4:
                    continue
                values = []
                for sign in (1, -1):
                    changed = base.copy().reshape(scene.count, -1)
                    changed[row, k] += sign * eps
                    setattr(scene, name, changed.reshape(base.shape))
                    values.append(R.refinement_loss_gradients(scene, rows, cam, target, rect, 0.2, BACKGROUND)[0])
                setattr(scene, name, base)
                numeric = (values[0] - values[1]) / (2 * eps)
                assert g[i, k] == pytest.approx(numeric, rel=0.05, abs=2e-5), (name, row, k)
                checked += 1
    assert checked >= 20


def test_moved_mask_is_the_rule_written_out():
    """The engine's moved rows (what refine() trains, and moved_mask reports) against the rule in numpy:
    centre moved by more than the threshold, default 1e-3 of the original's bounding-box diagonal."""
    rng = np.random.default_rng(3)
    n = 500
    means = rng.uniform(-1, 1, size=(n, 3)).astype(np.float32)
    original = arap_gs.scene_from_arrays(means, np.zeros((n, 3)), np.zeros(n), np.full((n, 3), -3.0),
                                         np.tile([1.0, 0, 0, 0], (n, 1)))
    deformed = original.copy()
    shift = np.zeros((n, 3), np.float32)
    shift[:, 0] = rng.choice([0.0, 1e-4, 2e-3, 0.3], size=n)  # diagonal ~3.46: default threshold ~3.5e-3
    deformed.means = means + shift
    m = original.means.astype(np.float64)
    moved_by = np.linalg.norm(deformed.means.astype(np.float64) - m, axis=1)
    default = 1e-3 * np.linalg.norm(m.max(axis=0) - m.min(axis=0))
    np.testing.assert_array_equal(arap_gs.moved_mask(deformed, original), moved_by > default)
    np.testing.assert_array_equal(arap_gs.moved_mask(deformed, original, threshold=-5), moved_by > default)
    np.testing.assert_array_equal(arap_gs.moved_mask(deformed, original, threshold=1e-3), moved_by > 1e-3)
    assert 0 < arap_gs.moved_mask(deformed, original).sum() < n
