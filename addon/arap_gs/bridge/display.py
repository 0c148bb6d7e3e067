"""What the viewport shows of a splat: attributes derived from the PLY values.

The Geometry Nodes tree and the material read these (names in
:data:`DISPLAY_ATTRIBUTES`), never the raw PLY columns, so the display needs no
maths in nodes and works the same in every Blender version:

    arapgs_color     (N, 4) float32  linear RGB of the SH band-0 colour, alpha = sigmoid(opacity)
    arapgs_scale     (N, 3) float32  standard deviations exp(scale_i) along the Gaussian's axes
    arapgs_rotation  (N, 3) float32  the Gaussian's orientation as an XYZ Euler (radians)
    arapgs_radius    (N,)   float32  point-mode radius: geometric mean of the deviations

All in the splat object's local frame (the file's axes).
"""

import numpy as np

SH_C0 = 0.28209479177387814
COLOR, SCALE, ROTATION, RADIUS = "arapgs_color", "arapgs_scale", "arapgs_rotation", "arapgs_radius"
DISPLAY_ATTRIBUTES = {COLOR: "FLOAT_COLOR", SCALE: "FLOAT_VECTOR", ROTATION: "FLOAT_VECTOR", RADIUS: "FLOAT"}


def srgb_to_linear(c):
    """sRGB-encoded values in [0, 1] -> scene-linear (IEC 61966-2-1)."""
    c = np.asarray(c, dtype=np.float32)
    return np.where(c <= 0.04045, c / 12.92, ((c + 0.055) / 1.055) ** 2.4).astype(np.float32)


def linear_to_srgb(c):
    c = np.clip(np.asarray(c, dtype=np.float32), 0.0, None)
    return np.where(c <= 0.0031308, c * 12.92, 1.055 * np.power(c, 1 / 2.4) - 0.055).astype(np.float32)


def sigmoid(x):
    return (1.0 / (1.0 + np.exp(-np.asarray(x, dtype=np.float64)))).astype(np.float32)


def display_color(f_dc, opacity):
    """(N, 4): 3DGS colours are sRGB-encoded; Blender materials want linear."""
    rgb = np.clip(0.5 + SH_C0 * np.asarray(f_dc, dtype=np.float32), 0.0, 1.0)
    out = np.empty((rgb.shape[0], 4), dtype=np.float32)
    out[:, :3] = srgb_to_linear(rgb)
    out[:, 3] = sigmoid(opacity)
    return out


def quaternion_matrices(rotations):
    """(N, 4) quaternions w, x, y, z (any norm) -> (N, 3, 3) rotation matrices."""
    q = np.asarray(rotations, dtype=np.float64)
    norm = np.linalg.norm(q, axis=1, keepdims=True)
    q = np.where(norm > 0, q / np.where(norm > 0, norm, 1), [1.0, 0.0, 0.0, 0.0])
    w, x, y, z = q.T
    m = np.empty((q.shape[0], 3, 3))
    m[:, 0, 0] = 1 - 2 * (y * y + z * z)
    m[:, 0, 1] = 2 * (x * y - w * z)
    m[:, 0, 2] = 2 * (x * z + w * y)
    m[:, 1, 0] = 2 * (x * y + w * z)
    m[:, 1, 1] = 1 - 2 * (x * x + z * z)
    m[:, 1, 2] = 2 * (y * z - w * x)
    m[:, 2, 0] = 2 * (x * z - w * y)
    m[:, 2, 1] = 2 * (y * z + w * x)
    m[:, 2, 2] = 1 - 2 * (x * x + y * y)
    return m


def matrices_to_euler_xyz(m):
    """(N, 3, 3) rotations -> (N, 3) Blender XYZ Euler angles (R = Rz @ Ry @ Rx)."""
    sy = np.clip(-m[:, 2, 0], -1.0, 1.0)
    ey = np.arcsin(sy)
    cy = np.sqrt(m[:, 0, 0] ** 2 + m[:, 1, 0] ** 2)
    regular = cy > 1e-6
    ex = np.where(regular, np.arctan2(m[:, 2, 1], m[:, 2, 2]), np.arctan2(-m[:, 1, 2], m[:, 1, 1]))
    ez = np.where(regular, np.arctan2(m[:, 1, 0], m[:, 0, 0]), 0.0)
    return np.stack([ex, ey, ez], axis=1).astype(np.float32)


def display_attributes(f_dc, opacity, log_scales, rotations):
    """``{attribute name: array}`` for :data:`DISPLAY_ATTRIBUTES` (shapes above)."""
    log_scales = np.asarray(log_scales, dtype=np.float32)
    return {
        COLOR: display_color(f_dc, opacity),
        SCALE: np.exp(log_scales).astype(np.float32),
        ROTATION: matrices_to_euler_xyz(quaternion_matrices(rotations)),
        RADIUS: np.exp(log_scales.mean(axis=1)).astype(np.float32),
    }
