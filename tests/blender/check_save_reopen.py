"""Saving a .blend after Deform, a live step and Refine, and opening it again, gives back the
same Gaussians (every attribute, bit for bit), the same rest copies and the same handles;
Reset in the reopened file still restores the imported splat exactly."""

import bpy
import numpy as np

import splat_data as sd
from check_undo import assert_same, playbot_with_handles, snapshot


def handle_state(name):
    """Per handle of the named splat: its world matrix, rest pose, kind and radius."""
    from arap_gs.blender import api

    state = {}
    for empty in api.handles(bpy.data.objects[name]):
        h = empty.arap_gs_handle
        state[empty.name] = (np.array(empty.matrix_world), np.array(h.rest_matrix), h.kind,
                             empty.empty_display_size, empty.parent.name)
    return state


def assert_same_handles(a, b):
    assert sorted(a) == sorted(b)
    for name in a:
        for x, y in zip(a[name], b[name]):
            np.testing.assert_array_equal(np.asarray(x), np.asarray(y), err_msg=name)


def save_and_reopen(path, name):
    """Saves the session to ``path``, opens it again; returns (snapshot, handles) before and after."""
    before = snapshot(name), handle_state(name)
    assert bpy.ops.wm.save_as_mainfile(filepath=str(path)) == {"FINISHED"}
    assert bpy.ops.wm.open_mainfile(filepath=str(path)) == {"FINISHED"}
    return before, (snapshot(name), handle_state(name))


def test_saving_and_reopening_after_deform_live_and_refine_restores_everything(fresh, data, tmp_path):
    from arap_gs.blender import api

    name, drag = playbot_with_handles(data)
    drag_name = drag.name  # the objects are new ones after each reopen: found by name
    bpy.context.view_layer.update()
    imported = snapshot(name)

    drag.location.x += 0.2
    bpy.context.view_layer.update()
    api.deform(bpy.data.objects[name])
    (deformed, handles), (reopened, reopened_handles) = save_and_reopen(tmp_path / "deformed.blend", name)
    assert np.abs(deformed[0]["position"] - imported[0]["position"]).max() > 0.05
    assert_same(reopened, deformed)
    assert_same_handles(reopened_handles, handles)

    drag = bpy.data.objects[drag_name]
    drag.location.x += 0.1
    bpy.context.view_layer.update()
    api.live_update(bpy.data.objects[name], full=False)
    (stepped, handles), (reopened, reopened_handles) = save_and_reopen(tmp_path / "live.blend", name)
    assert np.abs(stepped[0]["position"] - deformed[0]["position"]).max() > 0.01
    assert_same(reopened, stepped)
    assert_same_handles(reopened_handles, handles)

    api.deform(bpy.data.objects[name])
    api.refine(bpy.data.objects[name], "ORBIT", prior="none", iterations=8, size=48, orbit=4)
    (refined, handles), (reopened, reopened_handles) = save_and_reopen(tmp_path / "refined.blend", name)
    assert any(not np.array_equal(refined[0][k], stepped[0][k]) for k in refined[0] if k != "position")
    assert_same(reopened, refined)
    assert_same_handles(reopened_handles, handles)

    assert api.reset(bpy.data.objects[name])
    reset = snapshot(name)
    for key, values in imported[0].items():
        np.testing.assert_array_equal(reset[0][key], values, err_msg=key)
    assert sd.positions(bpy.data.objects[name]).shape == imported[0]["position"].shape
