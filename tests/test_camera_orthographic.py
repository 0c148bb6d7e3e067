"""The orthographic flag of arap_gs.Camera: construction, attribute, repr, projection (u = fx x + cx,
v = fy y + cy, written here), resizing, rendering at another size, DAI's projection of world points,
and the intrinsics checks, which hold in both modes."""

import numpy as np
import pytest

import arap_gs
from test_render_conventions import rotation, single_gaussian

R = rotation((0.2, -1.0, 0.4), 50.0)
T = np.array([0.3, -0.2, 6.0])


def ortho(width=80, height=60, fx=12.0, fy=13.0, cx=41.5, cy=28.25, name="top"):
    return arap_gs.Camera(width, height, fx, fy, cx, cy, R, T, name, orthographic=True)


def test_cameras_are_perspective_unless_asked():
    cam = arap_gs.Camera(80, 60, 50.0, 50.0, 40.0, 30.0, R, T, "a")  # the positional arguments as before
    assert cam.orthographic is False
    assert "orthographic" not in repr(cam)
    o = ortho()
    assert o.orthographic is True and repr(o) == "<Camera 80x60 fx=12.000000 orthographic 'top'>"
    cam.orthographic = True
    assert cam.orthographic is True


def test_the_flag_is_a_keyword():
    with pytest.raises(TypeError):
        arap_gs.Camera(80, 60, 12.0, 13.0, 40.0, 30.0, R, T, "top", True)


def test_project_is_the_parallel_projection():
    points = np.random.default_rng(0).uniform(-3, 3, (50, 3))
    p_cam = points @ R.T + T
    o = ortho()
    want = np.c_[12.0 * p_cam[:, 0] + 41.5, 13.0 * p_cam[:, 1] + 28.25, p_cam[:, 2]]
    np.testing.assert_allclose(o.project(points), want, rtol=1e-13, atol=1e-12)
    # the same numbers as a pinhole divide by z
    pin = arap_gs.Camera(80, 60, 12.0, 13.0, 41.5, 28.25, R, T)
    np.testing.assert_allclose(pin.project(points)[:, 0], 12.0 * p_cam[:, 0] / p_cam[:, 2] + 41.5, rtol=1e-13)


def test_resizing_keeps_the_flag_and_scales_the_pixels_per_unit():
    small = arap_gs.resize_camera(ortho(), 40, 45)
    assert small.orthographic
    assert (small.fx, small.fy, small.cx, small.cy) == pytest.approx((6.0, 9.75, 20.75, 21.1875), rel=1e-12)
    point = np.array([[0.5, -0.4, 0.2]])
    np.testing.assert_allclose(small.project(point)[0, :2], ortho().project(point)[0, :2] * [0.5, 0.75], rtol=1e-12)


def test_rendering_at_another_size_renders_the_resized_orthographic_camera():
    cam = ortho()
    point = np.asarray(cam.R_wc).T @ (np.array([(20.5 - cam.cx) / cam.fx, (14.5 - cam.cy) / cam.fy, 4.0]) - T)
    scene = single_gaussian(point, sigma=0.15)
    out = arap_gs.render(scene, cam, width=160, height=120)
    np.testing.assert_array_equal(out["rgb"], arap_gs.render(scene, arap_gs.resize_camera(cam, 160, 120))["rgb"])
    assert np.unravel_index(out["alpha"].argmax(), (120, 160)) in {(29, 41), (29, 40), (28, 41), (28, 40)}


def test_dai_projects_world_points_through_orthographic_cameras():
    rng = np.random.default_rng(3)
    originals = [rng.random((60, 80, 3)).astype(np.float32) for _ in range(2)]
    edited = [rng.random((60, 80, 3)).astype(np.float32) for _ in range(2)]
    cams = [ortho(), ortho(fx=10.0, fy=10.0, cx=40.0, cy=30.0)]
    handles = np.array([[0.1, 0.0, 0.2], [-0.2, 0.1, 0.0]])
    targets = handles + [0.05, 0.0, 0.1]
    got = arap_gs.dai(originals, edited, handles, targets, cameras=cams)
    pixels = []
    for points in (handles, targets):
        p_cam = points @ R.T + T
        pixels.append([np.c_[c.fx * p_cam[:, 0] + c.cx, c.fy * p_cam[:, 1] + c.cy] for c in cams])
    assert got["dai"] == pytest.approx(arap_gs.dai(originals, edited, *pixels)["dai"], rel=1e-12)


@pytest.mark.parametrize("fx, fy", [(0.0, 1.0), (1.0, -2.0), (float("nan"), 1.0)])
def test_scales_must_be_positive_in_both_modes(fx, fy):
    for orthographic in (False, True):
        with pytest.raises(ValueError, match="Camera: fx and fy must be positive"):
            arap_gs.Camera(80, 60, fx, fy, 40.0, 30.0, orthographic=orthographic)
