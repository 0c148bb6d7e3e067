"""Deterministic frames: one edit's precompute, any frame solved as a fresh ``deform`` would solve it.

A :class:`Deformer` re-solving moved handles starts from its last solution (a live drag wants
that), so what it gives for a frame depends on the frames solved before. A frame solver asks
every solve to start afresh (``warm_start=False``: the recipe's start, identity rotations for
the iterative rotation fit) and reuses only what does not depend on the handles' motion: the
region, node sampling, graph, binding and the factorisation of the constrained nodes (the same
for every frame, since a track's handles keep their kinds, centres and radii). A frame's splat
is then bit for bit ``arap_gs.deform(scene, that frame's recipe)``, in any order of frames and
in any process (tests/test_animation_frames.py).
"""

import json

from ..deformation import Deformer, parse_recipe
from .track import Track, edit_part


class FrameSolver:
    """Solves the frames of one edit on one rest scene.

    ``edit``: a :class:`Track`, or any recipe of the edit (dict, file or parsed; its handles'
    motion is ignored: each frame brings its own). ``progress(stage, fraction)`` as for
    :class:`Deformer` (returning True cancels with ``arap_gs.Cancelled``).
    """

    def __init__(self, scene, edit, progress=None):
        recipe = edit.edit_recipe() if isinstance(edit, Track) else parse_recipe(edit, "edit")
        self.scene = scene
        self.edit = edit_part(json.loads(recipe.to_json()))
        self.deformer = Deformer(scene, recipe, progress)
        # The rows every frame writes (the edit's region): the rest holds the others, bit for bit.
        self.rows = self.deformer.region_indices

    def solve(self, recipe):
        """Solves one frame's recipe (a parsed recipe, a dict or a file with this solver's edit).

        Returns the solve's report. ValueError when the recipe's edit part (parameters, region,
        handles' kinds, centres, radii) is not this solver's: build a new FrameSolver then.
        """
        parsed = parse_recipe(recipe, "frame recipe")
        edit = edit_part(json.loads(parsed.to_json()))
        if edit != self.edit:
            raise ValueError("frame recipe: its edit (parameters, region or the handles' kinds, centres and radii) "
                             "is not the one this FrameSolver was made for; make a FrameSolver for it")
        return self.deformer.solve(parsed, warm_start=False)

    def deform(self, recipe, out=None):
        """The frame's deformed scene: ``out`` (default a copy of the rest scene) with every deformed
        field written (means, rotations, log-scales, SH), as ``arap_gs.deform`` writes them."""
        self.solve(recipe)
        if out is None:
            out = self.scene.copy()
        self.deformer.apply(out)
        return out

    def report(self):
        """The Deformer's report of the last frame."""
        return self.deformer.report()
