"""Whether a 3D view draws Blender's selection outline, as it enters and leaves a shading that shows
a selected splat's colours.

Blender outlines a selected object along every edge of its display geometry. A splat's display
is thousands of separate shards or points, so where the view shows the splat's colours (Rendered
shading, whichever engine draws it, and Material Preview) the outline is an orange mesh or speckle
over the whole splat, hiding its image. There, while a selected splat is shown, the outline is
switched off (the selected splats get a bounding box instead); when the view leaves that state,
the outline comes back as it was. An artist who switches the outline on again keeps it: the keeper
never fights a choice made after its own.
"""

IMAGE_SHADINGS = ("RENDERED", "MATERIAL")  # the shadings that show a splat's colours, not its display


def hides_outline(shading_type, selected_splat_shown):
    """Whether a view in ``shading_type`` should draw no selection outline: it shows a selected
    splat's colours (a selected mesh splat is visible in it)."""
    return shading_type in IMAGE_SHADINGS and selected_splat_shown


class OutlineKeeper:
    """Per view (any hashable key): what to set the view's "Outline Selected" to, if anything."""

    def __init__(self):
        self._switched_off = set()  # views whose outline this keeper turned off
        self._left_alone = set()    # views in Rendered shading whose artist turned it back on

    def decide(self, view, hide, outline_on):
        """The new value for the view's outline (True or False), or None to leave it; ``hide``: the view
        is in the state where the outline is off (:func:`hides_outline`)."""
        if hide:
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
