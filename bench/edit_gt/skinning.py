"""Linear blend skinning (LBS) of a splat and of a mesh by an edit's bones: the peer that
animated.py measures ARAP-GS against, rigged as proxy-skinning tools rig splats.

The bones are the edit's handle frames: the anchor is a bone that stays (identity), the drag
handle a bone that moves rigidly with the handle's transform T(p) = c + t + R (p - c). For the
weights each bone is a segment of the limb's axis, split at the joint (halfway between the anchor's
and the handle's centres): the anchor's from the limb's foot to the joint, the handle's from the
joint to the limb's top. A point's weights are a softmax of minus its distances to the segments
over a length tau (default a quarter of the limb's radius): rigid along each bone, a smooth blend
around the joint, as envelope or heat weights give. Only the edit's region is skinned (the same
Gaussians and vertices that ARAP moves), so the base stays put for both.

Each skinned Gaussian, with weights w_k and bone transforms A_k p + b_k:
  mean        sum_k w_k (A_k p + b_k)
  covariance  M Sigma M^T with M = sum_k w_k A_k (the blended bone matrix: LBS of the covariance),
              stored back as a rotation and log-scales (its eigenvectors and eigenvalues)
  SH          rotated by the rotation nearest to M (its polar factor)
A blend of two rotations that differ by a large angle is not a rotation: M shrinks the Gaussian
across the joint (the "candy wrapper" of a 180-degree twist at w = 1/2 is a flat disc). That is
what LBS does; it is measured, not corrected.
"""

import numpy as np

import arap_gs
import edits

TAU_FRACTION = 0.25  # tau = this x the limb's radius


def segment_distance(points, a, b):
    """(N,) distance of each point to the segment a-b."""
    ab = np.asarray(b, np.float64) - np.asarray(a, np.float64)
    t = np.clip((points - a) @ ab / float(ab @ ab), 0.0, 1.0)
    return np.linalg.norm(points - (a + t[:, None] * ab), axis=1)


def bones(mesh, rec, tau_fraction=TAU_FRACTION):
    """The bones of an edit of the limb: {"segments": [(a, b), ...] in handle order, "joint", "tau"}."""
    bottom, top, _, radius = edits.limb_frame(mesh)
    anchor, grip = (np.asarray(h["center"], np.float64) for h in rec["handles"])
    joint = 0.5 * (anchor + grip)
    return {"segments": [(bottom, joint), (joint, top)], "joint": joint, "tau": tau_fraction * radius}


def skin_weights(points, rig):
    """(N, B) weights (rows sum to 1): softmax of -distance / tau over the bones' segments."""
    d = np.stack([segment_distance(points, a, b) for a, b in rig["segments"]], axis=1)
    z = -(d - d.min(axis=1, keepdims=True)) / rig["tau"]
    w = np.exp(z)
    return w / w.sum(axis=1, keepdims=True)


def axis_angle_matrix(axis, degrees):
    axis = np.asarray(axis, np.float64)
    x, y, z = axis / np.linalg.norm(axis)
    a = np.radians(degrees)
    c, s, C = np.cos(a), np.sin(a), 1 - np.cos(a)
    return np.array([[c + x * x * C, x * y * C - z * s, x * z * C + y * s],
                     [y * x * C + z * s, c + y * y * C, y * z * C - x * s],
                     [z * x * C - y * s, z * y * C + x * s, c + z * z * C]])


def quaternion_matrices(q):
    """(N, 3, 3) rotations of (N, 4) quaternions w, x, y, z (normalised here, as the engine does)."""
    q = np.asarray(q, np.float64)
    w, x, y, z = (q / np.linalg.norm(q, axis=1, keepdims=True)).T
    return np.stack([1 - 2 * (y * y + z * z), 2 * (x * y - w * z), 2 * (x * z + w * y),
                     2 * (x * y + w * z), 1 - 2 * (x * x + z * z), 2 * (y * z - w * x),
                     2 * (x * z - w * y), 2 * (y * z + w * x), 1 - 2 * (x * x + y * y)], axis=1).reshape(-1, 3, 3)


