"""Refine's progress where the artist sees it: a bar with the iteration, loss and time left in the
status bar (which a running Refine takes over) and a bar in the sidebar's Deform panel.

The modal operator (operators/refine.py) records each running job's fraction and status line in
``ui_state.REFINE_PROGRESS`` on every timer tick and hands :func:`draw_status_bar` to the
workspace's status text; both bars are drawn by ``compat.draw_progress_bar``.
"""

import bpy

from . import compat
from .ui_state import REFINE_PROGRESS

BAR_UNITS = 10  # width of the status bar's progress bar, in interface units
LAST_DRAWN = {}  # splat object name -> the fraction the status bar last drew (tests compare screenshots)


def draw_bar(layout, obj):
    """The progress bar of ``obj``'s running Refine (nothing when none runs)."""
    fraction, _ = REFINE_PROGRESS.get(obj.name, (None, ""))
    if fraction is not None:
        compat.draw_progress_bar(layout, obj.arap_gs, fraction, f"Refining {obj.name}")


def draw_status_bar(header, context):
    """The status bar while a Refine runs: per running job, its bar and its status line."""
    layout = header.layout
    for name, (fraction, status) in sorted(REFINE_PROGRESS.items()):
        obj = bpy.data.objects.get(name)
        if obj is None:
            continue
        row = layout.row(align=True)
        bar = row.row(align=True)
        bar.ui_units_x = BAR_UNITS
        compat.draw_progress_bar(bar, obj.arap_gs, fraction, name)
        LAST_DRAWN[name] = fraction
        row.label(text=status)


def show(context, name, fraction, status):
    """Records ``name``'s progress and puts the bars in the status bar (redrawn)."""
    REFINE_PROGRESS[name] = (float(fraction), status)
    if context.workspace is not None:
        context.workspace.status_text_set(draw_status_bar)


def hide(context, name):
    """``name``'s Refine ended: its bar goes; the status bar is Blender's own again when none runs."""
    REFINE_PROGRESS.pop(name, None)
    if context.workspace is None:  # None while a file is being replaced
        return
    context.workspace.status_text_set(draw_status_bar if REFINE_PROGRESS else None)
