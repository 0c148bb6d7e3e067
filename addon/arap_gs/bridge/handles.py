"""Handle empties as recipe handles.

A handle is an empty whose transform is read in the splat object's local
frame (the file's axes, where recipes live):

    rest     (4, 4) the handle's local matrix when it was placed (its rest pose)
    current  (4, 4) its local matrix now

The drag that moves the empty from ``rest`` to ``current`` maps a rest point p
to ``current @ inv(rest) @ p``, which is the recipe's
``center + translate + R @ diag(scale) @ (p - center)`` with center = the rest
position, translate = the moved distance, and R, scale the polar decomposition
of the linear part (exact when the rest pose has no rotation, as placed handles
have; a skewed scale is approximated by its diagonal, with a warning).
"""

import numpy as np

SKEW_TOLERANCE = 1e-4


def rest_radius(display_size, rest):
    """The handle's radius in the splat's frame: its display size times its rest scale."""
    scale = np.linalg.norm(np.asarray(rest, dtype=np.float64)[:3, :3], axis=0)
    return float(display_size * scale.mean())


def affine_inverse(m):
    """The inverse of an affine (4, 4) matrix, by the adjugate of its 3x3 part. No LAPACK: numpy's inv
    of a 4x4 costs about a millisecond where its BLAS threads share busy cores, and the timeline reads
    every handle at every frame."""
    m = np.asarray(m, dtype=np.float64)
    linear = m[:3, :3]
    adjugate = np.array([np.cross(linear[1], linear[2]), np.cross(linear[2], linear[0]),
                         np.cross(linear[0], linear[1])]).T
    out = np.eye(4)
    out[:3, :3] = adjugate / float(linear[0] @ adjugate[:, 0])
    out[:3, 3] = -out[:3, :3] @ m[:3, 3]
    return out


def matrix_to_quaternion(R):
    """(3, 3) rotation -> quaternion (w, x, y, z) with w >= 0 (Shepperd's method)."""
    R = np.asarray(R, dtype=np.float64)
    trace = np.trace(R)
    candidates = [trace, R[0, 0], R[1, 1], R[2, 2]]
    i = int(np.argmax(candidates))
    if i == 0:
        w = 0.5 * np.sqrt(1.0 + trace)
        q = [w, (R[2, 1] - R[1, 2]) / (4 * w), (R[0, 2] - R[2, 0]) / (4 * w), (R[1, 0] - R[0, 1]) / (4 * w)]
    else:
        j, k = (i % 3) + 1, ((i + 1) % 3) + 1  # the two other axes, cyclically
        a, b, c = i - 1, j - 1, k - 1
        v = np.empty(3)
        v[a] = 0.5 * np.sqrt(max(1.0 + R[a, a] - R[b, b] - R[c, c], 0.0))
        v[b] = (R[b, a] + R[a, b]) / (4 * v[a])
        v[c] = (R[c, a] + R[a, c]) / (4 * v[a])
        w = (R[c, b] - R[b, c]) / (4 * v[a])
        q = [w, *v]
    q = np.asarray(q) / np.linalg.norm(q)
    return q if q[0] >= 0 else -q


def polar(linear):
    """(R, P) with linear = R @ P, R a rotation, P symmetric positive semi-definite.

    A mirror (det < 0) has no such R and is refused. A flattened matrix (a zero
    singular value) has one: the direction of the zero singular value is turned so
    that det R = +1, which leaves R @ P unchanged.
    """
    linear = np.asarray(linear, dtype=np.float64)
    U, sigma, Vt = np.linalg.svd(linear)
    flat = sigma[-1] <= 1e-12 * max(sigma[0], 1e-300)
    if np.linalg.det(U @ Vt) < 0:
        if not flat:
            raise ValueError("a handle is mirrored (negative scale); ARAP handles cannot mirror")
        U[:, -1] = -U[:, -1]
    return U @ Vt, Vt.T @ np.diag(sigma) @ Vt


def drag_parameters(rest, current):
    """(translate (3,), quaternion (4,), scale (3,), warnings) of the drag from rest to current."""
    rest = np.asarray(rest, dtype=np.float64)
    current = np.asarray(current, dtype=np.float64)
    linear = current[:3, :3] @ affine_inverse(rest)[:3, :3]
    R, P = polar(linear)
    scale = np.diag(P).copy()
    warnings = []
    off = P - np.diag(scale)
    if np.abs(off).max() > SKEW_TOLERANCE * max(np.abs(scale).max(), 1e-12):
        warnings.append("the handle's scale is not along the splat's axes; it is approximated by its diagonal")
    return current[:3, 3] - rest[:3, 3], matrix_to_quaternion(R), scale, warnings


def handle_entry(kind, rest, current, radius, name=None):
    """(recipe handle dict, warnings) for a handle in the splat's local frame.

    kind: "drag" or "anchor"; radius in the splat's frame (see :func:`rest_radius`).
    """
    rest = np.asarray(rest, dtype=np.float64)
    entry = {"kind": kind, "center": rest[:3, 3].tolist(), "radius": float(radius)}
    if name:
        entry["name"] = name
    if kind == "anchor":
        return entry, []
    if kind != "drag":
        raise ValueError(f"handle kind: expected 'drag' or 'anchor', got {kind!r}")
    translate, quaternion, scale, warnings = drag_parameters(rest, current)
    entry.update(translate=translate.tolist(), rotate={"quaternion": quaternion.tolist()}, scale=scale.tolist())
    return entry, warnings


def apply_entry(entry, points):
    """Where the recipe's handle transform sends (M, 3) points (a reference for tests)."""
    points = np.asarray(points, dtype=np.float64)
    if entry["kind"] == "anchor":
        return points.copy()
    w, x, y, z = entry["rotate"]["quaternion"]
    R = np.array([[1 - 2 * (y * y + z * z), 2 * (x * y - w * z), 2 * (x * z + w * y)],
                  [2 * (x * y + w * z), 1 - 2 * (x * x + z * z), 2 * (y * z - w * x)],
                  [2 * (x * z - w * y), 2 * (y * z + w * x), 1 - 2 * (x * x + y * y)]])
    c = np.asarray(entry["center"])
    return c + np.asarray(entry["translate"]) + (points - c) @ (R @ np.diag(entry["scale"])).T
