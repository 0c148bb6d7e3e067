"""The Blender side of ARAP-GS: the only package that imports ``bpy``.

    compat.py       the Blender API differences (3.4 - 5.0)
    adapter/        the only code touching Blender data (mesh <-> numpy <-> arap_gs.Scene)
    properties.py   what the .blend stores (edit parameters, handle roles, preferences)
    operators/      thin operators: properties -> settings -> api
    api.py          the scripting API (what the operators call)
    panels.py       the sidebar panel "ARAP-GS"
    live.py         live mode: depsgraph handler + timer
    render_engine.py  the render engine "Gaussian Splat" (F12 with the native rasterizer)

Classes are registered from one tuple, :data:`CLASSES`. Nothing here needs the
native engine to register: without it the panel says why and what to do.
"""

import bpy

from . import live, panels, properties, render_engine
from .operators import edit, io_ply, refine

CLASSES = (properties.CLASSES + io_ply.CLASSES + edit.CLASSES + refine.CLASSES + panels.CLASSES
           + render_engine.CLASSES)
MENUS = io_ply.MENUS


def register():
    for cls in CLASSES:
        bpy.utils.register_class(cls)
    properties.register_properties()
    for menu, draw in MENUS:
        menu.append(draw)
    render_engine.add_to_panels()
    live.register()


def unregister():
    live.unregister()
    render_engine.remove_from_panels()
    for menu, draw in reversed(MENUS):
        menu.remove(draw)
    properties.unregister_properties()
    for cls in reversed(CLASSES):
        bpy.utils.unregister_class(cls)
