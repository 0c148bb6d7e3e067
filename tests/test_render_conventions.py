"""Conventions and invariants of the renderer: pixel centres, empty scenes, rigid motions, rects,
subsets, determinism, workspace reuse, the GIL, and every validator's error.

The pixel-centre rule, the colour and depth of one Gaussian, rect = crop and the camera's scale
checks run through a pinhole and through an orthographic camera (the projections u = fx x/z + cx and
u = fx x + cx are written here); what only an orthographic camera does is in
tests/test_render_ortho_conventions.py."""

import importlib
import threading
import time

import numpy as np
import pytest

import arap_gs
import render_reference as ref
from arap_gs.native import core
from conftest import data_file


def single_gaussian(point, sigma=0.02, colour=(1.0, 0.5, 0.25), logit=3.0):
    f_dc = (np.asarray(colour) - 0.5) / ref.SH_C0
    return arap_gs.scene_from_arrays([point], [f_dc], [logit], [[np.log(sigma)] * 3], [[1, 0, 0, 0]])


def rotation(axis, degrees):
    axis = np.asarray(axis, np.float64) / np.linalg.norm(axis)
    a = np.radians(degrees)
    K = np.array([[0, -axis[2], axis[1]], [axis[2], 0, -axis[0]], [-axis[1], axis[0], 0]])
    return np.eye(3) + np.sin(a) * K + (1 - np.cos(a)) * K @ K


KINDS = ["pinhole", "orthographic"]
# Focal lengths in pixels (pinhole), or pixels per world unit (orthographic); principal point off centre.
SCALES = {"pinhole": (40.0, 42.0), "orthographic": (8.0, 8.4)}
CX, CY = 14.3, 11.6


def posed_camera(width=33, height=25, kind="pinhole", fx=None, fy=None):
    R = rotation((0.3, 1.0, -0.2), 35.0)
    centre = np.array([0.5, -1.0, 2.0])
    fx = SCALES[kind][0] if fx is None else fx
    fy = SCALES[kind][1] if fy is None else fy
    return arap_gs.Camera(width, height, fx, fy, CX, CY, R, -R @ centre, orthographic=kind == "orthographic")


def point_at_pixel(cam, u, v, z):
    """The world point at camera depth z that the camera's formula sends to (u, v): u = fx x/z + cx,
    v = fy y/z + cy for a pinhole, u = fx x + cx, v = fy y + cy for an orthographic camera."""
    scale = 1.0 if cam.orthographic else z
    p_cam = np.array([(u - cam.cx) * scale / cam.fx, (v - cam.cy) * scale / cam.fy, z])
    return np.asarray(cam.R_wc).T @ (p_cam - np.asarray(cam.t_wc))


def brightest(image):
    return np.unravel_index(image.argmax(), image.shape)


@pytest.mark.parametrize("kind, z, sigma", [("pinhole", 5.0, 0.02), ("orthographic", 0.5, 0.1),
                                            ("orthographic", 5.0, 0.1), ("orthographic", 12.0, 0.1)])
def test_isotropic_gaussian_lands_on_its_pixel(kind, z, sigma):
    cam = posed_camera(kind=kind)
    i, j = 20, 7
    point = point_at_pixel(cam, i + 0.5, j + 0.5, z)
    np.testing.assert_allclose(cam.project(point[None])[0], (i + 0.5, j + 0.5, z), atol=1e-9)
    alpha = arap_gs.render(single_gaussian(point, sigma=sigma), cam)["alpha"]
    assert brightest(alpha) == (j, i)
    np.testing.assert_allclose(alpha[j, i - 1], alpha[j, i + 1], rtol=1e-5)
    np.testing.assert_allclose(alpha[j - 1, i], alpha[j + 1, i], rtol=1e-5)
    # a quarter pixel to the right: same pixel, brighter right neighbour
    alpha = arap_gs.render(single_gaussian(point_at_pixel(cam, i + 0.75, j + 0.5, z), sigma=sigma), cam)["alpha"]
    assert brightest(alpha) == (j, i) and alpha[j, i + 1] > alpha[j, i - 1]


@pytest.mark.parametrize("kind", KINDS)
def test_single_gaussian_colour_and_depth(kind):
    cam = posed_camera(kind=kind)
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
    # SH degree 1 with the band-1 rotation written here, independently of the engine's SH rotation.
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


