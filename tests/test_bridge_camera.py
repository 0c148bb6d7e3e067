"""Blender cameras as OpenCV cameras (arap_gs.bridge.camera), without Blender.

The reference is written here from Blender's own description of a camera, not from the module:

- the camera's view frame (``Camera.view_frame``, which ``bpy_extras.object_utils.world_to_camera_view``
  uses): at depth D in front of the camera, the fitted sensor dimension spans ``D * sensor / lens``
  (sensor = sensor_height for VERTICAL fit, sensor_width for HORIZONTAL and AUTO); the other
  dimension follows the image aspect ``width * pixel_aspect_x : height * pixel_aspect_y``; AUTO fits
  the larger of the two; the lens shift moves the frame by ``shift * D * sensor / lens``;
- the frame becomes a 4x4 OpenGL frustum (``perspective_m4``) in Blender camera space (looking along
  -Z, +Y up); NDC (-1, -1) is the image's bottom-left corner;
- an orthographic camera's frame is the same at every depth: the fitted dimension spans ``ortho_scale``
  world units, the other follows the aspect, the shift moves it by ``shift * ortho_scale``; it becomes
  ``orthographic_m4`` (P33 = 1). A free orthographic 3D view clips at [-clip_end/2, clip_end/2] around
  its eye, so it draws what lies behind the eye too.

Pixels of the OpenCV camera: u from the left edge, v from the top edge, pixel (i, j) centred at
(i + 0.5, j + 0.5); so u = (ndc_x + 1) / 2 * W, v = (1 - ndc_y) / 2 * H.
"""

import numpy as np
import pytest
from scipy.spatial.transform import Rotation

import arap_gs
from arap_gs.bridge import camera as bc

NEAR, FAR = 0.1, 100.0


def view_frame(cam, depth):
    """(left, right, bottom, top) of the visible rectangle at ``depth`` > 0 in front of the camera."""
    aspx, aspy = cam.width * cam.pixel_aspect_x, cam.height * cam.pixel_aspect_y
    fit = cam.sensor_fit if cam.sensor_fit != "AUTO" else ("HORIZONTAL" if aspx >= aspy else "VERTICAL")
    sensor = cam.sensor_height if cam.sensor_fit == "VERTICAL" else cam.sensor_width
    span = depth * sensor / cam.lens  # the fitted dimension
    half_x, half_y = (0.5 * span, 0.5 * span * aspy / aspx) if fit == "HORIZONTAL" else \
                     (0.5 * span * aspx / aspy, 0.5 * span)
    sx, sy = cam.shift_x * span, cam.shift_y * span
    return sx - half_x, sx + half_x, sy - half_y, sy + half_y


def frustum(left, right, bottom, top, near=NEAR, far=FAR):
    """OpenGL's perspective matrix for the near-plane rectangle (Blender's perspective_m4)."""
    return np.array([
        [2 * near / (right - left), 0, (right + left) / (right - left), 0],
        [0, 2 * near / (top - bottom), (top + bottom) / (top - bottom), 0],
        [0, 0, -(far + near) / (far - near), -2 * far * near / (far - near)],
        [0, 0, -1, 0]])


def window_matrix(cam):
    return frustum(*view_frame(cam, NEAR))


def view_matrix(cam):
    """World -> Blender camera space: the inverse of matrix_world with its scale removed."""
    m = np.array(cam.matrix_world, dtype=np.float64)
    m[:3, :3] /= np.linalg.norm(m[:3, :3], axis=0)
    return np.linalg.inv(m)


def blender_pixels(cam, world_points):
    """(N, 2) pixel positions (u from the left, v from the top) and (N,) depths, Blender's way."""
    homogeneous = np.c_[world_points, np.ones(len(world_points))]
    eye = homogeneous @ view_matrix(cam).T
    clip = eye @ window_matrix(cam).T
    ndc = clip[:, :2] / clip[:, 3:4]
    uv = np.c_[(ndc[:, 0] + 1) / 2 * cam.width, (1 - ndc[:, 1]) / 2 * cam.height]
    return uv, -eye[:, 2]


