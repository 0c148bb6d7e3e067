"""The Blender side of ARAP-GS: the only package that imports ``bpy``.

    compat.py       the Blender API differences (3.4 - 5.3)
    adapter/        the only code touching Blender data (splat data <-> numpy <-> arap_gs.Scene):
                    native splat point clouds (5.3+) or meshes with a Geometry Nodes display
    properties.py   what the .blend stores (edit parameters, handle roles)
    preferences.py  the add-on preferences
    operators/      thin operators: properties -> settings -> api
    api.py          the scripting API (what the operators call)
    selection.py    which splat object the user acts on
    ui_state.py     what the interface shows but the .blend does not keep
    panels.py       the sidebar panel "ARAP-GS" (drawing only); text_fit.py wraps its labels
    view_notices.py text over the 3D view: the Live indicator, why a view cannot be drawn
    colour_overlay.py  the splats' colours in Solid shading (below 5.3)
    display_upgrade.py  displays of files made by an older add-on rebuilt on opening
    refine_progress.py  Refine's progress bars (status bar, sidebar)
    live.py         live mode: depsgraph handler, timer, the cached live solvers
    timeline.py     animated handles: each frame's deformation (frame handler; exact, coarse or baked); live_watch.py
                    whether a handle is still held (for the Live indicator)
    render_engine.py  the render engine "Gaussian Splat" (F12 with the native rasterizer)

Classes are registered from one tuple, :data:`CLASSES`. Nothing here needs the
native engine to register: without it the panel says why and what to do.
"""

import bpy

from . import (colour_overlay, display_upgrade, live, live_watch, panels, preferences, properties,
               render_engine, selection_outline, timeline, view_notices)
from .operators import animation, edit, io_ply, refine

CLASSES = (properties.CLASSES + preferences.CLASSES + io_ply.CLASSES + edit.CLASSES + refine.CLASSES
           + animation.CLASSES + panels.CLASSES + render_engine.CLASSES + live_watch.CLASSES)
MENUS = io_ply.MENUS


def register():
    for cls in CLASSES:
        bpy.utils.register_class(cls)
    properties.register_properties()
    for menu, draw in MENUS:
        menu.append(draw)
    render_engine.add_to_panels()
    live.register()
    timeline.register()
    view_notices.register()
    selection_outline.register()
    colour_overlay.register()
    display_upgrade.register()


def unregister():
    display_upgrade.unregister()
    colour_overlay.unregister()
    selection_outline.unregister()
    view_notices.unregister()
    timeline.unregister()
    live.unregister()
    render_engine.remove_from_panels()
    for menu, draw in reversed(MENUS):
        menu.remove(draw)
    properties.unregister_properties()
    for cls in reversed(CLASSES):
        bpy.utils.unregister_class(cls)
