"""Per-attribute differences between two scenes with the same Gaussians in the same
order, in the quantities the lossy formats bound: what the format tests assert on.
"""

import numpy as np


def _sigmoid(x):
    return 1.0 / (1.0 + np.exp(-np.asarray(x, dtype=np.float64)))


def unit_quaternions(q):
    q = np.asarray(q, dtype=np.float64)
    return q / np.linalg.norm(q, axis=1, keepdims=True)


def rotation_angle_between(qa, qb):
    """Angle (radians) of the rotation between two sets of quaternions (q and -q are the same rotation)."""
    dot = np.abs(np.sum(unit_quaternions(qa) * unit_quaternions(qb), axis=1))
    return 2.0 * np.arccos(np.clip(dot, 0.0, 1.0))


def differences(a, b):
    """Max absolute differences between scenes ``a`` and ``b`` (same count and order):

    position (world units), log_scale, opacity (after the sigmoid), f_dc, f_rest (over the
    bands both hold), rotation (radians, after normalising).
    """
    assert len(a) == len(b), (len(a), len(b))
    out = {
        "position": float(np.abs(np.asarray(a.means, np.float64) - b.means).max(initial=0)),
        "log_scale": float(np.abs(np.asarray(a.log_scales, np.float64) - b.log_scales).max(initial=0)),
        "opacity": float(np.abs(_sigmoid(a.opacity) - _sigmoid(b.opacity)).max(initial=0)),
        "f_dc": float(np.abs(np.asarray(a.f_dc, np.float64) - b.f_dc).max(initial=0)),
        "rotation": float(rotation_angle_between(a.rotations, b.rotations).max(initial=0)),
    }
    m = min(a.sh_degree, b.sh_degree)
    k = (m + 1) ** 2 - 1
    if k:
        ka, kb = (a.sh_degree + 1) ** 2 - 1, (b.sh_degree + 1) ** 2 - 1
        ra = np.asarray(a.f_rest, np.float64).reshape(len(a), 3, ka)[:, :, :k]
        rb = np.asarray(b.f_rest, np.float64).reshape(len(b), 3, kb)[:, :, :k]
        out["f_rest"] = float(np.abs(ra - rb).max(initial=0))
    else:
        out["f_rest"] = 0.0
    return out
