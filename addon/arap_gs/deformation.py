"""Deformation: the ARAP edit of a scene, one-shot or interactive.

An edit is a *recipe* (a dict, or a JSON file; see docs/recipes.md). All
positions, radii and translations in it are in the scene's own frame (the
PLY's axes). A drag handle moves every node within ``radius`` of ``center`` by
``p -> center + translate + R @ diag(scale) @ (p - center)``; anchors keep their
nodes fixed.

One-shot::

    edited, report = arap_gs.deform(scene, recipe)

Interactive (precompute once, re-solve on every drag, reusing the factorisation
while the handles' kind, centre and radius stay the same)::

    d = arap_gs.Deformer(scene, recipe)
    d.solve()                       # the recipe's handles
    out = scene.copy(); d.apply(out)
    d.solve(new_handles)            # moved handles
    d.apply(out, positions_only=True)
"""

import json
import os

import numpy as np

from . import _validate as check
from .native import core

__all__ = ["deform", "Deformer", "load_recipe", "validate_recipe", "transform_scene", "rotate_sh", "knn",
           "ArapSolver"]


def parse_recipe(recipe, source="recipe"):
    """The engine's parsed recipe (``_core.Recipe``) of a recipe dict or a JSON file's path.

    The recipe crosses into the engine once: :class:`Deformer` and :func:`deform` take the result as it
    is, so a caller that checks a recipe early (the CLI) does not have it parsed again. A parsed recipe
    is returned unchanged. Raises ValueError naming ``source`` (or the file) and the offending key.
    """
    if isinstance(recipe, core().Recipe):
        return recipe
    if isinstance(recipe, (str, bytes, os.PathLike)):
        return core().parse_recipe(check.read_text_file(recipe, "recipe"), check.shown_path(recipe))
    if not isinstance(recipe, dict):
        raise ValueError(f"{source}: expected a dict or a path to a JSON file, got {type(recipe).__name__}")
    return core().parse_recipe(_json_text(recipe, source), source)


def _json_text(value, source):
    try:
        return json.dumps(value, allow_nan=False, default=_numpy_to_json)
    except (TypeError, ValueError) as exc:
        raise ValueError(f"{source}: cannot be written as JSON ({exc})") from None


def _numpy_to_json(value):
    # numpy scalars and arrays are accepted wherever the recipe wants numbers
    if isinstance(value, np.generic):
        return value.item()
    if isinstance(value, np.ndarray):
        return value.tolist()
    raise TypeError(f"Object of type {type(value).__name__} is not JSON serializable")


def load_recipe(path):
    """Reads a recipe JSON file, validates it and returns it with defaults filled in."""
    return json.loads(parse_recipe(check.path(path)).to_json())


def validate_recipe(recipe):
    """Checks a recipe dict; returns it with every field spelled out (rotations as quaternions).

    Raises ValueError naming the offending key, e.g. ``recipe.handles[1].radius: must be >= 0``.
    """
    return json.loads(parse_recipe(recipe).to_json())


class Deformer:
    """An edit of ``scene`` prepared for repeated solves (see the module docstring).

    Attributes after a solve (n nodes, N Gaussians, all in the scene frame):
      node_indices (n,) int64      scene index of each ARAP node
      node_rest (n, 3) float64     node rest positions
      node_positions (n, 3)        deformed node positions
      node_rotations (n, 3, 3)     per-node rotations R_i
      region_indices (m,) int64    Gaussians inside the edit region
      displacement() (N,) float32  |p' - p| after the last full apply
    """

    def __init__(self, scene, recipe, progress=None):
        self.scene = scene
        self._native = core().Deformer(scene, parse_recipe(recipe), progress)
        self.last_solve = None

    def solve(self, handles=None, warm_start=True):
        """Solves for ``handles`` (a list of handle dicts, or a parsed recipe's handles; default the
        recipe's). Returns the solve's report.

        With ``warm_start`` a solve for moved handles (same kinds, centres and radii) starts from
        the last solution, which a live drag wants; its result then depends on what was solved
        before. ``warm_start=False`` starts as a fresh Deformer does, reusing only the precompute
        and the factorisation: the result is bit for bit ``deform``'s for these handles, in any
        order of solves (animation frames; see arap_gs.animation).
        """
        if handles is None or isinstance(handles, core().Recipe):
            native_handles = handles
        else:
            native_handles = _json_text(list(handles), "handles")
        self.last_solve = json.loads(self._native.solve(native_handles, bool(warm_start)))
        return self.last_solve

    def apply(self, out, part="all", positions_only=False):
        """Writes the deformed means, rotations, log-scales and SH into ``out`` (a Scene like the rest scene).

        ``part``: "all"; "pose" (means, rotations and log-scales; SH left as they are: a
        live preview's cheaper step); or "positions" (means only; ``positions_only=True``
        says the same). Gaussians outside the region get the rest values; f_dc, opacity,
        normals and extras are not touched, so ``out`` normally starts as ``scene.copy()``.
        """
        self._native.apply(out, "positions" if positions_only else part)

    def transform_points(self, points):
        """(n, 3) float64: ``points`` (an (n, 3) array in the scene's frame) moved by the last solve.

        Each point moves as a Gaussian at its place moves (its nearest nodes, the same weights
        and blend as :meth:`apply`, positions only): inside the recipe's region it follows the
        nodes, outside it keeps its place; before a solve every point stays. This lets a mesh, a
        camera or any other point set follow the same deformation as the splat.
        """
        return self._native.transform_points(points)

    def report(self):
        """Everything measured so far: parameters, timings, energies, counts, warnings."""
        return json.loads(self._native.report())

    def displacement(self):
        return self._native.displacement

    node_indices = property(lambda self: self._native.node_indices)
    region_indices = property(lambda self: self._native.region_indices)
    node_rest = property(lambda self: self._native.node_rest)
    node_positions = property(lambda self: self._native.node_positions)
    node_rotations = property(lambda self: self._native.node_rotations)


def deform(scene, recipe, out=None, progress=None):
    """Applies a recipe to ``scene``; returns ``(edited_scene, report)``.

    ``out`` is the scene to write into (``scene`` itself edits in place); by default a copy.
    ``progress(stage, fraction)`` is called at each stage and ARAP iteration; returning
    True cancels with ``arap_gs.Cancelled`` (``scene`` and ``out`` are then unchanged).
    """
    d = Deformer(scene, recipe, progress)
    d.solve()
    if out is None:
        out = scene.copy()
    d.apply(out)
    return out, d.report()


def transform_scene(scene, matrix):
    """Applies a 4x4 affine matrix to ``scene`` in place: positions, quaternions, log-scales, SH.

    A rotation (with uniform scale) rotates quaternions and SH exactly; any other
    (non-mirroring) linear part transforms covariances.
    """
    core().transform_scene(scene, np.asarray(matrix, dtype=np.float64).reshape(4, 4))
    return scene


def rotate_sh(coeffs, R):
    """SH bands 1..3 rotated so that colour'(R d) = colour(d).

    coeffs: (N, 3M) float32 channel-major (M = 3, 8 or 15); R: (3, 3) or (N, 3, 3). Returns a new array.
    """
    return core().rotate_sh(coeffs, R)


def knn(points, queries, k):
    """(indices (M, k) int32, squared distances (M, k) float32) of the k nearest points of each query."""
    return core().knn(points, queries, int(k))


def __getattr__(name):
    if name == "ArapSolver":
        return core().ArapSolver
    raise AttributeError(name)
