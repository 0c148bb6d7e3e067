"""Conventions and invariants of the renderer: pixel centres, empty scenes, rigid motions, rects,
subsets, determinism, workspace reuse, the GIL, and every validator's error."""

import importlib
import threading
import time

import numpy as np
import pytest

import arap_gs
import render_reference as ref
from arap_gs.native import core


def single_gaussian(point, sigma=0.02, colour=(1.0, 0.5, 0.25), logit=3.0):
    f_dc = (np.asarray(colour) - 0.5) / ref.SH_C0
    return arap_gs.scene_from_arrays([point], [f_dc], [logit], [[np.log(sigma)] * 3], [[1, 0, 0, 0]])


def rotation(axis, degrees):
    axis = np.asarray(axis, np.float64) / np.linalg.norm(axis)
    a = np.radians(degrees)
    K = np.array([[0, -axis[2], axis[1]], [axis[2], 0, -axis[0]], [-axis[1], axis[0], 0]])
    return np.eye(3) + np.sin(a) * K + (1 - np.cos(a)) * K @ K


def posed_camera(width=33, height=25):
    R = rotation((0.3, 1.0, -0.2), 35.0)
    centre = np.array([0.5, -1.0, 2.0])
    return arap_gs.Camera(width, height, 40.0, 42.0, 14.3, 11.6, R, -R @ centre)


def point_at_pixel(cam, u, v, z):
    """The world point that the pinhole formula u = fx x/z + cx, v = fy y/z + cy sends to (u, v)."""
    p_cam = np.array([(u - cam.cx) * z / cam.fx, (v - cam.cy) * z / cam.fy, z])
    return np.asarray(cam.R_wc).T @ (p_cam - np.asarray(cam.t_wc))


def test_isotropic_gaussian_lands_on_the_pinhole_pixel():
    cam = posed_camera()
    i, j = 20, 7
    point = point_at_pixel(cam, i + 0.5, j + 0.5, 5.0)
    np.testing.assert_allclose(cam.project(point[None])[0, :2], (i + 0.5, j + 0.5), atol=1e-9)
    alpha = arap_gs.render(single_gaussian(point), cam)["alpha"]
    assert np.unravel_index(alpha.argmax(), alpha.shape) == (j, i)
    np.testing.assert_allclose(alpha[j, i - 1], alpha[j, i + 1], rtol=1e-5)
    np.testing.assert_allclose(alpha[j - 1, i], alpha[j + 1, i], rtol=1e-5)
    # a quarter pixel to the right: same pixel, brighter right neighbour
    alpha = arap_gs.render(single_gaussian(point_at_pixel(cam, i + 0.75, j + 0.5, 5.0)), cam)["alpha"]
    assert np.unravel_index(alpha.argmax(), alpha.shape) == (j, i)
    assert alpha[j, i + 1] > alpha[j, i - 1]


def test_single_gaussian_colour_and_depth():
    cam = posed_camera()
    point = point_at_pixel(cam, 10.5, 12.5, 3.0)
    out = arap_gs.render(single_gaussian(point, colour=(0.9, 0.4, 0.1)), cam, background=(0, 0, 1), depth=True)
    a = out["alpha"][12, 10]
    np.testing.assert_allclose(a, 1 / (1 + np.exp(-3.0)), rtol=1e-5)  # centre: G = 1
    np.testing.assert_allclose(out["rgb"][12, 10], a * np.array([0.9, 0.4, 0.1]) + (1 - a) * np.array([0, 0, 1]),
                               rtol=1e-5)
    np.testing.assert_allclose(out["depth"][12, 10], 3.0, rtol=1e-6)
    assert out["depth"][0, 0] == 0 and out["alpha"][0, 0] == 0


@pytest.mark.parametrize("where", ["empty", "behind"])
def test_nothing_visible_renders_the_background(where):
    cam = posed_camera()
    if where == "empty":
        scene = arap_gs.Scene(0)
    else:
        scene = single_gaussian(point_at_pixel(cam, 10.5, 10.5, -2.0))
    bg = (0.25, 0.5, 0.75)
    r = arap_gs.Renderer()
    out = r.render(scene, cam, background=bg, depth=True)
    assert (out["rgb"] == np.array(bg, np.float32)).all()
    assert (out["alpha"] == 0).all() and (out["depth"] == 0).all()
    grads = r.backward(np.ones((25, 33, 3)))
    assert all((g == 0).all() for g in grads.values())
    assert grads["means"].shape == (scene.count, 3)


def quaternion_of(R):
    w = np.sqrt(max(0.0, 1 + np.trace(R))) / 2
    return np.array([w, (R[2, 1] - R[1, 2]) / (4 * w), (R[0, 2] - R[2, 0]) / (4 * w), (R[1, 0] - R[0, 1]) / (4 * w)])