def opencv_pixels(camera, world_points):
    """The pinhole model from the Camera's numbers: p_cam = R_wc p + t_wc, u = fx x / z + cx, v = fy y / z + cy."""
    p = world_points @ np.asarray(camera.R_wc).T + np.asarray(camera.t_wc).reshape(3)
    return np.c_[camera.fx * p[:, 0] / p[:, 2] + camera.cx, camera.fy * p[:, 1] / p[:, 2] + camera.cy], p[:, 2]


def camera_matrix(seed, scale=(1.0, 1.0, 1.0)):
    """A camera-to-world matrix T R S (Blender's object matrix, with a scale Blender ignores)."""
    rng = np.random.default_rng(seed)
    m = np.eye(4)
    m[:3, :3] = Rotation.random(random_state=seed).as_matrix() @ np.diag(scale)
    m[:3, 3] = rng.uniform(-5, 5, 3)
    return m


def points_in_view(cam, count, seed):
    """World points inside the camera's view, 1 to 20 units in front of it."""
    rng = np.random.default_rng(seed)
    depth = rng.uniform(1.0, 20.0, count)
    left, right, bottom, top = view_frame(cam, 1.0)
    eye = np.c_[rng.uniform(left, right, count) * depth, rng.uniform(bottom, top, count) * depth, -depth]
    return (np.c_[eye, np.ones(count)] @ np.linalg.inv(view_matrix(cam)).T)[:, :3]


# The five set-ups tests/blender/check_render.py compares with Blender itself (sensor 36 x 20 mm, lens 35),
# and more: a tall image with VERTICAL fit, a wide one with VERTICAL fit, AUTO turned vertical by the pixel
# aspect, a wide pixel aspect with HORIZONTAL fit, odd resolutions.
SETUPS = [  # sensor fit, (width, height), (pixel aspect x, y), (shift x, y)
    ("AUTO", (960, 540), (1, 1), (0.1, -0.05)),
    ("AUTO", (250, 450), (1, 1), (0.0, 0.2)),
    ("HORIZONTAL", (300, 450), (1, 1), (-0.15, 0.0)),
    ("VERTICAL", (320, 240), (2, 1), (0.05, 0.1)),
    ("AUTO", (200, 150), (1, 3), (0.0, 0.0)),
    ("VERTICAL", (240, 400), (1, 1), (0.2, -0.3)),
    ("VERTICAL", (640, 200), (1, 1), (-0.1, 0.05)),
    ("AUTO", (300, 200), (1, 2), (0.1, 0.1)),
    ("HORIZONTAL", (201, 333), (1.7, 1), (0.03, -0.2)),
    ("AUTO", (333, 201), (1, 1.4), (-0.25, 0.15)),
]


def blender_camera(fit, resolution, aspect, shift, matrix_world=None):
    return bc.BlenderCamera(
        matrix_world=camera_matrix(0) if matrix_world is None else matrix_world, lens=35.0, sensor_width=36.0,
        sensor_height=20.0, sensor_fit=fit, shift_x=shift[0], shift_y=shift[1], width=resolution[0],
        height=resolution[1], pixel_aspect_x=aspect[0], pixel_aspect_y=aspect[1])


@pytest.mark.parametrize("fit,resolution,aspect,shift", SETUPS)
def test_projection_matches_blenders_view(fit, resolution, aspect, shift):
    cam = blender_camera(fit, resolution, aspect, shift, camera_matrix(7, scale=(2.0, 0.5, 3.0)))
    camera = bc.opencv_camera(cam, name="Camera")
    assert isinstance(camera, arap_gs.Camera)
    assert (camera.width, camera.height, camera.name) == (resolution[0], resolution[1], "Camera")
    points = points_in_view(cam, 300, seed=1)
    expected_uv, expected_depth = blender_pixels(cam, points)
    assert ((expected_uv >= 0) & (expected_uv <= resolution)).all()  # the points are in the image
    uv, depth = opencv_pixels(camera, points)
    np.testing.assert_allclose(uv, expected_uv, rtol=0, atol=1e-8)
    np.testing.assert_allclose(depth, expected_depth, rtol=1e-12)
    # The engine's own projection of the same Camera.
    projected = camera.project(points)
    np.testing.assert_allclose(projected[:, :2], expected_uv, rtol=0, atol=1e-8)
    np.testing.assert_allclose(projected[:, 2], expected_depth, rtol=1e-12)


