"""What only an orthographic camera does in the renderer: the near limit, the SH seen along the
camera's axis (the same colour anywhere in the image, unlike a pinhole), moving the camera along its
axis changes nothing, pixels per unit set the footprint. The checks shared with the pinhole (pixel
centres, colour and depth of one Gaussian, rect = crop, the scale checks) run for both kinds in
tests/test_render_conventions.py, whose camera and point helpers these use."""

import numpy as np

import arap_gs
import render_reference as ref
from test_render_conventions import CX, CY, brightest, point_at_pixel, random_scene_camera, single_gaussian
from test_render_conventions import posed_camera as posed


def posed_camera(**kw):
    return posed(kind="orthographic", **kw)


def test_gaussians_behind_the_near_limit_are_culled():
    # z <= 0.2 is culled for orthographic cameras too: the caller places the camera behind the scene.
    cam = posed_camera()
    for z, seen in ((0.25, True), (0.15, False), (-3.0, False)):
        alpha = arap_gs.render(single_gaussian(point_at_pixel(cam, 10.5, 10.5, z)), cam)["alpha"]
        assert (alpha.max() > 0.5) == seen


def view_dependent_gaussian(point):
    """A Gaussian whose band-1 SH makes its colour depend strongly on the viewing direction."""
    f_dc = (np.array([0.5, 0.5, 0.5]) - 0.5) / ref.SH_C0
    f_rest = np.zeros((1, 9))
    f_rest[0, [0, 1, 2]] = (0.6, -0.4, 0.2)  # red: -y, z, -x bands
    f_rest[0, [3, 5, 7]] = (0.3, 0.5, -0.5)
    f_rest[0, [6, 8]] = (0.4, -0.3)
    return arap_gs.scene_from_arrays([point], [f_dc], [3.0], [[np.log(0.1)] * 3], [[1, 0, 0, 0]], f_rest)


def centre_colours(cam, pixels, depth):
    """The colour (rgb / alpha over black) at the centre pixel of the Gaussian put at each pixel."""
    colours = []
    for i, j in pixels:
        out = arap_gs.render(view_dependent_gaussian(point_at_pixel(cam, i + 0.5, j + 0.5, depth)), cam)
        colours.append(out["rgb"][j, i] / out["alpha"][j, i])
    return np.array(colours)


def test_the_sh_direction_is_the_camera_axis_wherever_the_gaussian_is():
    pixels = [(2, 2), (30, 3), (16, 12), (4, 22), (31, 23)]
    cam = posed_camera()
    colours = centre_colours(cam, pixels, 4.0)
    np.testing.assert_allclose(colours, np.broadcast_to(colours[0], colours.shape), atol=2e-6)
    # and it is the SH evaluated along R_wc^T (0, 0, 1)
    d = ref.scene_dict(view_dependent_gaussian((0, 0, 0)))
    axis = np.asarray(cam.R_wc).T @ [0.0, 0.0, 1.0]
    np.testing.assert_allclose(colours[0], ref.sh_colour(d, axis[None], 1)[0], atol=2e-6)
    # a pinhole with the same pose sees each Gaussian along its own ray: the colours differ
    pinhole = posed(kind="pinhole", fx=30.0, fy=30.0)
    p_cam = lambda i, j: np.array([(i + 0.5 - CX) * 4.0 / 30.0, (j + 0.5 - CY) * 4.0 / 30.0, 4.0])
    seen = []
    for i, j in pixels:
        point = np.asarray(pinhole.R_wc).T @ (p_cam(i, j) - np.asarray(pinhole.t_wc))
        out = arap_gs.render(view_dependent_gaussian(point), pinhole)
        seen.append(out["rgb"][j, i] / out["alpha"][j, i])
    assert np.ptp(np.array(seen), axis=0).max() > 0.05


def moved_back(cam, distance):
    """The same camera ``distance`` further back along its axis (its centre - distance * axis)."""
    return ref.RefCamera(cam.width, cam.height, cam.fx, cam.fy, cam.cx, cam.cy, cam.R,
                         cam.t + np.array([0.0, 0.0, distance]), cam.orthographic)


def test_moving_the_camera_back_along_its_axis_changes_only_the_depth():
    scene, cam = random_scene_camera(np.random.default_rng(30))
    near = arap_gs.render(scene, cam.to_camera(arap_gs), background=(0.2, 0.3, 0.4), depth=True)
    assert near["alpha"].mean() > 0.3
    for distance in (1.5, 20.0):
        far = arap_gs.render(scene, moved_back(cam, distance).to_camera(arap_gs), background=(0.2, 0.3, 0.4),
                             depth=True)
        np.testing.assert_array_equal(far["rgb"], near["rgb"])
        np.testing.assert_array_equal(far["alpha"], near["alpha"])
        covered = near["alpha"] > 0.05
        np.testing.assert_allclose(far["depth"][covered], near["depth"][covered] + distance, rtol=1e-5)
    # a pinhole moved back sees the scene smaller: the comparison can tell
    scene, cam = random_scene_camera(np.random.default_rng(30), orthographic=False)
    cam.fx = cam.fy = 60.0
    a = arap_gs.render(scene, cam.to_camera(arap_gs))["alpha"]
    b = arap_gs.render(scene, moved_back(cam, 1.5).to_camera(arap_gs))["alpha"]
    assert np.abs(a - b).max() > 0.1


def fitted_sigma(alpha, i, j, k):
    """The footprint's standard deviation in pixels without the 0.3 px^2 dilation, from the centre
    pixel and the one k columns right: alpha_k / alpha_0 = exp(-k^2 / (2 var))."""
    var = -0.5 * k * k / np.log(alpha[j, i + k] / alpha[j, i])
    return np.sqrt(var - 0.3)


def test_doubling_the_pixels_per_unit_doubles_the_footprint():
    sigma = 2.0  # world units: 8 and 16 px, so the 0.3 px^2 dilation hardly changes the area
    footprints = []
    for scale in (1.0, 2.0):
        cam = arap_gs.Camera(96, 96, 4.0 * scale, 4.0 * scale, 48.0, 48.0, orthographic=True)
        at = 0.5 / cam.fx  # world x (and y) of the centre of pixel (48, 48)
        alpha = arap_gs.render(single_gaussian((at, at, 5.0), sigma=sigma, logit=0.0), cam)["alpha"]
        assert brightest(alpha) == (48, 48)
        np.testing.assert_allclose(fitted_sigma(alpha, 48, 48, 3), 4.0 * scale * sigma, rtol=1e-4)
        footprints.append((alpha > 0.5 * alpha.max()).sum())
    assert 3.8 <= footprints[1] / footprints[0] <= 4.2  # twice as wide and tall
