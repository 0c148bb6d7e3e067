"""Splat displays made by an older add-on are rebuilt when a file is opened, and once after the
add-on is enabled (a file opened before it was), so an old .blend shows what the add-on draws now
(adapter/display.upgrade_old_displays; the node layout's version is display.GROUP_VERSION)."""

import bpy
from bpy.app.handlers import persistent

from ..bridge.callback_forwarding import forward
from .adapter import display


@persistent
def on_load_post(*_args):
    display.upgrade_old_displays()


def _after_enable():
    display.upgrade_old_displays()
    return None  # once


# Persistent: a file load drops a timer that is not, and Blender 4.2 then never released the
# function it held; and held by name (bridge/callback_forwarding.py) either way.
_AFTER_ENABLE = forward(__name__, "_after_enable", 0)


def register():
    if on_load_post not in bpy.app.handlers.load_post:
        bpy.app.handlers.load_post.append(on_load_post)
    # Data cannot be changed while add-ons register at Blender's start: a moment later.
    bpy.app.timers.register(_AFTER_ENABLE, first_interval=0.0, persistent=True)


def unregister():
    if on_load_post in bpy.app.handlers.load_post:
        bpy.app.handlers.load_post.remove(on_load_post)
    if bpy.app.timers.is_registered(_AFTER_ENABLE):
        bpy.app.timers.unregister(_AFTER_ENABLE)