def matrix_quaternions(R):
    """(N, 4) unit quaternions w, x, y, z of (N, 3, 3) rotations (Shepperd's method, branch per row)."""
    R = np.asarray(R, np.float64)
    tr = np.trace(R, axis1=1, axis2=2)
    diag = np.diagonal(R, axis1=1, axis2=2)
    q = np.empty((len(R), 4))
    case = np.where(tr > diag.max(axis=1), 3, np.argmax(diag, axis=1))
    for c in range(4):
        m = case == c
        if not m.any():
            continue
        r = R[m]
        if c == 3:
            s = 2 * np.sqrt(1 + tr[m])
            q[m] = np.stack([0.25 * s, (r[:, 2, 1] - r[:, 1, 2]) / s, (r[:, 0, 2] - r[:, 2, 0]) / s,
                             (r[:, 1, 0] - r[:, 0, 1]) / s], axis=1)
            continue
        i, j, k = c, (c + 1) % 3, (c + 2) % 3
        s = 2 * np.sqrt(1 + r[:, i, i] - r[:, j, j] - r[:, k, k])
        out = np.empty((m.sum(), 4))
        out[:, 0] = (r[:, k, j] - r[:, j, k]) / s
        out[:, 1 + i] = 0.25 * s
        out[:, 1 + j] = (r[:, j, i] + r[:, i, j]) / s
        out[:, 1 + k] = (r[:, k, i] + r[:, i, k]) / s
        q[m] = out
    return q


def bone_transforms(rec):
    """(A (B, 3, 3), b (B, 3)): each handle's transform of a frame's recipe dict as A p + b
    (an anchor: the identity; a drag: c + t + R (p - c), with no scale)."""
    A, b = [], []
    for h in rec["handles"]:
        if h["kind"] == "anchor":
            A.append(np.eye(3))
            b.append(np.zeros(3))
            continue
        if h.get("scale") not in (None, [1, 1, 1], [1.0, 1.0, 1.0]):
            raise ValueError("skinning: a bone does not scale; the edit's drag handle has a scale")
        rot = h.get("rotate")
        if rot is None:
            R = np.eye(3)
        elif "quaternion" in rot:
            R = quaternion_matrices([rot["quaternion"]])[0]
        else:
            R = axis_angle_matrix(rot["axis"], rot["degrees"])
        c = np.asarray(h["center"], np.float64)
        t = np.asarray(h.get("translate", [0, 0, 0]), np.float64)
        A.append(R)
        b.append(c + t - R @ c)
    return np.array(A), np.array(b)


def skin_points(points, weights, A, b):
    """(N, 3): sum_k w_k (A_k p + b_k)."""
    moved = np.einsum("kij,nj->nki", A, points) + b[None]  # (N, B, 3)
    return np.einsum("nk,nki->ni", weights, moved)


def polar_rotations(M):
    """(N, 3, 3): the rotation nearest to each matrix (U V^T of its SVD, a reflection turned proper)."""
    U, _, Vt = np.linalg.svd(M)
    flip = np.linalg.det(U @ Vt) < 0
    U[flip, :, -1] *= -1
    return U @ Vt


def skin_scene(splat, rows, weights, A, b, min_scale=1e-6):
    """A copy of ``splat`` with ``rows`` skinned (weights (len(rows), B)): means, rotations,
    log-scales and SH as the module docstring says; every other row and field as it is."""
    out = splat.copy()
    means = splat.means[rows].astype(np.float64)
    R = quaternion_matrices(splat.rotations[rows])
    S2 = np.exp(2.0 * splat.log_scales[rows].astype(np.float64))
    sigma = np.einsum("nij,nj,nkj->nik", R, S2, R)
    M = np.einsum("nk,kij->nij", weights, A)
    sigma = np.einsum("nij,njk,nlk->nil", M, sigma, M)
    lam, V = np.linalg.eigh(0.5 * (sigma + np.transpose(sigma, (0, 2, 1))))
    V[np.linalg.det(V) < 0, :, 0] *= -1  # a proper rotation: the axes' order and signs do not matter
    new_means = out.means
    new_means[rows] = skin_points(means, weights, A, b)
    out.means = new_means
    rotations = out.rotations
    rotations[rows] = matrix_quaternions(V)
    out.rotations = rotations
    log_scales = out.log_scales
    log_scales[rows] = 0.5 * np.log(np.maximum(lam, min_scale ** 2))
    out.log_scales = log_scales
    if splat.sh_degree > 0:
        f_rest = out.f_rest
        f_rest[rows] = arap_gs.rotate_sh(np.ascontiguousarray(splat.f_rest[rows]), polar_rotations(M))
        out.f_rest = f_rest
    return out


def in_box(points, region):
    """(N,) bool: points inside a recipe's region box (bounds included)."""
    lo, hi = np.asarray(region["box_min"]), np.asarray(region["box_max"])
    return np.all((points >= lo) & (points <= hi), axis=1)
