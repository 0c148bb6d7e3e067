"""What the viewport shows of a splat: attributes derived from the PLY values.

The Geometry Nodes tree and the material read these (names in
:data:`DISPLAY_ATTRIBUTES`), never the raw PLY columns, so the display needs no
maths in nodes and works the same in every Blender version:

    arapgs_color     (N, 4) float32  linear RGB of the SH band-0 colour, alpha = sigmoid(opacity)
    arapgs_scale     (N, 3) float32  standard deviations exp(scale_i) along the Gaussian's axes
    arapgs_rotation  (N, 3) float32  the Gaussian's orientation as an XYZ Euler (radians)
    arapgs_radius    (N,)   float32  point-mode radius: geometric mean of the deviations

All in the splat object's local frame (the file's axes). The functions compute in float64
and round once to float32: numpy picks float32 SIMD kernels for exp, power and arctan2 by
the CPU it runs on, and those differ in the last bit between machines, while the float32
rounding of a float64 result does not (the committed sample .blend is compared bit for bit).
"""

import numpy as np

SH_C0 = 0.28209479177387814
COLOR, SCALE, ROTATION, RADIUS = "arapgs_color", "arapgs_scale", "arapgs_rotation", "arapgs_radius"
DISPLAY_ATTRIBUTES = {COLOR: "FLOAT_COLOR", SCALE: "FLOAT_VECTOR", ROTATION: "FLOAT_VECTOR", RADIUS: "FLOAT"}


def srgb_to_linear(c):
    """sRGB-encoded values in [0, 1] -> scene-linear (IEC 61966-2-1)."""
    c = np.asarray(c, dtype=np.float64)
    curve = np.power((c + 0.055) / 1.055, 2.4)
    return np.where(c <= 0.04045, c / 12.92, curve).astype(np.float32)


def linear_to_srgb(c):
    c = np.clip(np.asarray(c, dtype=np.float64), 0.0, None)
    return np.where(c <= 0.0031308, c * 12.92, 1.055 * np.power(c, 1 / 2.4) - 0.055).astype(np.float32)


def sigmoid(x):
    x = np.asarray(x, dtype=np.float64)
    with np.errstate(over="ignore"):
        return (1.0 / (1.0 + np.exp(-x))).astype(np.float32)


def display_color(f_dc, opacity):
    """(N, 4): 3DGS colours are sRGB-encoded; Blender materials want linear."""
    rgb = np.clip(0.5 + SH_C0 * np.asarray(f_dc, dtype=np.float64), 0.0, 1.0)
    out = np.empty((rgb.shape[0], 4), dtype=np.float32)
    out[:, :3] = srgb_to_linear(rgb)
    out[:, 3] = sigmoid(opacity)
    return out


def quaternion_matrices(rotations):
    """(N, 4) quaternions w, x, y, z (any norm) -> (N, 3, 3) float32 rotation matrices.

    A zero quaternion gives the identity. Uses R = I + 2 (w [v]x + [v]x^2) / |q|^2,
    which needs no explicit normalisation.
    """
    q = np.asarray(rotations, dtype=np.float32)
    w, x, y, z = (np.ascontiguousarray(c) for c in q.T)
    norm2 = w * w + x * x + y * y + z * z
    s = np.divide(2.0, norm2, out=np.zeros_like(norm2), where=norm2 > 0)
    xs, ys, zs = x * s, y * s, z * s
    wx, wy, wz = w * xs, w * ys, w * zs
    xx, xy, xz = x * xs, x * ys, x * zs
    yy, yz, zz = y * ys, y * zs, z * zs
    m = np.empty((q.shape[0], 3, 3), dtype=np.float32)
    m[:, 0, 0] = 1 - (yy + zz)
    m[:, 0, 1] = xy - wz
    m[:, 0, 2] = xz + wy
    m[:, 1, 0] = xy + wz
    m[:, 1, 1] = 1 - (xx + zz)
    m[:, 1, 2] = yz - wx
    m[:, 2, 0] = xz - wy
    m[:, 2, 1] = yz + wx
    m[:, 2, 2] = 1 - (xx + yy)
    return m