@pytest.mark.parametrize("fit,resolution,aspect,shift", SETUPS)
def test_the_view_frame_corners_are_the_image_corners(fit, resolution, aspect, shift):
    cam = blender_camera(fit, resolution, aspect, shift)
    left, right, bottom, top = view_frame(cam, 4.0)
    eye = np.array([[left, top, -4.0], [right, top, -4.0], [left, bottom, -4.0], [right, bottom, -4.0]])
    world = (np.c_[eye, np.ones(4)] @ np.linalg.inv(view_matrix(cam)).T)[:, :3]
    w, h = resolution
    np.testing.assert_allclose(bc.opencv_camera(cam).project(world)[:, :2], [[0, 0], [w, 0], [0, h], [w, h]],
                               atol=1e-8)


def test_default_camera_intrinsics():
    # Blender's default camera: 50 mm lens, 36 mm sensor, AUTO fit on 1920 x 1080: 36 mm spans 1920 pixels.
    cam = bc.BlenderCamera(np.eye(4), lens=50.0, sensor_width=36.0, sensor_height=24.0, sensor_fit="AUTO")
    f = 50.0 / 36.0 * 1920
    np.testing.assert_allclose(bc.intrinsics(cam), (f, f, 960.0, 540.0), rtol=1e-12)
    # Shift (0.1, 0.1): the frame moves right and up by a tenth of the width (192 px), so the optical
    # axis appears left of and below the centre.
    cam.shift_x = cam.shift_y = 0.1
    np.testing.assert_allclose(bc.intrinsics(cam), (f, f, 960.0 - 192.0, 540.0 + 192.0), rtol=1e-12)


def test_pixel_aspect_intrinsics():
    # VERTICAL fit: the 20 mm sensor height spans 480 rows; pixels twice as wide as tall.
    cam = bc.BlenderCamera(np.eye(4), lens=35.0, sensor_width=36.0, sensor_height=20.0, sensor_fit="VERTICAL",
                           width=640, height=480, pixel_aspect_x=2.0, pixel_aspect_y=1.0)
    fy = 35.0 / 20.0 * 480
    np.testing.assert_allclose(bc.intrinsics(cam), (fy / 2, fy, 320.0, 240.0), rtol=1e-12)


def test_auto_fit_uses_the_sensor_width_for_the_larger_dimension():
    # A tall image with AUTO: the sensor *width* (36 mm) spans the image height, as in Blender.
    cam = bc.BlenderCamera(np.eye(4), lens=50.0, sensor_width=36.0, sensor_height=24.0, sensor_fit="AUTO",
                           width=1080, height=1920)
    f = 50.0 / 36.0 * 1920
    np.testing.assert_allclose(bc.intrinsics(cam), (f, f, 540.0, 960.0), rtol=1e-12)


def test_camera_scale_is_ignored():
    plain = blender_camera("AUTO", (320, 240), (1, 1), (0.1, 0.0), camera_matrix(3))
    scaled = blender_camera("AUTO", (320, 240), (1, 1), (0.1, 0.0), camera_matrix(3, scale=(0.2, 4.0, 1.5)))
    a, b = bc.world_to_camera(plain), bc.world_to_camera(scaled)
    np.testing.assert_allclose(a[0], b[0], atol=1e-12)
    np.testing.assert_allclose(a[1], b[1], atol=1e-12)


def test_pose_is_the_flipped_inverse_of_matrix_world():
    cam = blender_camera("AUTO", (320, 240), (1, 1), (0, 0), camera_matrix(5))
    R, t = bc.world_to_camera(cam)
    # The camera centre maps to the origin; Blender's -Z (view direction) is OpenCV's +z, +Y is -y.
    c2w = cam.matrix_world
    np.testing.assert_allclose(R @ c2w[:3, 3] + t, 0, atol=1e-12)
    np.testing.assert_allclose(R @ -c2w[:3, 2], [0, 0, 1], atol=1e-12)
    np.testing.assert_allclose(R @ c2w[:3, 1], [0, -1, 0], atol=1e-12)
    np.testing.assert_allclose(R @ c2w[:3, 0], [1, 0, 0], atol=1e-12)


