"""Blender cameras as OpenCV pinhole cameras (:class:`arap_gs.Camera`).

Blender's camera looks along its local -Z with +Y up; OpenCV's looks along +Z
with +Y down, so the camera-to-world matrix gets its y and z axes flipped.
Intrinsics follow Blender's own view-plane computation (sensor fit, pixel
aspect, lens shift): at unit distance one pixel spans

    pixsize = sensor_size / (lens * viewfac)

with viewfac = width (horizontal fit) or height * pixel_aspect_y / pixel_aspect_x
(vertical fit), and the shift moves the principal point by shift * viewfac
pixel units. Pixel (i, j) has its centre at (i + 0.5, j + 0.5), row 0 at the top.
"""

from dataclasses import dataclass

import numpy as np

BLENDER_TO_OPENCV = np.diag([1.0, -1.0, -1.0, 1.0])


@dataclass
class BlenderCamera:
    """The numbers of a Blender perspective camera and the render settings it is seen through."""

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


def _fit(cam):
    """Which sensor dimension spans the image: "HORIZONTAL" or "VERTICAL" (Blender's rule for AUTO)."""
    if cam.sensor_fit != "AUTO":
        return cam.sensor_fit
    wide = cam.pixel_aspect_x * cam.width >= cam.pixel_aspect_y * cam.height
    return "HORIZONTAL" if wide else "VERTICAL"


def intrinsics(cam):
    """(fx, fy, cx, cy) in pixels."""
    if cam.lens <= 0 or cam.width <= 0 or cam.height <= 0:
        raise ValueError(f"camera: lens and resolution must be positive (lens {cam.lens}, "
                         f"{cam.width}x{cam.height})")
    ycor = cam.pixel_aspect_y / cam.pixel_aspect_x
    fit = _fit(cam)
    sensor = cam.sensor_height if cam.sensor_fit == "VERTICAL" else cam.sensor_width
    viewfac = cam.width if fit == "HORIZONTAL" else ycor * cam.height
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
    """An arap_gs.Camera seeing what the Blender camera sees."""
    from ..cameras import Camera

    fx, fy, cx, cy = intrinsics(cam)
    R, t = world_to_camera(cam, data_to_world)
    return Camera(int(cam.width), int(cam.height), fx, fy, cx, cy, R, t, name)


def viewport_intrinsics(window_matrix, width, height):
    """(fx, fy, cx, cy) of a perspective OpenGL projection matrix (a 3D view's window_matrix).

    x_ndc = P00 x/(-z) + P02 z/(-z) with the view looking along -z; in OpenCV
    axes (x, -y, -z) that is u = W/2 (1 + P00 x_cv/z_cv - P02), v = H/2 (1 + P11 y_cv/z_cv + P12).
    """
    P = np.asarray(window_matrix, dtype=np.float64)
    if abs(P[3, 3]) > 1e-9:
        raise ValueError("the view is orthographic: the splat renderer draws perspective views only")
    return (P[0, 0] * width / 2, P[1, 1] * height / 2, width / 2 * (1 - P[0, 2]), height / 2 * (1 + P[1, 2]))


def viewport_camera(view_matrix, window_matrix, width, height):
    """An arap_gs.Camera for a 3D view (view_matrix: world -> view, Blender camera axes)."""
    from ..cameras import Camera

    fx, fy, cx, cy = viewport_intrinsics(window_matrix, width, height)
    world_to_cv = BLENDER_TO_OPENCV @ np.asarray(view_matrix, dtype=np.float64)
    return Camera(int(width), int(height), fx, fy, cx, cy, world_to_cv[:3, :3], world_to_cv[:3, 3], "viewport")
