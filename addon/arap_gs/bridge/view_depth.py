"""The depth the splat engine writes in a 3D view, so that Blender's overlays drawn after it (the
floor grid, the axes, other objects' extras) are hidden where the splat is in front of them
(pure logic).

Blender draws the grid and the other overlays depth-tested against the view's depth buffer. An
external engine draws colour only, and the depth buffer then holds only the surfaces of the
scene's meshes: the Points display is a point cloud, so the grid was drawn over the splat (the
Quality display's shards gave a depth of sorts). The rasterizer's expected depth (alpha-normalised
camera z) is turned into depth-buffer values with the view's own projection, so overlays compare
against the splat as against any surface. A pixel the splat covers less than ``MIN_ALPHA`` keeps
the far depth: the grid shows through the splat's faint fringe as through empty space.
"""

import numpy as np

MIN_ALPHA = 0.5  # coverage from which a pixel counts as the splat's surface


def window_depth(camera_z, alpha, window_matrix, eye_offset=0.0, min_alpha=MIN_ALPHA):
    """(H, W) float32 depth-buffer values in [0, 1] (OpenGL's default range: 0 at the near clip plane)
    of the rasterizer's ``camera_z`` (its depth output, camera z in OpenCV axes) where ``alpha`` is at
    least ``min_alpha``, else 1 (the far plane).

    ``window_matrix``: the view's projection (Blender's, view space looking down -z);
    ``eye_offset``: how far the renderer's camera sits behind the view's eye along its axis (the
    orthographic views' camera is moved back: bridge.camera.viewport_camera)."""
    P = np.asarray(window_matrix, dtype=np.float64)
    z_view = -(np.asarray(camera_z, dtype=np.float64) - eye_offset)
    clip_z = P[2, 2] * z_view + P[2, 3]
    clip_w = P[3, 2] * z_view + P[3, 3]
    with np.errstate(divide="ignore", invalid="ignore"):
        depth = 0.5 * clip_z / clip_w + 0.5
    covered = (np.asarray(alpha) >= min_alpha) & np.isfinite(depth)
    return np.where(covered, np.clip(depth, 0.0, 1.0), 1.0).astype(np.float32)


def eye_offset(window_matrix, near_z):
    """The distance bridge.camera.viewport_camera moves an orthographic view's camera back (0 for a
    perspective view): ``near_z`` minus the view's near clip distance."""
    from .camera import is_orthographic_window, ortho_near_plane

    return near_z - ortho_near_plane(window_matrix) if is_orthographic_window(window_matrix) else 0.0
