"""The synthetic splat the Blender benchmarks edit: Gaussians on a bumpy sheet, SH degree 3, made in
float32 from the start (a 3M sheet stays within what the memory benchmark measures)."""

import numpy as np


def sheet(arap_gs, n, seed=0):
    """``n`` Gaussians on z = 0.1 sin(3x) cos(2y) over [-1, 1]^2 (an arap_gs.Scene)."""
    rng = np.random.default_rng(seed)
    xy = rng.uniform(-1, 1, size=(n, 2)).astype(np.float32)
    z = (0.1 * np.sin(3 * xy[:, 0]) * np.cos(2 * xy[:, 1])).astype(np.float32)
    return arap_gs.scene_from_arrays(
        means=np.column_stack([xy, z]), f_dc=rng.normal(size=(n, 3)).astype(np.float32),
        opacity=np.full(n, 2.0, np.float32), log_scales=np.full((n, 3), np.log(2.0 / np.sqrt(n)), np.float32),
        rotations=rng.normal(size=(n, 4)).astype(np.float32),
        f_rest=(0.05 * rng.normal(size=(n, 45))).astype(np.float32))