def quaternion_product(a, b):
    w1, x1, y1, z1 = a
    w2, x2, y2, z2 = b.T
    return np.stack([w1 * w2 - x1 * x2 - y1 * y2 - z1 * z2, w1 * x2 + x1 * w2 + y1 * z2 - z1 * y2,
                     w1 * y2 - x1 * z2 + y1 * w2 + z1 * x2, w1 * z2 + x1 * y2 - y1 * x2 + z1 * w2], 1)


def rotate_scene_degree1(d, Q):
    """The scene moved by the rotation Q: means, orientations and SH band 1. Band 1 is
    C1 (-y s1 + z s2 - x s3) = C1 v.dir with v = (-s3, -s1, s2), so v rotates like a vector."""
    e = dict(d)
    e["means"] = d["means"] @ Q.T
    e["rotations"] = quaternion_product(quaternion_of(Q), d["rotations"])
    rest = d["f_rest"].reshape(-1, 3, 3).copy()
    v = np.stack([-rest[:, :, 2], -rest[:, :, 0], rest[:, :, 1]], -1) @ Q.T
    rest[:, :, 0], rest[:, :, 1], rest[:, :, 2] = -v[..., 1], v[..., 2], -v[..., 0]
    e["f_rest"] = rest.reshape(-1, 9)
    return e


def test_rotating_scene_and_camera_together_leaves_the_image_unchanged():
    # SH degree 1 with the band-1 rotation written here; degree 2-3 need the engine's SH rotation.
    rng = np.random.default_rng(21)
    d = ref.rounded(ref.random_scene(rng, 300, 1))
    d["f_rest"] *= 4  # strongly view-dependent, so a wrong SH rotation would show
    cam = ref.look_at((0.2, -0.3, 0.0), (0, 0, 4), (0, -1, 0), 48, 40, 60)
    Q = rotation((1.0, -0.5, 0.3), 70.0)
    moved = rotate_scene_degree1(d, Q)
    cam_moved = ref.RefCamera(cam.width, cam.height, cam.fx, cam.fy, cam.cx, cam.cy, cam.R @ Q.T, cam.t)
    a = arap_gs.render(ref.to_scene(arap_gs, d), cam.to_camera(arap_gs), depth=True)
    b = arap_gs.render(ref.to_scene(arap_gs, moved), cam_moved.to_camera(arap_gs), depth=True)
    # float32 rounding of the moved scene is all that differs; leave out decisions within 1e-4 of a threshold
    clear = ref.render(d, cam, record=True)["margin"] >= 1e-4
    assert clear.mean() > 0.99
    assert np.abs(a["rgb"] - b["rgb"]).max(-1)[clear].max() <= 1e-4
    assert np.abs(a["alpha"] - b["alpha"])[clear].max() <= 1e-4
    # without the SH rotation the colours differ: the test can tell
    unrotated_sh = {**moved, "f_rest": d["f_rest"]}
    c = arap_gs.render(ref.to_scene(arap_gs, unrotated_sh), cam_moved.to_camera(arap_gs))
    assert np.abs(a["rgb"] - c["rgb"]).max() > 0.05


def real_like_scene(n=3000, seed=5, degree=2):
    rng = np.random.default_rng(seed)
    return ref.to_scene(arap_gs, ref.random_scene(rng, n, degree, spread=1.0, log_scale=(-3.5, -2.0)))


CAM = ref.look_at((0.1, 0.0, 0.0), (0, 0, 4), (0, -1, 0), 71, 53, 55)


@pytest.mark.parametrize("rect", [(0, 0, 71, 53), (16, 16, 32, 32), (5, 3, 60, 41), (70, 52, 71, 53), (0, 17, 71, 18)])
def test_rect_render_equals_the_crop_of_the_full_render(rect):
    scene, cam = real_like_scene(), CAM.to_camera(arap_gs)
    full = arap_gs.render(scene, cam, background=(0.1, 0.2, 0.3), depth=True)
    part = arap_gs.render(scene, cam, background=(0.1, 0.2, 0.3), depth=True, rect=rect)
    x0, y0, x1, y1 = rect
    for key in ("rgb", "alpha", "depth"):
        np.testing.assert_array_equal(part[key], full[key][y0:y1, x0:x1])


def test_rect_backward_equals_full_backward_with_zero_weights_outside():
    scene, cam = real_like_scene(), CAM.to_camera(arap_gs)
    rng = np.random.default_rng(0)
    x0, y0, x1, y1 = 9, 20, 50, 44
    w = np.zeros((53, 71, 3), np.float32)
    w[y0:y1, x0:x1] = rng.normal(size=(y1 - y0, x1 - x0, 3))
    full = arap_gs.render_backward(scene, cam, w)
    part = arap_gs.render_backward(scene, cam, w[y0:y1, x0:x1], rect=(x0, y0, x1, y1))
    for key in full:
        np.testing.assert_allclose(part[key], full[key], rtol=1e-6, atol=1e-9)