def matrices_to_euler_xyz(m):
    """(N, 3, 3) rotations -> (N, 3) float32 Blender XYZ Euler angles (R = Rz @ Ry @ Rx)."""
    m = np.asarray(m, dtype=np.float32)
    out = np.empty((m.shape[0], 3), dtype=np.float32)
    cy = np.hypot(m[:, 0, 0], m[:, 1, 0])
    regular = cy > 1e-6
    out[:, 1] = np.arctan2(-m[:, 2, 0], cy)
    out[:, 0] = np.where(regular, np.arctan2(m[:, 2, 1], m[:, 2, 2]), np.arctan2(-m[:, 1, 2], m[:, 1, 1]))
    out[:, 2] = np.where(regular, np.arctan2(m[:, 1, 0], m[:, 0, 0]), 0.0)
    return out


def quaternions_to_euler_xyz(rotations):
    """(N, 4) quaternions w, x, y, z (any norm) -> (N, 3) float32 XYZ Euler angles.

    The same as ``matrices_to_euler_xyz(quaternion_matrices(q))`` but computes
    only the five matrix entries the angles need (1M Gaussians: ~0.2 s).
    """
    q = np.asarray(rotations, dtype=np.float64)
    w, x, y, z = (np.ascontiguousarray(c) for c in q.T)
    norm2 = w * w + x * x + y * y + z * z
    s = np.divide(2.0, norm2, out=np.zeros_like(norm2), where=norm2 > 0)
    m00 = 1 - (y * y + z * z) * s
    m10 = (x * y + w * z) * s
    m20 = (x * z - w * y) * s
    m21 = (y * z + w * x) * s
    m22 = 1 - (x * x + y * y) * s
    cy = np.hypot(m00, m10)
    regular = cy > 1e-6
    out = np.empty((q.shape[0], 3), dtype=np.float32)
    out[:, 1] = np.arctan2(-m20, cy)
    out[:, 0] = np.arctan2(m21, m22)
    out[:, 2] = np.arctan2(m10, m00)
    if not regular.all():  # gimbal lock: put the whole rotation about X
        m12 = ((y * z - w * x) * s)[~regular]
        m11 = (1 - (x * x + z * z) * s)[~regular]
        out[~regular, 0] = np.arctan2(-m12, m11)
        out[~regular, 2] = 0.0
    return out


# Gaussians computed at a time: the float64 temporaries of a chunk stay a few MiB (all of a 3M
# scene's at once were ~0.6 GiB) and every value is computed row by row, so the result is the same
# whatever the chunk.
CHUNK = 1 << 16


def display_attributes(f_dc, opacity, log_scales, rotations):
    """``{attribute name: array}`` for :data:`DISPLAY_ATTRIBUTES` (shapes above), computed
    :data:`CHUNK` Gaussians at a time into the float32 arrays returned."""
    n = len(opacity)
    out = {COLOR: np.empty((n, 4), np.float32), SCALE: np.empty((n, 3), np.float32),
           ROTATION: np.empty((n, 3), np.float32), RADIUS: np.empty(n, np.float32)}
    for a in range(0, n, CHUNK):
        b = min(n, a + CHUNK)
        log_chunk = np.asarray(log_scales[a:b], dtype=np.float64)
        with np.errstate(over="ignore"):  # huge log-scales exist in real files: inf is the honest value
            out[SCALE][a:b] = np.exp(log_chunk).astype(np.float32)
            out[RADIUS][a:b] = np.exp(log_chunk.mean(axis=1)).astype(np.float32)
        out[COLOR][a:b] = display_color(f_dc[a:b], opacity[a:b])
        out[ROTATION][a:b] = quaternions_to_euler_xyz(rotations[a:b])
    return out