def moved_camera(cam, Q, shift):
    """The camera that sees p' = Q p + shift as `cam` sees p: R' = R Q^T, t' = t - R Q^T shift."""
    R = cam.R @ Q.T
    return ref.RefCamera(cam.width, cam.height, cam.fx, cam.fy, cam.cx, cam.cy, R, cam.t - R @ shift)


def assert_same_image_after_motion(scene, cam, Q, shift):
    moved = scene.copy()
    M = np.eye(4)
    M[:3, :3], M[:3, 3] = Q, shift
    arap_gs.transform_scene(moved, M)  # the engine's SH rotation (bands 1-3)
    a = arap_gs.render(scene, cam.to_camera(arap_gs), background=(0.2, 0.2, 0.2))
    b = arap_gs.render(moved, moved_camera(cam, Q, shift).to_camera(arap_gs), background=(0.2, 0.2, 0.2))
    clear = ref.render(ref.scene_dict(scene), cam, record=True)["margin"] >= 1e-4
    assert clear.mean() > 0.99
    assert np.abs(a["rgb"] - b["rgb"]).max(-1)[clear].max() <= 1e-4
    assert np.abs(a["alpha"] - b["alpha"])[clear].max() <= 1e-4
    # the same motion without rotating the SH changes the colours: the comparison can tell
    unrotated = arap_gs.scene_from_arrays(moved.means, moved.f_dc, moved.opacity, moved.log_scales, moved.rotations,
                                          scene.f_rest)
    c = arap_gs.render(unrotated, moved_camera(cam, Q, shift).to_camera(arap_gs), background=(0.2, 0.2, 0.2))
    assert np.abs(a["rgb"] - c["rgb"]).max() > 0.02


def test_moving_a_degree_3_scene_and_the_camera_together_leaves_the_image_unchanged():
    rng = np.random.default_rng(22)
    d = ref.rounded(ref.random_scene(rng, 300, 3))
    d["f_rest"] *= 3
    cam = ref.look_at((0.2, -0.3, 0.0), (0, 0, 4), (0, -1, 0), 48, 40, 60)
    assert_same_image_after_motion(ref.to_scene(arap_gs, d), cam, rotation((0.2, 1.0, -0.7), 110.0),
                                   np.array([0.5, -2.0, 1.0]))


def test_moving_a_real_scene_and_the_camera_together_leaves_the_image_unchanged():
    scene = arap_gs.load_ply(data_file("fruit_drops/fruit_drops_minimal.ply"))
    cam = ref.framing_camera(np.asarray(scene.means, np.float64), 64, 48, (0.3, -0.5, -1.0), (0, -1, 0), fill=1.2)
    assert_same_image_after_motion(scene, cam, rotation((1.0, 0.4, 0.2), -65.0), np.array([0.1, 0.3, -0.2]))


def real_like_scene(n=3000, seed=5, degree=2):
    rng = np.random.default_rng(seed)
    return ref.to_scene(arap_gs, ref.random_scene(rng, n, degree, spread=1.0, log_scale=(-3.5, -2.0)))


CAM = ref.look_at((0.1, 0.0, 0.0), (0, 0, 4), (0, -1, 0), 71, 53, 55)


def random_scene_camera(rng, orthographic=True):
    """300 strongly view-dependent Gaussians (SH degree 3) and an orthographic 48x40 RefCamera
    (made a pinhole, same pose and fx, with ``orthographic=False``)."""
    d = ref.rounded(ref.random_scene(rng, 300, 3))
    d["f_rest"] *= 3  # view-dependent, so a change of SH direction would show
    cam = ref.ortho_look_at((0.4, -0.3, 0.0), (0, 0, 4), (0, -1, 0), 48, 40, 14.0)
    cam.orthographic = orthographic
    return ref.to_scene(arap_gs, d), cam


def rect_case(kind):
    """(scene, camera, background) of the rect tests."""
    if kind == "pinhole":
        return real_like_scene(), CAM.to_camera(arap_gs), (0.1, 0.2, 0.3)
    scene, cam = random_scene_camera(np.random.default_rng(31))
    return scene, cam.to_camera(arap_gs), (0.0, 0.0, 0.0)


@pytest.mark.parametrize("kind, rect", [
    *[("pinhole", r) for r in [(0, 0, 71, 53), (16, 16, 32, 32), (5, 3, 60, 41), (70, 52, 71, 53), (0, 17, 71, 18)]],
    *[("orthographic", r) for r in [(16, 16, 32, 32), (5, 3, 45, 39)]],
])
def test_rect_render_equals_the_crop_of_the_full_render(kind, rect):
    scene, cam, background = rect_case(kind)
    full = arap_gs.render(scene, cam, background=background, depth=True)
    part = arap_gs.render(scene, cam, background=background, depth=True, rect=rect)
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