def test_data_to_world_places_the_data():
    cam = blender_camera("HORIZONTAL", (300, 200), (1, 1), (0.05, -0.1), camera_matrix(11))
    data_to_world = camera_matrix(12)  # rigid: rotation and translation
    data_points = np.random.default_rng(13).uniform(-2, 2, (100, 3))
    world_points = (np.c_[data_points, np.ones(100)] @ data_to_world.T)[:, :3]
    in_data = bc.opencv_camera(cam, data_to_world).project(data_points)
    in_world = bc.opencv_camera(cam).project(world_points)
    np.testing.assert_allclose(in_data, in_world, rtol=1e-10, atol=1e-8)
    expected_uv, _ = blender_pixels(cam, world_points)
    front = in_world[:, 2] > 0
    np.testing.assert_allclose(in_data[front, :2], expected_uv[front], rtol=1e-9, atol=1e-6)


@pytest.mark.parametrize("linear", [np.diag([2.0, 2.0, 2.0]), np.diag([1.0, 1.0, 1.3]),
                                    np.diag([-1.0, 1.0, 1.0]), np.array([[1, 0.2, 0], [0, 1, 0], [0, 0, 1.0]])])
def test_a_non_rigid_data_transform_is_refused(linear):
    cam = blender_camera("AUTO", (320, 240), (1, 1), (0, 0))
    data_to_world = np.eye(4)
    data_to_world[:3, :3] = linear
    with pytest.raises(ValueError, match=r"world_to_camera: the data transform is not rigid \(bake it into the "
                                         r"scene first\)"):
        bc.opencv_camera(cam, data_to_world)


@pytest.mark.parametrize("field, value, shown", [
    ("lens", 0.0, "lens 0.0, 320x240"), ("lens", -35.0, "lens -35.0, 320x240"),
    ("width", 0, "lens 35.0, 0x240"), ("height", -1, "lens 35.0, 320x-1"),
])
def test_non_positive_lens_or_resolution_is_refused(field, value, shown):
    cam = blender_camera("AUTO", (320, 240), (1, 1), (0, 0))
    setattr(cam, field, value)
    with pytest.raises(ValueError, match=rf"camera: lens and resolution must be positive \({shown}\)"):
        bc.opencv_camera(cam)


@pytest.mark.parametrize("fit,resolution,aspect,shift", SETUPS)
def test_viewport_camera_reads_the_window_matrix(fit, resolution, aspect, shift):
    # A 3D view looking through the camera has the camera's frustum as its window matrix.
    cam = blender_camera(fit, resolution, aspect, shift, camera_matrix(17))
    view = bc.viewport_camera(view_matrix(cam), window_matrix(cam), *resolution)
    assert (view.width, view.height, view.name) == (resolution[0], resolution[1], "viewport")
    points = points_in_view(cam, 100, seed=18)
    expected_uv, expected_depth = blender_pixels(cam, points)
    projected = view.project(points)
    np.testing.assert_allclose(projected[:, :2], expected_uv, rtol=0, atol=1e-8)
    np.testing.assert_allclose(projected[:, 2], expected_depth, rtol=1e-12)


# --------------------------------------------------------------------------------------------------
# orthographic cameras and views


def ortho_view_frame(cam):
    """(left, right, bottom, top) of an orthographic camera's visible rectangle (the same at any depth)."""
    aspx, aspy = cam.width * cam.pixel_aspect_x, cam.height * cam.pixel_aspect_y
    fit = cam.sensor_fit if cam.sensor_fit != "AUTO" else ("HORIZONTAL" if aspx >= aspy else "VERTICAL")
    span = cam.ortho_scale  # the fitted dimension
    half_x, half_y = (0.5 * span, 0.5 * span * aspy / aspx) if fit == "HORIZONTAL" else \
                     (0.5 * span * aspx / aspy, 0.5 * span)
    sx, sy = cam.shift_x * span, cam.shift_y * span
    return sx - half_x, sx + half_x, sy - half_y, sy + half_y


