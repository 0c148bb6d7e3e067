"""Blender cameras as OpenCV cameras (:class:`arap_gs.Camera`), perspective or orthographic.

Blender's camera looks along its local -Z with +Y up; OpenCV's looks along +Z
with +Y down, so the camera-to-world matrix gets its y and z axes flipped.
Intrinsics follow Blender's own view-plane computation (sensor fit, pixel
aspect, lens shift): one pixel spans

    pixsize = sensor_size / (lens * viewfac)     perspective, at unit distance
    pixsize = ortho_scale / viewfac              orthographic, in world units

with viewfac = width (horizontal fit) or height * pixel_aspect_y / pixel_aspect_x
(vertical fit), and the shift moves the principal point by shift * viewfac
pixel units. Pixel (i, j) has its centre at (i + 0.5, j + 0.5), row 0 at the top.
An orthographic Camera's fx, fy are pixels per world unit (u = fx x + cx).
"""

from dataclasses import dataclass

import numpy as np

BLENDER_TO_OPENCV = np.diag([1.0, -1.0, -1.0, 1.0])


@dataclass
class BlenderCamera:
    """The numbers of a Blender camera (perspective or orthographic) and the render settings it is seen
    through. ``lens`` and the sensor size matter for "PERSP", ``ortho_scale`` (the width in world units
    that the fitted sensor dimension spans) for "ORTHO"; the sensor fit applies to both."""

    matrix_world: np.ndarray    # (4, 4) camera-to-world, Blender camera axes (scale is ignored, as Blender does)
    lens: float                 # focal length, mm
    sensor_width: float         # mm
    sensor_height: float        # mm
    sensor_fit: str             # "AUTO", "HORIZONTAL" or "VERTICAL"
    shift_x: float = 0.0
    shift_y: float = 0.0
    width: int = 1920           # pixels, after the resolution percentage
    height: int = 1080
    pixel_aspect_x: float = 1.0
    pixel_aspect_y: float = 1.0
    type: str = "PERSP"         # "PERSP" or "ORTHO" (Blender's camera.data.type)
    ortho_scale: float = 6.0    # world units across the fitted dimension, "ORTHO" only (Blender's default)


def _fit(cam):
    """Which sensor dimension spans the image: "HORIZONTAL" or "VERTICAL" (Blender's rule for AUTO)."""
    if cam.sensor_fit != "AUTO":
        return cam.sensor_fit
    wide = cam.pixel_aspect_x * cam.width >= cam.pixel_aspect_y * cam.height
    return "HORIZONTAL" if wide else "VERTICAL"


def _check(cam):
    if cam.type not in ("PERSP", "ORTHO"):
        raise ValueError(f"camera: type must be 'PERSP' or 'ORTHO', got {cam.type!r} (the splat renderer "
                         "draws perspective and orthographic cameras only)")
    if cam.type == "PERSP" and (cam.lens <= 0 or cam.width <= 0 or cam.height <= 0):
        raise ValueError(f"camera: lens and resolution must be positive (lens {cam.lens}, "
                         f"{cam.width}x{cam.height})")
    if cam.type == "ORTHO" and (not cam.ortho_scale > 0 or cam.width <= 0 or cam.height <= 0):
        raise ValueError(f"camera: ortho_scale and resolution must be positive (ortho_scale {cam.ortho_scale}, "
                         f"{cam.width}x{cam.height})")


def intrinsics(cam):
    """(fx, fy, cx, cy) in pixels (orthographic: fx, fy in pixels per world unit)."""
    _check(cam)
    ycor = cam.pixel_aspect_y / cam.pixel_aspect_x
    fit = _fit(cam)
    viewfac = cam.width if fit == "HORIZONTAL" else ycor * cam.height
    if cam.type == "ORTHO":
        pixsize = cam.ortho_scale / viewfac
    else:
        sensor = cam.sensor_height if cam.sensor_fit == "VERTICAL" else cam.sensor_width
        pixsize = sensor / (cam.lens * viewfac)
    fx = 1.0 / pixsize
    fy = 1.0 / (pixsize * ycor)
    cx = 0.5 * cam.width - cam.shift_x * viewfac
    cy = 0.5 * cam.height + cam.shift_y * viewfac / ycor
    return fx, fy, cx, cy


def world_to_camera(cam, data_to_world=None):
    """(R_wc (3, 3), t_wc (3,)): OpenCV world-to-camera for points in the data frame.

    ``data_to_world`` (4, 4) places the data in the world (a splat object's matrix);
    it must be rigid (use transform_scene first otherwise).
    """
    c2w = np.array(cam.matrix_world, dtype=np.float64)
    c2w[:3, :3] /= np.linalg.norm(c2w[:3, :3], axis=0)
    world_to_cv = np.linalg.inv(c2w @ BLENDER_TO_OPENCV)
    if data_to_world is not None:
        world_to_cv = world_to_cv @ np.asarray(data_to_world, dtype=np.float64)
    R, t = world_to_cv[:3, :3], world_to_cv[:3, 3]
    if not np.allclose(R @ R.T, np.eye(3), atol=1e-5) or np.linalg.det(R) < 0:
        raise ValueError("world_to_camera: the data transform is not rigid (bake it into the scene first)")
    return R, t