def test_results_are_identical_for_any_thread_count():
    scene, cam = real_like_scene(), CAM.to_camera(arap_gs)
    w = np.random.default_rng(1).normal(size=(53, 71, 3)).astype(np.float32)
    results = []
    for threads in (1, 2, 3, 2):
        r = arap_gs.Renderer()
        img = r.render(scene, cam, depth=True, threads=threads)
        results.append((img, r.backward(w, w[..., 0])))
    for img, grads in results[1:]:
        for key in img:
            np.testing.assert_array_equal(img[key], results[0][0][key])
        for key in grads:
            np.testing.assert_array_equal(grads[key], results[0][1][key])


def test_subset_renders_those_gaussians_and_returns_their_gradients():
    scene, cam = real_like_scene(), CAM.to_camera(arap_gs)
    w = np.random.default_rng(2).normal(size=(53, 71, 3)).astype(np.float32)
    everything = np.random.default_rng(3).permutation(scene.count)
    r = arap_gs.Renderer()
    full = r.render(scene, cam)
    g_full = r.backward(w)
    permuted = r.render(scene, cam, subset=everything)
    g_perm = r.backward(w)
    np.testing.assert_array_equal(permuted["rgb"], full["rgb"])
    for key in g_full:
        np.testing.assert_array_equal(g_perm[key], g_full[key][everything])
    half = np.sort(everything[: scene.count // 2])
    only = arap_gs.scene_from_arrays(scene.means[half], scene.f_dc[half], scene.opacity[half],
                                     scene.log_scales[half], scene.rotations[half], scene.f_rest[half])
    np.testing.assert_array_equal(arap_gs.render(scene, cam, subset=half)["rgb"], arap_gs.render(only, cam)["rgb"])


def test_a_reused_renderer_gives_what_a_fresh_one_gives():
    small, big = real_like_scene(500, seed=1), real_like_scene(4000, seed=2, degree=3)
    cams = [CAM.to_camera(arap_gs), ref.look_at((0, 0, 0.5), (0, 0, 4), (0, -1, 0), 130, 90, 50).to_camera(arap_gs)]
    r = arap_gs.Renderer()
    for scene, cam in [(big, cams[1]), (small, cams[0]), (big, cams[0]), (small, cams[1])]:
        np.testing.assert_array_equal(r.render(scene, cam)["rgb"], arap_gs.render(scene, cam)["rgb"])


def test_non_finite_gaussians_are_skipped():
    d = ref.rounded(ref.random_scene(np.random.default_rng(4), 50, 0))
    cam = ref.look_at((0, 0, 0), (0, 0, 4), (0, -1, 0), 40, 30, 50).to_camera(arap_gs)
    clean = arap_gs.render(ref.to_scene(arap_gs, d), cam)["rgb"]
    bad = dict(d)
    n = len(d["means"])
    for key in ("means", "log_scales", "rotations", "opacity", "f_dc", "f_rest"):
        bad[key] = np.concatenate([d[key], np.repeat(d[key][:1], 4, axis=0)])
    bad["means"][n] = (np.nan, 0, 4)
    bad["log_scales"][n + 1] = (np.inf, -2, -2)
    bad["rotations"][n + 2] = 0
    bad["opacity"][n + 3] = np.nan
    np.testing.assert_array_equal(arap_gs.render(ref.to_scene(arap_gs, bad), cam)["rgb"], clean)


def test_scaled_camera_scales_the_intrinsics():
    cam = posed_camera(40, 30)
    half = arap_gs.scaled_camera(cam, width=20)
    assert (half.width, half.height) == (20, 15)
    np.testing.assert_allclose([half.fx, half.fy, half.cx, half.cy], [20.0, 21.0, 7.15, 5.8])
    np.testing.assert_array_equal(np.asarray(half.R_wc), np.asarray(cam.R_wc))
    out = arap_gs.render(single_gaussian(point_at_pixel(cam, 20.5, 14.5, 4.0)), cam, height=60)
    assert out["rgb"].shape == (60, 80, 3)
    assert np.unravel_index(out["alpha"].argmax(), (60, 80)) in {(29, 41), (29, 40), (28, 41), (28, 40)}


def test_module_and_function_are_both_callable():
    # importing the submodule may leave the package attribute `render` bound to the module; either way
    # arap_gs.render(scene, camera) must render
    module = importlib.import_module("arap_gs.render")
    scene, cam = single_gaussian((0, 0, 4)), CAM.to_camera(arap_gs)
    want = module.render(scene, cam)["rgb"]
    np.testing.assert_array_equal(module(scene, cam)["rgb"], want)
    np.testing.assert_array_equal(arap_gs.render(scene, cam)["rgb"], want)


def test_the_gil_is_released_while_rendering():
    scene = real_like_scene(200_000, seed=9, degree=0)
    cam = ref.look_at((0, 0, 0), (0, 0, 4), (0, -1, 0), 512, 512, 50).to_camera(arap_gs)
    renderer = arap_gs.Renderer()
    renderer.render(scene, cam, threads=1)  # warm the workspace
    done = threading.Event()
    worker = threading.Thread(target=lambda: (renderer.render(scene, cam, threads=1), done.set()))
    ticks = 0
    start = time.perf_counter()
    worker.start()
    while not done.is_set():
        ticks += 1
    worker.join()
    assert time.perf_counter() - start > 0.01
    assert ticks > 1000, "the main thread could not run while the render computed"


# --------------------------------------------------------------------------------------------------
# invalid input: ValueError naming the argument


def bad_camera(attr, value):
    cam = posed_camera()
    setattr(cam, attr, value)
    return cam


SCENE = single_gaussian((0, 0, 4))
GOOD = posed_camera()


@pytest.mark.parametrize("kwargs, camera, name", [
    ({}, bad_camera("width", 0), "camera"),
    ({}, bad_camera("height", -4), "camera"),
    ({}, bad_camera("fx", -1.0), "camera"),
    ({}, bad_camera("fy", float("nan")), "camera"),
    ({}, bad_camera("cx", float("inf")), "camera"),
    ({}, bad_camera("R_wc", 2 * np.eye(3)), "camera"),
    ({}, bad_camera("R_wc", np.diag([1.0, 1.0, -1.0])), "camera"),
    ({}, bad_camera("t_wc", np.array([0, np.nan, 0])), "camera"),
    ({}, "not a camera", "camera"),
    ({"rect": (0, 0, 34, 10)}, GOOD, "rect"),
    ({"rect": (5, 5, 5, 10)}, GOOD, "rect"),
    ({"rect": (-1, 0, 5, 5)}, GOOD, "rect"),
    ({"rect": (1, 2, 3)}, GOOD, "rect"),
    ({"rect": (0.5, 0, 3, 3)}, GOOD, "rect"),
    ({"background": (1, 2)}, GOOD, "background"),
    ({"background": (np.nan, 0, 0)}, GOOD, "background"),
    ({"background": "red"}, GOOD, "background"),
    ({"sh_degree": 4}, GOOD, "sh_degree"),
    ({"subset": [-1]}, GOOD, "subset"),
    ({"subset": [1]}, GOOD, "subset"),
    ({"subset": [[0]]}, GOOD, "subset"),
    ({"subset": [0.5]}, GOOD, "subset"),
    ({"width": 0}, GOOD, "width"),
    ({"height": -3}, GOOD, "height"),
    ({"threads": -1}, GOOD, "threads"),
])
def test_invalid_render_arguments_name_the_argument(kwargs, camera, name):
    with pytest.raises(ValueError, match=name):
        arap_gs.render(SCENE, camera, **kwargs)


def test_invalid_scene_is_named():
    with pytest.raises(ValueError, match="scene"):
        arap_gs.render({"means": np.zeros((1, 3))}, GOOD)


def test_invalid_backward_arguments_name_the_argument():
    r = arap_gs.Renderer()
    with pytest.raises(ValueError, match="backward"):
        r.backward(np.zeros((25, 33, 3)))
    r.render(SCENE, GOOD, rect=(2, 3, 12, 9))
    with pytest.raises(ValueError, match=r"v_rgb.*\(6, 10, 3\)"):
        r.backward(np.zeros((25, 33, 3)))
    with pytest.raises(ValueError, match="v_alpha"):
        r.backward(np.zeros((6, 10, 3)), np.zeros((6, 10, 1)))
    with pytest.raises(ValueError, match="v_rgb"):
        r.backward(np.array([["a"]]))
    assert r.backward(np.zeros((6, 10, 3)), np.zeros((6, 10)))["means"].shape == (1, 3)


def test_native_validators_name_the_argument():
    # the compiled module checks what it is given even without the Python layer's checks
    native = core().Renderer()
    for kwargs, name in [({"sh_degree": 5}, "sh_degree"), ({"threads": -2}, "threads"),
                         ({"background": [np.inf, 0, 0]}, "background"), ({"rect": [0, 0, 0, 0]}, "rect"),
                         ({"subset": np.array([7])}, "index"), ({"subset": np.zeros((1, 1), np.int64)}, "subset")]:
        with pytest.raises(ValueError, match=name):
            native.forward(SCENE, GOOD, **kwargs)
