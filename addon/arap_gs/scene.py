"""Gaussian scenes: loading, saving, creating from arrays, summarising.

A :class:`Scene` holds the attributes of a 3DGS scene as the standard PLY stores
them (before activation). Its array properties are numpy *views* of the engine's
memory (no copies); assigning to a property copies the new values in::

    means       (N, 3) float32   centres, in the file's own world frame
    normals     (N, 3) float32   or None when the file has none
    f_dc        (N, 3) float32   SH band 0, RGB
    f_rest      (N, 3*M) float32 SH bands 1..deg, channel-major: f_rest[:, c*M + k],
                                 M = (deg+1)**2 - 1
    opacity     (N,) float32     logit of opacity
    log_scales  (N, 3) float32   log standard deviations along the local axes
    rotations   (N, 4) float32   quaternions (w, x, y, z), as stored (may be un-normalised)

Properties the engine does not interpret are kept verbatim (``extra_names``,
``extra(name)``) and written back in their place.
"""

import os

import numpy as np

from . import _validate as check
from .native import core

__all__ = ["Scene", "load_splats", "save_splats", "splat_format", "load_ply", "save_ply", "scene_info",
           "scene_from_arrays"]

# The formats load_splats reads and save_splats writes (docs/conventions.md has what each keeps).
FORMATS = ("ply", "compressed-ply", "splat", "spz", "sog", "gltf")


def __getattr__(name):
    if name == "Scene":
        return core().Scene
    raise AttributeError(name)


def load_splats(path, drop_nonfinite=False, lod_level=None, return_info=False, max_gaussians=None):
    """Reads a splat scene in any supported format, recognised by its contents.

    Formats: the standard 3DGS PLY (binary or ASCII), PlayCanvas compressed PLY,
    antimatter15 ``.splat``, Niantic SPZ (v1 to v4), PlayCanvas SOG (a ``.sog``
    zip, a folder with ``meta.json``, or the ``meta.json`` itself) and glTF 2.0 with
    ``KHR_gaussian_splatting`` (``.glb``, or ``.gltf`` with its buffers beside it or in
    data URIs; every splat primitive the scene's nodes place, moved by its node). Every format
    arrives in the engine's convention (the PLY's attributes and axes; SPZ's
    y-up, z-back axes and glTF's y-up, z-front axes are turned back). ``lod_level`` picks a level of a SOG
    level-of-detail set (default the finest). Raises ValueError naming the file
    for anything unreadable. With ``return_info`` returns ``(scene, info)``: info
    has ``format``, ``detail``, ``dropped_nonfinite`` and ``lod_levels``.

    The memory rule: a compressed file (SPZ, SOG) may decode to at most 64 times
    its size on disk (real captures reach under 14x); a file declaring more is
    refused before anything is allocated. ``max_gaussians`` replaces the rule by a
    count: at most that many Gaussians are read, whatever the file's size.
    ``path`` may be ``str``, ``bytes`` or ``os.PathLike`` (names that are not UTF-8
    included).
    """
    level = -1 if lod_level is None else check.integer(lod_level, "lod_level", minimum=0)
    limit = check.max_gaussians(max_gaussians)
    scene, info = core().read_scene(check.path(path), bool(drop_nonfinite), level, limit)
    return (scene, info) if return_info else scene


def save_splats(scene, path, format=None, sh_degree=None, ascii=False, keep_source_layout=True, spz_version=4,
                gltf_rotation="float", gltf_compression="none"):
    """Writes ``scene`` in the format its name asks for, or in ``format``.

    Names: ``.ply``, ``.compressed.ply``, ``.splat``, ``.spz``, ``.sog`` (a zip),
    ``meta.json`` (a SOG folder, the file's folder), ``.glb`` and ``.gltf`` (glTF
    with ``KHR_gaussian_splatting``; a ``.gltf`` gets its buffer as ``NAME.bin``
    beside it). ``sh_degree`` writes at most that many SH bands (formats that hold
    fewer cut them: ``.splat`` keeps none). ``ascii`` and ``keep_source_layout`` are
    as in :func:`save_ply`; ``spz_version`` is 3 or 4; ``gltf_rotation`` is
    ``"float"`` or ``"short"`` (normalized 16-bit quaternions); ``gltf_compression="spz"``
    stores the splats as one SPZ blob (the draft ``KHR_gaussian_splatting_compression_spz_2``,
    SPZ version 2 inside; quantised as SPZ is). The file appears only once complete.
    """
    if format is not None and format not in FORMATS:
        check.refuse("format", "one of " + ", ".join(FORMATS), format)
    degree = -1 if sh_degree is None else check.integer(sh_degree, "sh_degree", minimum=0, maximum=3)
    version = check.integer(spz_version, "spz_version", minimum=3, maximum=4)
    if gltf_rotation not in ("float", "short"):
        check.refuse("gltf_rotation", "'float' or 'short'", gltf_rotation)
    if gltf_compression not in ("none", "spz"):
        check.refuse("gltf_compression", "'none' or 'spz'", gltf_compression)
    core().write_scene(check.scene(scene), check.path(path), format or "", degree, bool(ascii),
                       bool(keep_source_layout), version, gltf_rotation == "short", gltf_compression == "spz")


