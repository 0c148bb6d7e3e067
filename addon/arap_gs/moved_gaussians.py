"""Which Gaussians an edit moved: the pairing of a deformed scene with the scene it started from.

Refinement trains these rows and densification splits among them, so both take the rule from here
(the engine's ``moved_rows``, native/core/moved_gaussians.cpp).
"""

import numpy as np

from . import _validate as check
from .native import core


def check_edit_pair(deformed, other, name="original"):
    """Both are Scenes, ``other`` (the argument ``name``) with the deformed scene's Gaussians."""
    check.scene(deformed, "deformed")
    check.scene(other, name)
    if other.count != deformed.count or other.sh_degree != deformed.sh_degree:
        raise ValueError(f"{name}: has {other.count} Gaussians of SH degree {other.sh_degree}, the deformed scene "
                         f"{deformed.count} of degree {deformed.sh_degree}; refinement needs the scene the "
                         "deformation started from")


def moved_mask(deformed, original, threshold=None):
    """(N,) bool: the Gaussians whose centre moved by more than ``threshold`` (scene units;
    default 1e-3 x the diagonal of the original scene's bounding box), as :func:`refine` selects them."""
    check_edit_pair(deformed, original)
    threshold = -1.0 if threshold is None or threshold < 0 else float(threshold)  # negative: the default
    mask = np.zeros(original.count, dtype=bool)
    mask[core().moved_rows(original, deformed, threshold)] = True  # the engine's rule, which refine() trains on
    return mask
