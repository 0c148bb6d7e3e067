"""Text the 3D view shows over the scene: the Live indicator of every live splat and
the reason when the splat renderer cannot draw a view (so no view is blank silently)."""

import blf
import bpy

from . import compat, live
from .ui_state import LIVE_OBJECTS

MARGIN_PX = 14
LINE_PX = 18
LIVE_COLOUR = (1.0, 0.55, 0.2, 1.0)
PROBLEM_COLOUR = (1.0, 0.35, 0.3, 1.0)

_handle = None


def _font_size(points):
    scale = bpy.context.preferences.system.ui_scale
    compat.set_font_size(0, points, scale)
    return scale


TOOLBAR_PX = 56  # the toolbar overlapping the view's left edge, at a UI scale of 1
VIEW_TEXT_PX = 84  # the view's own text (view name, collection, grid scale) at its top left


def right_edge(region, area):
    """The x (region pixels) where the view's free space ends on the right: the sidebar's left edge
    when the sidebar overlaps the view (Region Overlap, Blender's default), else the region's edge."""
    for other in (area.regions if area is not None else ()):
        if other.type == "UI" and other.width > 1 and region.x < other.x < region.x + region.width:
            return other.x - region.x
    return region.width


def draw_lines(lines, colour, from_top, region, area=None):
    """Draws ``lines`` at the region's left, below the view's own text and right of the toolbar
    (``from_top``), or right-aligned along its bottom edge, left of the sidebar: the bottom left is
    where Blender puts the last operator's panel, which covered the Live indicator there."""
    scale = _font_size(12)
    blf.color(0, *colour)
    blf.enable(0, blf.SHADOW)
    blf.shadow(0, 3, 0.0, 0.0, 0.0, 0.8)
    right = right_edge(region, area)
    for i, line in enumerate(lines):
        if from_top:
            x, y = scale * TOOLBAR_PX, region.height - scale * (VIEW_TEXT_PX + LINE_PX * (i + 1))
        else:
            x = right - scale * MARGIN_PX - blf.dimensions(0, line)[0]
            y = scale * (MARGIN_PX + LINE_PX * (len(lines) - 1 - i))
        blf.position(0, x, y, 0)
        blf.draw(0, line)
    blf.disable(0, blf.SHADOW)


def live_status_text(name):
    """What live mode is doing for ``name``, e.g. "following (12 steps/s)": short, to fit the sidebar."""
    return live.status_text(name)


def live_lines():
    """One line per live splat object of the open file."""
    return [f"\u25cf {name}: Live, {live_status_text(name)}" for name in sorted(LIVE_OBJECTS)
            if name in bpy.data.objects]


def _draw_live():
    lines = live_lines()
    if lines and bpy.context.region is not None:
        draw_lines(lines, LIVE_COLOUR, from_top=False, region=bpy.context.region, area=bpy.context.area)


def draw_problem(message, region):
    """The render engine's reason for not drawing this view, where the image would be."""
    draw_lines(["Gaussian Splat cannot draw this view:", message], PROBLEM_COLOUR, from_top=True, region=region)


def register():
    global _handle
    if _handle is None:
        _handle = bpy.types.SpaceView3D.draw_handler_add(_draw_live, (), "WINDOW", "POST_PIXEL")


def unregister():
    global _handle
    if _handle is not None:
        bpy.types.SpaceView3D.draw_handler_remove(_handle, "WINDOW")
        _handle = None
