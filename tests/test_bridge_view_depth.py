"""The depth the splat engine writes in a 3D view (pure logic): against OpenGL's own projection of
points, computed here with the full 4x4 matrix."""

import numpy as np

from arap_gs.bridge.camera import NEAR_Z
from arap_gs.bridge.view_depth import eye_offset, window_depth


def perspective(fov_y=0.8, aspect=1.5, near=0.1, far=100.0):
    f = 1 / np.tan(fov_y / 2)
    return np.array([[f / aspect, 0, 0, 0], [0, f, 0, 0],
                     [0, 0, (far + near) / (near - far), 2 * far * near / (near - far)], [0, 0, -1, 0]])


def orthographic(half=3.0, near=-50.0, far=50.0):
    return np.array([[1 / half, 0, 0, 0], [0, 1 / half, 0, 0],
                     [0, 0, -2 / (far - near), -(far + near) / (far - near)], [0, 0, 0, 1]])


def gl_depth(P, view_point):
    clip = P @ np.append(view_point, 1.0)
    return 0.5 * clip[2] / clip[3] + 0.5


def test_perspective_depth_is_opengls():
    P = perspective()
    distances = np.array([[0.1, 1.0], [7.5, 100.0]])  # camera z: the distance along the view axis
    got = window_depth(distances, np.ones_like(distances), P)
    expected = [[gl_depth(P, (0.3, -0.2, -d)) for d in row] for row in distances]  # x, y do not matter
    np.testing.assert_allclose(got, expected, atol=1e-6)
    np.testing.assert_allclose([got[0, 0], got[1, 1]], [0.0, 1.0], atol=1e-6)  # the near and far planes


def test_orthographic_depth_undoes_the_cameras_offset():
    P = orthographic()
    offset = eye_offset(P, NEAR_Z)
    assert offset == NEAR_Z + 50.0  # the camera sits behind the near plane, which lies behind the eye
    view_z = np.array([[-1.0, 20.0, -49.0]])  # points in front of and behind the eye (view z)
    got = window_depth(-view_z + offset, np.ones_like(view_z), P, offset)
    expected = [[gl_depth(P, (0, 0, z)) for z in view_z[0]]]
    np.testing.assert_allclose(got, expected, atol=1e-6)
    assert eye_offset(perspective(), NEAR_Z) == 0.0


def test_uncovered_pixels_keep_the_far_depth():
    P = perspective()
    alpha = np.array([[0.0, 0.49, 0.5, 1.0]])
    z = np.array([[0.0, 5.0, 5.0, 5.0]])  # the rasterizer writes depth 0 where nothing was drawn
    got = window_depth(z, alpha, P)
    assert got[0, 0] == got[0, 1] == 1.0 and got[0, 2] == got[0, 3] < 1.0
    assert got.dtype == np.float32
