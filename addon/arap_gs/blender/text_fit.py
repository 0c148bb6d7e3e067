"""Sidebar text that fits the sidebar: labels wrapped at the region's width, measured
with the interface font, so nothing is elided ("biker.deco…") at the default width."""

import textwrap

import bpy

from ..bridge.line_breaks import fit_lines
from . import compat

PANEL_MARGIN_PX = 56   # panel and box borders on both sides and the label's own padding, at a UI scale of 1
# (46 left a label a pixel too wide at 3.4.1's scale 1.04: Blender cut "Following (a step every 1.1 s)")
ICON_PX = 22           # a label's icon and its gap, at a UI scale of 1


def _ui_scale(context):
    return (context or bpy.context).preferences.system.ui_scale


def text_width(text, context=None):
    """Width in pixels of ``text`` in the sidebar's label font."""
    import blf

    prefs = (context or bpy.context).preferences
    scale, points = prefs.system.ui_scale, prefs.ui_styles[0].widget_label.points
    compat.set_font_size(0, points, scale)
    return blf.dimensions(0, text)[0]


def available_width(context, icon=True):
    """Pixels a label may take in the current region."""
    scale = _ui_scale(context)
    width = context.region.width if context is not None and context.region is not None else 280
    return width - scale * (PANEL_MARGIN_PX + (ICON_PX if icon else 0))


def label_lines(context, text, icon=True):
    """The lines a label of ``text`` takes in the current region."""
    try:
        width = available_width(context, icon)
        return fit_lines(text, width, lambda s: text_width(s, context))
    except (ImportError, AttributeError, RuntimeError):  # no font available: wrap by characters
        return textwrap.wrap(text, 28) or [""]


def draw_label(layout, context, text, icon="NONE"):
    """A label that wraps instead of being cut; the icon on its first line."""
    for i, line in enumerate(label_lines(context, text, icon != "NONE")):
        layout.label(text=line, icon=icon if i == 0 else ("BLANK1" if icon != "NONE" else "NONE"))
