"""Undo and redo across Deform, a live step, Refine and Reset restore every attribute bit for bit.

In background mode operators push no undo steps of their own, so the checks push them
where the interface would (after each operator) with ``bpy.ops.ed.undo_push``; the
window lane (tests/test_blender.py) checks Ctrl-Z through a real window's undo stack.
"""

import math

import bpy
import numpy as np
from mathutils import Vector

import splat_data as sd

PLAYBOT = "playbot/playbot_lod5.ply"


def snapshot(name):
    """Every point attribute (and the positions) of the named object, and its rest datablock's name."""
    obj = bpy.data.objects[name]
    arrays = {"position": sd.positions(obj)}
    for attr in obj.data.attributes:
        if attr.domain == "POINT" and not attr.name.startswith(".") and attr.name != "position":
            arrays[attr.name] = sd.attribute(obj, attr.name)
    rest = obj.arap_gs.rest_points if sd.is_native(obj) else obj.arap_gs.rest_mesh
    return arrays, (rest.name if rest is not None else None), obj.arap_gs.edit_token


def assert_same(a, b):
    arrays_a, rest_a, token_a = a
    arrays_b, rest_b, token_b = b
    assert sorted(arrays_a) == sorted(arrays_b)
    for key in arrays_a:
        np.testing.assert_array_equal(arrays_a[key], arrays_b[key], err_msg=key)
    assert (rest_a, token_a) == (rest_b, token_b)


def push(message):
    assert bpy.ops.ed.undo_push(message=message) == {"FINISHED"}


def playbot_with_handles(data):
    """The playbot imported (800 nodes) with an anchor at its top and a drag handle at its bottom
    (the nearest Gaussians, radius 0.4); returns the object's name and the drag handle."""
    from arap_gs.blender import api

    obj = api.import_ply(data(PLAYBOT), axis="Y_DOWN")
    obj.arap_gs.nodes = 800
    p = sd.positions(obj)
    world = lambda q: tuple(obj.matrix_world @ Vector([float(v) for v in q]))  # noqa: E731
    api.add_handle(obj, "ANCHOR", at="NEAREST", location=world(p[np.argmax(p[:, 1])]), radius=0.4)
    drag = api.add_handle(obj, "DRAG", at="NEAREST", location=world(p[np.argmin(p[:, 1])]), radius=0.4)
    return obj.name, drag


def test_undo_and_redo_restore_deform_live_and_reset_exactly(fresh, data, addon):
    from arap_gs.blender import api, live

    name, drag = playbot_with_handles(data)
    drag.location.x += 0.2
    drag.rotation_euler.y = math.radians(15)
    bpy.context.view_layer.update()
    push("handles placed")
    placed = snapshot(name)

    api.deform(bpy.data.objects[name])
    push("Deform")
    deformed = snapshot(name)
    assert np.abs(deformed[0]["position"] - placed[0]["position"]).max() > 0.05

    drag = bpy.data.objects[drag.name]
    drag.location.x += 0.1
    bpy.context.view_layer.update()
    api.live_update(bpy.data.objects[name], full=False)  # a live step: positions only
    push("live step")
    stepped = snapshot(name)
    assert np.abs(stepped[0]["position"] - deformed[0]["position"]).max() > 0.01

    api.reset(bpy.data.objects[name])
    push("Reset")
    reset = snapshot(name)
    for key, values in placed[0].items():  # Reset is exact
        np.testing.assert_array_equal(reset[0][key], values, err_msg=key)

    for expected in (stepped, deformed, placed):
        assert bpy.ops.ed.undo() == {"FINISHED"}
        assert_same(snapshot(name), expected)
    for expected in (deformed, stepped, reset):
        assert bpy.ops.ed.redo() == {"FINISHED"}
        assert_same(snapshot(name), expected)

    # Undone to the live step, Deform solves from the restored rest state with the handles there.
    assert bpy.ops.ed.undo() == {"FINISHED"}
    live.drop()
    obj = bpy.data.objects[name]
    recipe = api.recipe(obj)
    api.deform(obj)
    expected, _ = addon.deform(addon.load_ply(data(PLAYBOT)), recipe)
    np.testing.assert_array_equal(sd.positions(obj), expected.means)


def test_undo_and_redo_keep_live_mode_as_it_is(fresh, data):
    """Live is a mode of the session: Ctrl-Z after a live drag keeps it on (it once went back to
    a state with Live off, silently), and a file opened afterwards starts with nothing live."""
    from arap_gs.blender import live

    name, drag = playbot_with_handles(data)
    bpy.context.view_layer.update()
    push("handles placed")
    bpy.data.objects[name].arap_gs.live = True
    push("Live on")
    drag = bpy.data.objects[drag.name]
    drag.location.z += 0.2
    bpy.context.view_layer.update()
    assert live.tick(now=live.last_move(name) + 0.01) == {name: "live"}
    push("live drag")
    for step in (bpy.ops.ed.undo, bpy.ops.ed.undo, bpy.ops.ed.redo, bpy.ops.ed.redo):
        assert step() == {"FINISHED"}
        assert bpy.data.objects[name].arap_gs.live
    bpy.data.objects[name].arap_gs.live = False
    assert not bpy.data.objects[name].arap_gs.live and name not in live._pending
    bpy.data.objects[name].arap_gs.live = True
    bpy.ops.wm.read_homefile(use_empty=True)
    from arap_gs.blender.ui_state import LIVE_OBJECTS
    assert not LIVE_OBJECTS and not live._pending


def test_undo_and_redo_restore_refine_exactly(fresh, data, addon):
    """Refine rewrites the moved Gaussians' attributes: Undo gives back the deformed
    splat bit for bit, Redo the refined one, and Reset after Refine is exact too."""
    from arap_gs.blender import api

    name, drag = playbot_with_handles(data)
    drag.location.x += 0.2
    bpy.context.view_layer.update()
    push("handles placed")
    placed = snapshot(name)
    api.deform(bpy.data.objects[name])
    push("Deform")
    deformed = snapshot(name)
    api.refine(bpy.data.objects[name], "ORBIT", prior="none", iterations=8, size=48, orbit=4)
    push("Refine")
    refined = snapshot(name)
    changed = [k for k in refined[0] if not np.array_equal(refined[0][k], deformed[0][k])]
    assert any(k.startswith("f_dc") or k.startswith("radiance") for k in changed), changed
    api.reset(bpy.data.objects[name])
    push("Reset")
    reset = snapshot(name)
    for key, values in placed[0].items():
        np.testing.assert_array_equal(reset[0][key], values, err_msg=key)
    for expected in (refined, deformed, placed):
        assert bpy.ops.ed.undo() == {"FINISHED"}
        assert_same(snapshot(name), expected)
    for expected in (deformed, refined, reset):
        assert bpy.ops.ed.redo() == {"FINISHED"}
        assert_same(snapshot(name), expected)
