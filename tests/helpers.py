"""Independent reference implementations used by the tests (numpy, float64).

Nothing here calls the engine: these are the references the engine is checked against.
"""

import numpy as np

import arap_gs

C0 = 0.28209479177387814
C1 = 0.4886025119029199
C2 = [1.0925484305920792, -1.0925484305920792, 0.31539156525252005, -1.0925484305920792, 0.5462742152960396]
C3 = [-0.5900435899266435, 2.890611442640554, -0.4570457994644658, 0.3731763325901154, -0.4570457994644658,
      1.445305721320277, -0.5900435899266435]


def sh_basis(dirs, degree):
    """(N, (deg+1)^2) real SH basis of the 3DGS rasterizer at unit directions (N, 3)."""
    x, y, z = dirs[:, 0], dirs[:, 1], dirs[:, 2]
    cols = [np.full_like(x, C0)]
    if degree >= 1:
        cols += [-C1 * y, C1 * z, -C1 * x]
    if degree >= 2:
        xx, yy, zz = x * x, y * y, z * z
        cols += [C2[0] * x * y, C2[1] * y * z, C2[2] * (2 * zz - xx - yy), C2[3] * x * z, C2[4] * (xx - yy)]
    if degree >= 3:
        cols += [C3[0] * y * (3 * xx - yy), C3[1] * x * y * z, C3[2] * y * (4 * zz - xx - yy),
                 C3[3] * z * (2 * zz - 3 * xx - 3 * yy), C3[4] * x * (4 * zz - xx - yy), C3[5] * z * (xx - yy),
                 C3[6] * x * (xx - 3 * yy)]
    return np.stack(cols, axis=1)


def sh_colour(f_dc, f_rest, dirs, degree):
    """Colour before the +0.5 offset and clamp: (N, 3) from f_dc (N,3), f_rest (N,3M) channel-major."""
    n = f_dc.shape[0]
    m = (degree + 1) ** 2 - 1
    coeffs = np.concatenate([f_dc.reshape(n, 3, 1), f_rest.reshape(n, 3, m)], axis=2).astype(np.float64)
    basis = sh_basis(dirs, degree)  # (N, K)
    return np.einsum("nck,nk->nc", coeffs, basis)


def random_rotation(rng):
    q = rng.normal(size=4)
    return quat_to_matrix(q / np.linalg.norm(q))


def quat_to_matrix(q):
    """(..., 4) w,x,y,z (any norm) -> (..., 3, 3) rotation matrices."""
    q = np.asarray(q, dtype=np.float64)
    q = q / np.linalg.norm(q, axis=-1, keepdims=True)
    w, x, y, z = q[..., 0], q[..., 1], q[..., 2], q[..., 3]
    R = np.stack([
        1 - 2 * (y * y + z * z), 2 * (x * y - w * z), 2 * (x * z + w * y),
        2 * (x * y + w * z), 1 - 2 * (x * x + z * z), 2 * (y * z - w * x),
        2 * (x * z - w * y), 2 * (y * z + w * x), 1 - 2 * (x * x + y * y)], axis=-1)
    return R.reshape(q.shape[:-1] + (3, 3))


def covariances(scene):
    """(N, 3, 3) float64 covariance R S S^T R^T of every Gaussian."""
    R = quat_to_matrix(scene.rotations)
    s = np.exp(scene.log_scales.astype(np.float64))
    M = R * s[:, None, :]
    return M @ np.transpose(M, (0, 2, 1))


def random_scene(n, degree=3, seed=0, extent=1.0, normals=True):
    """A scene of n random Gaussians inside [-extent, extent]^3 with random SH."""
    rng = np.random.default_rng(seed)
    m = (degree + 1) ** 2 - 1
    q = rng.normal(size=(n, 4))
    return arap_gs.scene_from_arrays(
        means=rng.uniform(-extent, extent, size=(n, 3)),
        f_dc=rng.normal(size=(n, 3)),
        opacity=rng.normal(size=n),
        log_scales=rng.uniform(-4, -2, size=(n, 3)),
        rotations=q * rng.uniform(0.5, 2.0, size=(n, 1)),  # un-normalised, as real files have
        f_rest=rng.normal(size=(n, 3 * m)) * 0.3 if m else None,
        normals=np.zeros((n, 3)) if normals else None,
    )


def bar_scene(n=4000, length=2.0, width=0.2, degree=1, seed=0):
    """Gaussians filling a bar along x, centred at the origin."""
    rng = np.random.default_rng(seed)
    m = (degree + 1) ** 2 - 1
    means = np.column_stack([rng.uniform(-length / 2, length / 2, n), rng.uniform(-width / 2, width / 2, n),
                             rng.uniform(-width / 2, width / 2, n)])
    return arap_gs.scene_from_arrays(
        means=means, f_dc=rng.normal(size=(n, 3)), opacity=np.ones(n),
        log_scales=np.full((n, 3), np.log(0.02)), rotations=np.tile([1.0, 0, 0, 0], (n, 1)),
        f_rest=rng.normal(size=(n, 3 * m)) * 0.2 if m else None)


def rigid_transform(R, t):
    M = np.eye(4)
    M[:3, :3] = R
    M[:3, 3] = t
    return M
