"""Whether the artist still holds a live splat's handle, for the Live indicator (bridge/live_status.py).

Blender tells Python nothing about a running grab in 3.x (Window.modal_operators came in 4.2), but
two things show its end: a grab, a gizmo drag and a tweak drag each register their operator when
they finish (WindowManager.operators gets a new last entry), and a grab consumes the mouse events,
so a modal operator of this add-on that lets every event pass sees none while the handle is held
and sees the next one after (the release of a click that confirmed a grab, the next mouse move).
:func:`held` says a drag is held until one of the two happens after its first move. The watcher
runs while some splat is live and a window exists (started by live mode's timer); without a window
(background mode, scripts) it is not known and the indicator does not claim a held handle.
"""

import time

import bpy

from . import ui_state

_watch = {"running": False, "last_input": None}


def last_operator():
    """What identifies the last operator Blender registered (it changes when another one finishes)."""
    operators = bpy.context.window_manager.operators
    return (len(operators), operators[-1].as_pointer()) if len(operators) else (0, 0)


def is_input(event_type):
    """Events a grab consumes (the mouse, keys); the window's timers pass through it."""
    return not event_type.startswith("TIMER") and event_type not in ("NONE", "WINDOW_DEACTIVATE")


class ARAPGS_OT_live_watch(bpy.types.Operator):
    """Watch the events a window passes on while a splat is live (internal)"""

    bl_idname = "arap_gs.live_watch"
    bl_label = "Live Watch"
    bl_options = {"INTERNAL"}

    def invoke(self, context, event):
        context.window_manager.modal_handler_add(self)
        _watch["running"] = True
        return {"RUNNING_MODAL"}

    def modal(self, context, event):
        if not ui_state.LIVE_OBJECTS:
            _watch["running"] = False
            return {"CANCELLED", "PASS_THROUGH"}
        if is_input(event.type):
            _watch["last_input"] = time.monotonic()
        return {"PASS_THROUGH"}

    def cancel(self, context):
        _watch["running"] = False  # a file was opened, or the window closed


def ensure_running():
    """Starts the watcher in the first window while some splat is live (from a timer, which has no
    window of its own); does nothing without a window."""
    if _watch["running"] or not ui_state.LIVE_OBJECTS:
        return
    windows = bpy.context.window_manager.windows
    if bpy.app.background or not windows:
        return
    with bpy.context.temp_override(window=windows[0]):
        bpy.ops.arap_gs.live_watch("INVOKE_DEFAULT")


def moved(status, now):
    """A handle of the splat whose live status is ``status`` moved at ``now``: the first move of a
    drag notes which operator Blender had registered last."""
    status["last_move"] = now
    if status.get("drag_started_after") is None:
        status["drag_started_after"] = last_operator()


def held(status):
    """True while the drag that moved the splat goes on, False once it ended (and the next move
    starts a new drag), None when it cannot be known (no watcher: no window)."""
    if not _watch["running"] or status.get("last_move") is None:
        return None
    started_after = status.get("drag_started_after")
    ended = ((_watch["last_input"] is not None and _watch["last_input"] > status["last_move"])
             or (started_after is not None and last_operator() != started_after))
    if ended:
        status["drag_started_after"] = None
        return False
    return started_after is not None


CLASSES = (ARAPGS_OT_live_watch,)