def orthographic(left, right, bottom, top, near, far):
    """OpenGL's orthographic matrix (Blender's orthographic_m4)."""
    return np.array([
        [2 / (right - left), 0, 0, -(right + left) / (right - left)],
        [0, 2 / (top - bottom), 0, -(top + bottom) / (top - bottom)],
        [0, 0, -2 / (far - near), -(far + near) / (far - near)],
        [0, 0, 0, 1]])


def ortho_blender_pixels(cam, window, world_points):
    """(N, 2) pixels and (N,) depths in front of the eye of an orthographic view (clip w = 1)."""
    eye = np.c_[world_points, np.ones(len(world_points))] @ view_matrix(cam).T
    ndc = (eye @ window.T)[:, :2]
    return np.c_[(ndc[:, 0] + 1) / 2 * cam.width, (1 - ndc[:, 1]) / 2 * cam.height], -eye[:, 2]


def ortho_points(cam, count, seed, depths=(1.0, 20.0)):
    """World points inside an orthographic camera's view at depths in the given range."""
    rng = np.random.default_rng(seed)
    left, right, bottom, top = ortho_view_frame(cam)
    eye = np.c_[rng.uniform(left, right, count), rng.uniform(bottom, top, count), -rng.uniform(*depths, count)]
    return (np.c_[eye, np.ones(count)] @ np.linalg.inv(view_matrix(cam)).T)[:, :3]


def ortho_camera(fit, resolution, aspect, shift, matrix_world=None, ortho_scale=7.3):
    cam = blender_camera(fit, resolution, aspect, shift, matrix_world)
    cam.type, cam.ortho_scale = "ORTHO", ortho_scale
    return cam


@pytest.mark.parametrize("fit,resolution,aspect,shift", SETUPS)
def test_orthographic_projection_matches_blenders_view(fit, resolution, aspect, shift):
    cam = ortho_camera(fit, resolution, aspect, shift, camera_matrix(7, scale=(2.0, 0.5, 3.0)))
    camera = bc.opencv_camera(cam, name="Camera")
    assert camera.orthographic and (camera.width, camera.height) == resolution
    points = ortho_points(cam, 300, seed=2)
    expected_uv, expected_depth = ortho_blender_pixels(cam, orthographic(*ortho_view_frame(cam), NEAR, FAR), points)
    assert ((expected_uv >= 0) & (expected_uv <= resolution)).all()
    projected = camera.project(points)
    np.testing.assert_allclose(projected[:, :2], expected_uv, rtol=0, atol=1e-8)
    np.testing.assert_allclose(projected[:, 2], expected_depth, rtol=1e-12)  # the camera stays where it is


def test_orthographic_camera_intrinsics():
    # AUTO fit on 1920 x 1080: ortho_scale 6 spans the 1920 columns, 320 pixels per unit; the lens is unused.
    cam = bc.BlenderCamera(np.eye(4), lens=0.0, sensor_width=36.0, sensor_height=24.0, sensor_fit="AUTO",
                           type="ORTHO", ortho_scale=6.0)
    np.testing.assert_allclose(bc.intrinsics(cam), (320.0, 320.0, 960.0, 540.0), rtol=1e-12)
    # Shift (0.1, 0.1) moves the frame by a tenth of the width (192 px), as for a perspective camera.
    cam.shift_x = cam.shift_y = 0.1
    np.testing.assert_allclose(bc.intrinsics(cam), (320.0, 320.0, 768.0, 732.0), rtol=1e-12)
    # A tall image: AUTO fits the larger dimension, so 6 units span the 1920 rows.
    cam = bc.BlenderCamera(np.eye(4), lens=50.0, sensor_width=36.0, sensor_height=24.0, sensor_fit="AUTO",
                           width=1080, height=1920, type="ORTHO", ortho_scale=6.0)
    np.testing.assert_allclose(bc.intrinsics(cam), (320.0, 320.0, 540.0, 960.0), rtol=1e-12)
    # VERTICAL fit, pixels twice as wide as tall: 4 units span 480 rows (120 px per unit), 60 across.
    cam = bc.BlenderCamera(np.eye(4), lens=35.0, sensor_width=36.0, sensor_height=20.0, sensor_fit="VERTICAL",
                           width=640, height=480, pixel_aspect_x=2.0, pixel_aspect_y=1.0, type="ORTHO",
                           ortho_scale=4.0)
    np.testing.assert_allclose(bc.intrinsics(cam), (60.0, 120.0, 320.0, 240.0), rtol=1e-12)


