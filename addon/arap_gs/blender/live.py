"""Live mode: the splat follows its handles while they move.

A ``depsgraph_update_post`` handler only records which splat objects had a
handle moved (it sees transform updates; it never solves). A timer then does
the work on the main thread: every ``live_interval`` seconds it re-solves the
node positions with a cached coarse Deformer (the preferences' live nodes and
iterations; the factorisation is reused while the handles' kind, centre and
radius stay the same) and writes positions only; once no handle has moved for
``settle_delay`` seconds (the handle was released) the edit is solved with its
own parameters, as Deform does, and every deformed attribute (positions,
rotations, scales, SH) and the display attributes are written.

Timers never run in background mode: tests call :func:`record_updates` (or
``view_layer.update()``, which runs the handler) and :func:`tick` directly.
"""

import time

import bpy
from bpy.app.handlers import persistent

from . import properties
from .adapter import edit

# splat object name -> {"moved": time of the last handle move, "solved": time of the last live solve}
_pending = {}
_DEFAULT_INTERVAL, _DEFAULT_SETTLE = 0.05, 0.3


def _timings():
    prefs = properties.preferences()
    if prefs is None:
        return _DEFAULT_INTERVAL, _DEFAULT_SETTLE
    return prefs.live_interval, prefs.settle_delay


def _moved_splat(update):
    if not update.is_updated_transform or not isinstance(update.id, bpy.types.Object):
        return None
    obj = update.id.original
    handle = getattr(obj, "arap_gs_handle", None)
    if handle is None or not handle.is_handle or handle.splat is None:
        return None
    splat = handle.splat
    return splat if splat.arap_gs.is_splat and splat.arap_gs.live else None


def record_updates(depsgraph, now=None):
    """Notes the live splat objects whose handles moved in this depsgraph update."""
    now = time.monotonic() if now is None else now
    for update in depsgraph.updates:
        splat = _moved_splat(update)
        if splat is not None:
            entry = _pending.setdefault(splat.name, {"moved": now, "solved": -1.0})
            entry["moved"] = now


@persistent
def on_depsgraph_update(scene, depsgraph):
    record_updates(depsgraph)


def tick(now=None):
    """One timer step: live solves for moved handles, full updates for released ones.

    Returns what happened, per object: "live", "full" or an error message.
    """
    now = time.monotonic() if now is None else now
    interval, settle = _timings()
    done = {}
    for name, entry in list(_pending.items()):
        obj = bpy.data.objects.get(name)
        if obj is None or not obj.arap_gs.live:
            _pending.pop(name, None)
            continue
        try:
            if now - entry["moved"] >= settle:
                edit.live_step(obj, full=True)
                _pending.pop(name, None)
                done[name] = "full"
            elif now - entry["solved"] >= interval:
                edit.live_step(obj, full=False)
                entry["solved"] = now
                done[name] = "live"
        except (ValueError, RuntimeError, ImportError) as exc:
            _pending.pop(name, None)
            done[name] = str(exc)
            print(f"ARAP-GS live update of {name!r} failed: {exc}")
    return done


def _timer():
    tick()
    return _timings()[0]


def set_enabled(obj, enabled):
    """Called when an object's Live option changes: a first full solve, or dropping the cache."""
    if enabled:
        _pending[obj.name] = {"moved": -1e9, "solved": -1.0}
    else:
        _pending.pop(obj.name, None)
        edit.drop_live(obj.name)


def register():
    if on_depsgraph_update not in bpy.app.handlers.depsgraph_update_post:
        bpy.app.handlers.depsgraph_update_post.append(on_depsgraph_update)
    if not bpy.app.timers.is_registered(_timer):
        bpy.app.timers.register(_timer, first_interval=0.1, persistent=True)


def unregister():
    if on_depsgraph_update in bpy.app.handlers.depsgraph_update_post:
        bpy.app.handlers.depsgraph_update_post.remove(on_depsgraph_update)
    if bpy.app.timers.is_registered(_timer):
        bpy.app.timers.unregister(_timer)
    _pending.clear()
    edit.drop_live()