def test_outputs_can_be_reused():
    scene, cam = real_like_scene(), CAM.to_camera(arap_gs)
    w = np.random.default_rng(6).normal(size=(53, 71, 3)).astype(np.float32)
    r = arap_gs.Renderer()
    first = r.render(scene, cam, depth=True)
    first_grads = r.backward(w)
    want = {k: v.copy() for k, v in first.items()}
    want_grads = {k: v.copy() for k, v in first_grads.items()}
    r.render(single_gaussian((0, 0, 4)), cam, depth=True)  # something else in between
    again = r.render(scene, cam, depth=True, out=first)
    grads = r.backward(w, out=first_grads)
    for key in want:
        assert again[key] is first[key]
        np.testing.assert_array_equal(again[key], want[key])
    for key in want_grads:
        assert grads[key] is first_grads[key]
        np.testing.assert_array_equal(grads[key], want_grads[key])
    with pytest.raises(ValueError, match=r"out\['rgb'\]"):
        r.render(scene, cam, rect=(0, 0, 10, 10), out=first)
    with pytest.raises(ValueError, match="out: has no 'depth'"):
        r.render(scene, cam, depth=True, out={"rgb": first["rgb"], "alpha": first["alpha"]})
    with pytest.raises(ValueError, match="out"):
        r.render(scene, cam, out=[first["rgb"]])
    with pytest.raises(ValueError, match=r"out\['means'\]"):
        r.backward(w, out={**first_grads, "means": first_grads["means"].astype(np.float64)})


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


def test_width_and_height_render_the_resized_camera():
    cam = posed_camera(40, 30)
    scene = single_gaussian(point_at_pixel(cam, 20.5, 14.5, 4.0))
    out = arap_gs.render(scene, cam, height=60)  # width follows the aspect ratio
    assert out["rgb"].shape == (60, 80, 3)
    np.testing.assert_array_equal(out["rgb"], arap_gs.render(scene, arap_gs.resize_camera(cam, 80, 60))["rgb"])
    assert np.unravel_index(out["alpha"].argmax(), (60, 80)) in {(29, 41), (29, 40), (28, 41), (28, 40)}
    assert arap_gs.render(scene, cam, width=20)["rgb"].shape == (15, 20, 3)


def test_render_is_the_function_whatever_was_imported_first():
    module = importlib.import_module("arap_gs.rendering")
    scene, cam = single_gaussian((0, 0, 4)), CAM.to_camera(arap_gs)
    assert arap_gs.render is module.render and arap_gs.Renderer is module.Renderer
    np.testing.assert_array_equal(arap_gs.render(scene, cam)["rgb"], module.Renderer().render(scene, cam)["rgb"])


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


def test_a_renderer_busy_in_another_thread_refuses_instead_of_corrupting():
    scene = real_like_scene(200_000, seed=9, degree=0)
    cam = ref.look_at((0, 0, 0), (0, 0, 4), (0, -1, 0), 512, 512, 50).to_camera(arap_gs)
    renderer = arap_gs.Renderer()
    started = threading.Event()
    errors = []

    def render_loop():
        started.set()
        for _ in range(3):
            renderer.render(scene, cam, threads=1)

    worker = threading.Thread(target=render_loop)
    worker.start()
    started.wait()
    for _ in range(200):
        try:
            renderer.render(SCENE, GOOD)
        except RuntimeError as exc:
            errors.append(str(exc))
            break
        time.sleep(0.002)
    worker.join()
    assert errors and "busy" in errors[0]
    assert renderer.render(SCENE, GOOD)["rgb"].shape == (25, 33, 3)  # usable again afterwards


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


@pytest.mark.parametrize("kind", KINDS)
@pytest.mark.parametrize("attr, value", [("fx", -1.0), ("fy", 0.0), ("fx", float("nan")), ("fy", float("inf"))])
def test_non_positive_scales_are_refused_by_the_renderer(kind, attr, value):
    cam = posed_camera(kind=kind)
    setattr(cam, attr, value)
    with pytest.raises(ValueError, match="camera: fx and fy must be positive and finite"):
        arap_gs.render(single_gaussian((0, 0, 4)), cam)