def opencv_camera(cam, data_to_world=None, name=""):
    """An arap_gs.Camera seeing what the Blender camera sees.

    An orthographic camera keeps its position: like Blender, the renderer draws only what lies in front
    of it (camera z > 0.2)."""
    from ..cameras import Camera

    fx, fy, cx, cy = intrinsics(cam)
    R, t = world_to_camera(cam, data_to_world)
    return Camera(int(cam.width), int(cam.height), fx, fy, cx, cy, R, t, name, orthographic=cam.type == "ORTHO")


# The renderer culls camera z <= NEAR_Z (native/render/render_options.hpp, raster::kNearZ).
NEAR_Z = 0.2


def is_orthographic_window(window_matrix):
    """True for an OpenGL orthographic matrix (last row 0 0 0 1), False for a perspective one
    (last row 0 0 -1 0, as Blender builds them); ValueError for anything else."""
    P = np.asarray(window_matrix, dtype=np.float64)
    if P.shape != (4, 4) or not np.all(np.isfinite(P)):
        raise ValueError(f"window_matrix: expected a finite 4x4 matrix, got shape {P.shape}")
    if np.allclose(P[3], (0, 0, 0, 1), rtol=0, atol=1e-9):
        return True
    if abs(P[3, 3]) <= 1e-9:
        return False
    raise ValueError(f"window_matrix: last row {P[3].tolist()} is neither perspective (0, 0, -1, 0) nor "
                     "orthographic (0, 0, 0, 1)")


def viewport_intrinsics(window_matrix, width, height):
    """(fx, fy, cx, cy) of an OpenGL projection matrix (a 3D view's window_matrix).

    Perspective: x_ndc = P00 x/(-z) + P02 z/(-z) with the view looking along -z; in OpenCV
    axes (x, -y, -z) that is u = W/2 (1 + P00 x_cv/z_cv - P02), v = H/2 (1 + P11 y_cv/z_cv + P12).
    Orthographic (P33 = 1): x_ndc = P00 x + P03, y_ndc = P11 y + P13, so u = W/2 (1 + P00 x_cv + P03),
    v = H/2 (1 + P11 y_cv - P13): fx, fy in pixels per world unit.
    """
    P = np.asarray(window_matrix, dtype=np.float64)
    if is_orthographic_window(P):
        return (P[0, 0] * width / 2, P[1, 1] * height / 2, width / 2 * (1 + P[0, 3]), height / 2 * (1 - P[1, 3]))
    return (P[0, 0] * width / 2, P[1, 1] * height / 2, width / 2 * (1 - P[0, 2]), height / 2 * (1 + P[1, 2]))


def ortho_near_plane(window_matrix):
    """The near clip distance of an orthographic OpenGL matrix: P22 = -2/(f-n), P23 = -(f+n)/(f-n), so
    n = (P23 + 1) / P22. Blender's orthographic 3D views clip at n = -clip_end / 2 (behind the eye)."""
    P = np.asarray(window_matrix, dtype=np.float64)
    if P[2, 2] == 0:
        raise ValueError("window_matrix: P[2][2] is 0, so the matrix has no depth range")
    return (P[2, 3] + 1) / P[2, 2]


def viewport_camera(view_matrix, window_matrix, width, height, ortho_distance=None):
    """An arap_gs.Camera for a 3D view (view_matrix: world -> view, Blender camera axes).

    For an orthographic view the camera is moved back along its axis by ``ortho_distance`` world units
    (it changes only the depths: rays are parallel), so that what lies behind the view's eye is drawn as
    Blender draws it. None (the default) takes it from the window matrix's near clip plane n:
    ``NEAR_Z - n``, which puts the renderer's near limit where Blender clips (clip_end / 2 + 0.2 for a
    free orthographic view, whose clip range is [-clip_end/2, clip_end/2]; a distance no larger than
    needed keeps the float32 depth order fine). Ignored for a perspective view.
    """
    from ..cameras import Camera

    fx, fy, cx, cy = viewport_intrinsics(window_matrix, width, height)
    world_to_cv = BLENDER_TO_OPENCV @ np.asarray(view_matrix, dtype=np.float64)
    ortho = is_orthographic_window(window_matrix)
    t = world_to_cv[:3, 3].copy()
    if ortho:
        distance = NEAR_Z - ortho_near_plane(window_matrix) if ortho_distance is None else float(ortho_distance)
        if not np.isfinite(distance):
            raise ValueError(f"ortho_distance: must be finite, got {ortho_distance!r}")
        t[2] += distance  # the camera centre moves by -distance along its +z
    return Camera(int(width), int(height), fx, fy, cx, cy, world_to_cv[:3, :3], t, "viewport", orthographic=ortho)