@pytest.mark.parametrize("field, value, message", [
    ("type", "PANO", r"camera: type must be 'PERSP' or 'ORTHO', got 'PANO'"),
    ("ortho_scale", 0.0, r"camera: ortho_scale and resolution must be positive \(ortho_scale 0.0, 320x240\)"),
    ("ortho_scale", -2.0, r"camera: ortho_scale and resolution must be positive \(ortho_scale -2.0, 320x240\)"),
    ("width", 0, r"camera: ortho_scale and resolution must be positive \(ortho_scale 7.3, 0x240\)"),
])
def test_bad_orthographic_cameras_are_refused(field, value, message):
    cam = ortho_camera("AUTO", (320, 240), (1, 1), (0, 0))
    setattr(cam, field, value)
    with pytest.raises(ValueError, match=message):
        bc.opencv_camera(cam)


def test_orthographic_viewport_intrinsics_by_hand():
    # x_ndc = 0.5 x + 0.1, y_ndc = 0.25 y - 0.2 on 320 x 240: u = 160 (1 + 0.5 x + 0.1), v = 120 (1 - 0.25 y + 0.2)
    P = np.array([[0.5, 0, 0, 0.1], [0, 0.25, 0, -0.2], [0, 0, -0.002, -1.0], [0, 0, 0, 1]])
    np.testing.assert_allclose(bc.viewport_intrinsics(P, 320, 240), (80.0, 30.0, 176.0, 144.0), rtol=1e-12)
    assert bc.ortho_near_plane(P) == pytest.approx(0.0, abs=1e-12)  # n = (P23 + 1) / P22
    view = bc.viewport_camera(np.eye(4), P, 320, 240)
    assert view.orthographic and view.name == "viewport"
    # moved back 0.2 - n = 0.2 along its axis (Blender's -Z): the near clip plane is the renderer's near limit
    np.testing.assert_allclose(view.center, (0.0, 0.0, 0.2), atol=1e-12)
    np.testing.assert_allclose(view.project(np.array([[1.0, 2.0, -3.0]])), [[256.0, 84.0, 3.2]], atol=1e-12)


@pytest.mark.parametrize("fit,resolution,aspect,shift", SETUPS)
def test_orthographic_viewport_camera_reads_the_window_matrix(fit, resolution, aspect, shift):
    # A free orthographic 3D view with clip_end 1000 clips at depths [-500, 500]: it draws points behind
    # its eye too, and so must the camera, moved back 500.2 along its axis by default.
    cam = ortho_camera(fit, resolution, aspect, shift, camera_matrix(19))
    window = orthographic(*ortho_view_frame(cam), -500.0, 500.0)
    points = ortho_points(cam, 100, seed=20, depths=(-450.0, 20.0))
    expected_uv, expected_depth = ortho_blender_pixels(cam, window, points)
    assert (expected_depth < 0).any()
    for distance, shift_by in ((None, 500.2), (10.0, 10.0)):
        view = bc.viewport_camera(view_matrix(cam), window, *resolution, ortho_distance=distance)
        assert view.orthographic
        projected = view.project(points)
        np.testing.assert_allclose(projected[:, :2], expected_uv, rtol=0, atol=1e-8)
        np.testing.assert_allclose(projected[:, 2], expected_depth + shift_by, rtol=1e-12, atol=1e-9)


def test_a_window_matrix_that_is_neither_kind_is_refused():
    P = np.eye(4)
    P[3] = (0, 0, 0.5, 0.5)
    with pytest.raises(ValueError, match=r"window_matrix: last row \[0.0, 0.0, 0.5, 0.5\] is neither perspective"):
        bc.viewport_camera(np.eye(4), P, 320, 240)
    with pytest.raises(ValueError, match="ortho_distance: must be finite"):
        bc.viewport_camera(np.eye(4), orthographic(-1, 1, -1, 1, 0.1, 10), 320, 240, ortho_distance=float("inf"))
