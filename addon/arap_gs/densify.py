"""Gaussians added where an edit spread the moved ones apart, before appearance refinement.

A rigid interpolation keeps every Gaussian's size, so a stretch opens gaps between them that
refinement alone cannot close. :func:`split_spread` splits each moved Gaussian whose neighbourhood
the edit widened by the 3DGS split rule (Kerbl et al. 2023, ``densify_and_split`` with N = 2): the
Gaussian becomes two, their centres drawn from the parent (mean + R diag(s) z, z ~ N(0, I)), their
scales s / 1.6, rotation, opacity and SH copied. The first child keeps the parent's row and the
second is appended after all the original rows, so every unmoved row stays bit-identical. 3DGS
triggers the split by the view-space gradient during training; here the trigger is the edit itself:
the mean distance to the K nearest centres, or the longest axis, grew by at least ``spread``.

Refinement pairs the deformed scene's rows with the original's; the rows appended to the original
are the parents before the edit at zero opacity (logit :data:`INVISIBLE`): they count as moved and
leave the original's renders unchanged. Measured on the ground-truth edit benchmark
(docs/refinement.md, "Adding Gaussians where a stretch thins them").
"""

import numpy as np

from . import _validate as check
from .bridge.display import quaternion_matrices
from .moved_gaussians import moved_mask
from .native import core
from .scene import scene_from_arrays

K = 8  # neighbours whose mean distance measures the spacing
SCALE_DIVISOR = 1.6  # 3DGS: the children's scales
INVISIBLE = -30.0  # opacity logit of the appended rows' originals: sigmoid(-30) ~ 1e-13


def neighbour_spacing(means, rows, k=K):
    """The mean distance of each of ``rows`` to its k nearest other centres of ``means``."""
    means = np.ascontiguousarray(means, np.float32)
    _, squared = core().knn(means, means[rows], min(k + 1, len(means)))
    return np.sqrt(np.maximum(squared[:, 1:], 0.0)).mean(axis=1)


def spread_rows(deformed, original, spread, moved):
    """Rows of the ``moved`` Gaussians whose spacing or longest axis grew by at least ``spread``."""
    rows = np.nonzero(moved)[0]
    if len(rows) == 0 or deformed.count <= 1:
        return rows[:0]
    spacing = neighbour_spacing(deformed.means, rows) / np.maximum(neighbour_spacing(original.means, rows), 1e-30)
    longest = np.exp(deformed.log_scales[rows].max(axis=1).astype(np.float64)
                     - original.log_scales[rows].max(axis=1))
    return rows[np.maximum(spacing, longest) >= spread]


def split_spread(deformed, original, spread, moved=None, seed=0):
    """(deformed', original', split rows): the moved Gaussians of ``deformed`` that the edit spread
    apart by at least ``spread`` (a factor > 1) split in two, and the original with rows to match.

    ``moved``: (N,) bool, default :func:`arap_gs.moved_mask`. Neither input is modified.
    """
    spread = check.number(spread, "split_spread")
    if spread <= 1.0:
        raise ValueError(f"split_spread: expected a factor above 1 (1.3: split where the spacing grew 30 %), "
                         f"got {spread}")
    if moved is None:
        moved = moved_mask(deformed, original)
    rows = spread_rows(deformed, original, spread, np.asarray(moved, bool))
    rng = np.random.default_rng(seed)
    scales = np.exp(deformed.log_scales[rows].astype(np.float64))
    axes = quaternion_matrices(deformed.rotations[rows]).astype(np.float64)
    centre = deformed.means[rows].astype(np.float64)
    first, second = (centre + np.einsum("nij,nj->ni", axes, scales * rng.standard_normal(scales.shape))
                     for _ in range(2))
    child_log_scales = np.log(scales / SCALE_DIVISOR).astype(np.float32)

    def appended(scene, means, log_scales, opacity, first_child=None):
        m, ls = scene.means.copy(), scene.log_scales.copy()
        if first_child is not None:
            m[rows], ls[rows] = first_child, log_scales
        f_rest = scene.f_rest
        return scene_from_arrays(
            np.concatenate([m, means.astype(np.float32)]), np.concatenate([scene.f_dc, scene.f_dc[rows]]),
            np.concatenate([scene.opacity, opacity]), np.concatenate([ls, log_scales]),
            np.concatenate([scene.rotations, scene.rotations[rows]]),
            np.concatenate([f_rest, f_rest[rows]]) if f_rest.size else None)

    split = appended(deformed, second, child_log_scales, deformed.opacity[rows], first)
    paired = appended(original, original.means[rows], original.log_scales[rows],
                      np.full(len(rows), INVISIBLE, np.float32))
    return split, paired, rows
