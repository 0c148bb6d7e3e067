"""Blender 5.3's built-in Gaussian splat attributes <-> :class:`arap_gs.Scene` (numpy, no bpy).

Blender 5.3 stores a splat as a point cloud of type ``GAUSSIAN_SPLAT`` with these
point attributes (the conversions are the engine's, ``native/io/blender_splats.hpp``)::

    position       (N, 3)  means
    rotation       (N, 4)  the quaternion (w, x, y, z) normalised
    scale          (N, 3)  exp(log_scales)
    radiance:base  (N, 4)  f_dc, sigmoid(opacity)
    radiance:sh_k  (N, 3)  (f_rest[:, k], f_rest[:, M + k], f_rest[:, 2M + k]), k < M

Positions and SH map exactly; rotation, scale and opacity lose bits in float32
(and the quaternion its norm), so objects the add-on imports also keep the stored
values ("exact" columns). Reading uses an exact value only where it still agrees
with its built-in (to 2e-6) and derives it from the built-in elsewhere, so edits
Blender makes to the built-ins are never undone by a stale copy. Opacity is
derived through alpha clamped to [1e-7, 1 - 1e-7] (float32 saturates the
sigmoid beyond |logit| ~ 17); scales are clamped to the smallest normal float
before the log.
"""

import numpy as np

from .native import core

BUILTIN = ("position", "rotation", "scale", "base", "sh")
EXACT = ("exact_rotation", "exact_log_scale", "exact_opacity")
SH_PER_CHANNEL = {0: 0, 1: 3, 2: 8, 3: 15}
DEGREE_OF_SH = {m: d for d, m in SH_PER_CHANNEL.items()}


def buffer_shapes(count, sh_coefficients):
    """Array shape of each built-in and exact attribute of ``count`` splats."""
    return {"position": (count, 3), "rotation": (count, 4), "scale": (count, 3), "base": (count, 4),
            "sh": (sh_coefficients, count, 3), "exact_rotation": (count, 4), "exact_log_scale": (count, 3),
            "exact_opacity": (count,)}


def new_buffers(count, sh_coefficients, names=BUILTIN + EXACT):
    """{name: empty float32 array} for the named attributes (to reuse across calls)."""
    shapes = buffer_shapes(count, sh_coefficients)
    return {name: np.empty(shapes[name], dtype=np.float32) for name in names}


def to_splat_attributes(scene, buffers, sh_first=None):
    """Fills every array in ``buffers`` (names of :data:`BUILTIN` and :data:`EXACT`) from ``scene``.

    ``buffers["sh"]`` holds every SH plane, or with ``sh_first`` the planes from there on (as many
    as its first dimension: a group of planes at a time keeps the buffers small).
    """
    _check_names(buffers, "to_splat_attributes")
    core().scene_to_blender_splats(scene, **buffers, sh_first=sh_first)
    return buffers


def _check_names(buffers, caller):
    unknown = set(buffers) - set(BUILTIN) - set(EXACT)
    if unknown:
        raise ValueError(f"{caller}: unknown attributes {sorted(unknown)}")


def new_scene(count, sh_degree, has_normals):
    """An arap_gs.Scene of ``count`` Gaussians whose arrays are not yet filled (for
    :func:`fill_scene_from_splat_attributes`)."""
    return core().Scene(int(count), int(sh_degree), bool(has_normals))


def fill_scene_from_splat_attributes(scene, arrays, sh_first=None):
    """Fills the scene's fields that the given built-in arrays hold (any of :data:`BUILTIN`, each
    exact array beside its built-in; ``sh`` as in :func:`to_splat_attributes`).

    Returns ``ignored`` as :func:`scene_from_splat_attributes` does.
    """
    _check_names(arrays, "fill_scene_from_splat_attributes")
    return core().blender_splats_to_scene(scene, **arrays, sh_first=sh_first)


def sh_degree_of(sh_coefficients):
    """The SH degree of M coefficients per channel (0, 3, 8, 15); ValueError otherwise."""
    if sh_coefficients not in DEGREE_OF_SH:
        raise ValueError(f"{sh_coefficients} SH coefficients per channel: expected 0, 3, 8 or 15 "
                         "(SH degree 0 to 3; degree 4 is not supported)")
    return DEGREE_OF_SH[sh_coefficients]


def scene_from_splat_attributes(arrays, has_normals=False):
    """A new Scene from built-in arrays (all of :data:`BUILTIN`) and any exact arrays.

    Returns (scene, ignored): ``ignored`` counts, per exact column, the Gaussians
    whose exact value no longer agreed with its built-in (and was derived instead).
    Normals and extra properties are the caller's to set.
    """
    missing = [name for name in BUILTIN if name not in arrays]
    if missing:
        raise ValueError(f"scene_from_splat_attributes: missing {', '.join(missing)}")
    count = arrays["position"].shape[0]
    scene = core().Scene(count, sh_degree_of(arrays["sh"].shape[0]), bool(has_normals))
    ignored = core().blender_splats_to_scene(scene, **arrays)
    return scene, ignored
