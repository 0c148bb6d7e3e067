"""Whether a 3D view draws Blender's selection outline, as it enters and leaves the splat engine's
Rendered shading.

Blender outlines a selected object along every edge of its display geometry. A splat's display
is thousands of separate shards or points, so in Rendered shading the outline is an orange mesh
over the whole splat, hiding the image the engine draws. In that shading the outline is
switched off (the selected splats get a bounding box instead); when the view leaves it, the
outline comes back as it was. An artist who switches the outline on again in Rendered shading
keeps it: the keeper never fights a choice made after its own.
"""


class OutlineKeeper:
    """Per view (any hashable key): what to set the view's "Outline Selected" to, if anything."""

    def __init__(self):
        self._switched_off = set()  # views whose outline this keeper turned off
        self._left_alone = set()    # views in Rendered shading whose artist turned it back on

    def decide(self, view, rendered_by_splats, outline_on):
        """The new value for the view's outline (True or False), or None to leave it."""
        if rendered_by_splats:
            if view in self._left_alone:
                return None
            if outline_on:
                if view in self._switched_off:  # switched on again after we switched it off
                    self._switched_off.discard(view)
                    self._left_alone.add(view)
                    return None
                self._switched_off.add(view)
                return False
            return None
        self._left_alone.discard(view)
        if view in self._switched_off:
            self._switched_off.discard(view)
            return True
        return None

    def forget(self):
        """A file was opened: its views are new ones."""
        self._switched_off.clear()
        self._left_alone.clear()
