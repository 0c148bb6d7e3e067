"""Procedural sample scenes: splat figures made from parametric surfaces.

They need no captured data, so demos, benchmarks and tests can make scenes of
any size. Gaussians lie flat on the surfaces (thin along the normal), with
colours in f_dc and small random SH, as trained scenes have.
"""

import numpy as np

from .scene import scene_from_arrays

__all__ = ["head_on_neck", "bar"]

C0 = 0.28209479177387814


def surface_frame_quaternions(normals):
    """Quaternions (w, x, y, z) whose local z axis is the given unit normal."""
    z = np.array([0.0, 0.0, 1.0])
    axis = np.cross(z, normals)
    s = np.linalg.norm(axis, axis=1, keepdims=True)
    c = normals @ z
    half = np.arctan2(s[:, 0], c) / 2
    axis = np.where(s > 1e-9, axis / np.maximum(s, 1e-12), [1.0, 0.0, 0.0])
    return np.column_stack([np.cos(half), axis * np.sin(half)[:, None]])


def head_on_neck(count, seed=0, sh_degree=3):
    """``count`` Gaussians on a cylinder (neck: radius 0.15, y from 0 to 0.6) topped by a sphere
    (head: radius 0.35, centre (0, 0.9, 0)) with a face looking along +z. y is up."""
    rng = np.random.default_rng(seed)
    n_neck = count // 3
    n_head = count - n_neck
    phi = rng.uniform(0, 2 * np.pi, n_neck)
    y = rng.uniform(0.0, 0.6, n_neck)
    neck_n = np.column_stack([np.cos(phi), np.zeros(n_neck), np.sin(phi)])
    neck_p = neck_n * 0.15 + np.column_stack([np.zeros(n_neck), y, np.zeros(n_neck)])
    v = rng.normal(size=(n_head, 3))
    head_n = v / np.linalg.norm(v, axis=1, keepdims=True)
    head_p = head_n * 0.35 + [0.0, 0.9, 0.0]
    means = np.concatenate([neck_p, head_p])
    normals = np.concatenate([neck_n, head_n])
    # Colour: a skin tone on the neck, a face with darker "eyes" facing +z on the head.
    rgb = np.concatenate([np.tile([0.85, 0.65, 0.5], (n_neck, 1)), np.tile([0.9, 0.72, 0.58], (n_head, 1))])
    eyes = [np.array([0.12, 0.95, 0.32]), np.array([-0.12, 0.95, 0.32])]
    for e in eyes:
        rgb[np.linalg.norm(means - e, axis=1) < 0.06] = [0.1, 0.1, 0.15]
    mouth = (np.abs(means[:, 0]) < 0.12) & (np.abs(means[:, 1] - 0.78) < 0.025) & (means[:, 2] > 0.2)
    rgb[mouth] = [0.6, 0.15, 0.15]
    m = (sh_degree + 1) ** 2 - 1
    f_rest = rng.normal(scale=0.02, size=(len(means), 3 * m)) if m else None
    return scene_from_arrays(
        means=means, f_dc=(rgb - 0.5) / C0, opacity=np.full(len(means), 3.0),
        log_scales=np.log(np.tile([0.02, 0.02, 0.004], (len(means), 1))),
        rotations=surface_frame_quaternions(normals), f_rest=f_rest, normals=np.zeros_like(means))




def bar(count, length=2.0, width=0.2, seed=0, sh_degree=1):
    """``count`` Gaussians on the surface of a square bar along x, centred at the origin."""
    rng = np.random.default_rng(seed)
    side = rng.integers(0, 4, count)
    u = rng.uniform(-width / 2, width / 2, count)
    x = rng.uniform(-length / 2, length / 2, count)
    normals = np.array([[0, 1, 0], [0, -1, 0], [0, 0, 1], [0, 0, -1]], float)[side]
    means = np.column_stack([x, np.zeros(count), np.zeros(count)]) + normals * (width / 2)
    tangent = np.where(np.abs(normals[:, 1:2]) > 0, [[0, 0, 1.0]], [[0, 1.0, 0]])
    means += tangent * u[:, None]
    rgb = np.where((np.floor((x + length / 2) / (length / 8)) % 2 == 0)[:, None], [0.8, 0.3, 0.2], [0.9, 0.85, 0.7])
    m = (sh_degree + 1) ** 2 - 1
    return scene_from_arrays(
        means=means, f_dc=(rgb - 0.5) / C0, opacity=np.full(count, 3.0),
        log_scales=np.log(np.tile([0.015, 0.015, 0.003], (count, 1))),
        rotations=surface_frame_quaternions(normals),
        f_rest=rng.normal(scale=0.02, size=(count, 3 * m)) if m else None)