def splat_format(path):
    """The format of an existing file or folder, from its contents (one of ``FORMATS``)."""
    return core().detect_scene_format(check.path(path))


def load_ply(path, drop_nonfinite=False, return_info=False, max_gaussians=None):
    """Reads a standard 3DGS PLY (binary or ASCII).

    Raises ValueError naming the file for anything that is not a readable 3DGS
    scene. Gaussians with NaN/Inf values are an error unless ``drop_nonfinite``.
    With ``return_info`` returns ``(scene, info)`` where info has the file
    ``format`` and the number of ``dropped_nonfinite`` Gaussians.
    """
    scene, info = core().read_ply(check.path(path), bool(drop_nonfinite), check.max_gaussians(max_gaussians))
    return (scene, info) if return_info else scene


def save_ply(scene, path, ascii=False, keep_source_layout=True):
    """Writes ``scene`` as PLY through a temporary file renamed into place.

    With ``keep_source_layout`` a scene read from a file is written with that
    file's property order, types and comments (an unchanged scene then gives
    the same bytes); otherwise, and for scenes made in memory, the standard
    3DGS layout followed by the extra properties.
    """
    core().write_ply(check.scene(scene), check.path(path), bool(ascii), bool(keep_source_layout))


def scene_from_arrays(means, f_dc, opacity, log_scales, rotations, f_rest=None, normals=None):
    """Builds a Scene from numpy arrays (shapes as in the module docstring).

    The SH degree follows from ``f_rest``'s width (0, 9, 24 or 45 columns).
    """
    means = check.array_of_shape(means, "means", (None, 3))
    n = means.shape[0]
    if f_rest is not None:
        f_rest = np.asarray(f_rest, dtype=np.float32)
    # (N, 3M), or a flat array of N * 3M values; an empty scene keeps its (0, 3M) width.
    rest_width = 0 if f_rest is None else f_rest.shape[1] if f_rest.ndim == 2 else (f_rest.size // n if n else 0)
    degrees = {0: 0, 9: 1, 24: 2, 45: 3}
    if rest_width not in degrees:
        check.refuse("f_rest", "0, 9, 24 or 45 columns", rest_width)
    scene = core().Scene(n, degrees[rest_width], normals is not None)
    scene.means = means
    scene.f_dc = f_dc
    scene.opacity = np.asarray(opacity, dtype=np.float32).reshape(n)
    scene.log_scales = log_scales
    scene.rotations = rotations
    if rest_width:
        scene.f_rest = f_rest.reshape(n, rest_width)
    if normals is not None:
        scene.normals = normals
    return scene


def _bytes_on_disk(path):
    """A file's size, or the total of a folder's files (a SOG folder)."""
    if not os.path.isdir(path):
        return os.path.getsize(path)
    return sum(entry.stat().st_size for entry in os.scandir(path) if entry.is_file())


def scene_info(scene, path=None):
    """A JSON-ready summary: count, SH degree, bounds, normals, extra properties."""
    check.scene(scene)
    info = {
        "count": int(scene.count),
        "sh_degree": int(scene.sh_degree),
        "has_normals": bool(scene.has_normals),
        "extra_properties": list(scene.extra_names),
        "memory_bytes": int(scene.memory_bytes),
    }
    if scene.count:
        m = scene.means
        info["bounds"] = {"min": m.min(axis=0).tolist(), "max": m.max(axis=0).tolist()}
    else:
        info["bounds"] = None
    if path is not None:
        info["path"] = os.fspath(path)
        info["file_bytes"] = _bytes_on_disk(path)
    return info
