"""Handles, deformation, Reset and live mode, as a user drives them (operators)."""

import json
import math

import bpy
import numpy as np
import pytest
from mathutils import Euler, Matrix, Vector
from splat_data import column, positions, select_points

FRUIT = "fruit_drops/fruit_drops_minimal.ply"
PLAYBOT = "playbot/playbot_lod4.ply"


def import_splat(path, axis="Y_DOWN"):
    assert bpy.ops.arap_gs.import_ply(filepath=str(path), axis=axis) == {"FINISHED"}
    obj = bpy.context.active_object
    obj.arap_gs.nodes = 1500  # small scenes: a fast, still well-connected graph
    return obj


def world(obj, local_point):
    return obj.matrix_world @ Vector([float(v) for v in local_point])


def add_handle(obj, kind, world_point, at="CURSOR", radius=0.0):
    bpy.context.scene.cursor.location = world_point
    bpy.context.view_layer.objects.active = obj
    assert bpy.ops.arap_gs.add_handle(kind=kind, at=at, radius=radius) == {"FINISHED"}
    return bpy.context.active_object


def place_handles(obj, radius):
    """An anchor at one end of the splat (along its longest axis), a drag at the other."""
    p = positions(obj)
    axis = int(np.argmax(np.ptp(p, axis=0)))
    low, high = p[np.argmin(p[:, axis])], p[np.argmax(p[:, axis])]
    anchor = add_handle(obj, "ANCHOR", world(obj, low), at="NEAREST", radius=radius)
    drag = add_handle(obj, "DRAG", world(obj, high), at="NEAREST", radius=radius)
    return anchor, drag, low, high


def drag_handle(drag, translate_world, rotate_world_euler):
    rotation = Euler(rotate_world_euler, "XYZ").to_matrix().to_4x4()
    location = drag.matrix_world.translation.copy()
    drag.matrix_world = (Matrix.Translation(location + Vector(translate_world)) @ rotation
                         @ Matrix.Translation(-location) @ drag.matrix_world)
    bpy.context.view_layer.update()


def engine_result(addon, path, recipe):
    scene = addon.load_ply(path)
    edited, _ = addon.deform(scene, recipe)
    return edited


def assert_matches_scene(obj, scene, atol=0.0):
    np.testing.assert_allclose(positions(obj), scene.means, atol=atol, rtol=0)
    last = scene.f_rest.shape[1] - 1
    for name, values in (("rot_0", scene.rotations[:, 0]), ("rot_3", scene.rotations[:, 3]),
                         ("scale_1", scene.log_scales[:, 1]), ("f_rest_5", scene.f_rest[:, 5]),
                         (f"f_rest_{last}", scene.f_rest[:, last]), ("opacity", scene.opacity)):
        np.testing.assert_allclose(column(obj, name), values, atol=atol, rtol=0, err_msg=name)


def test_handles_are_parented_empties_with_their_rest_pose(fresh, data):
    obj = import_splat(data(FRUIT))
    anchor, drag, low, high = place_handles(obj, radius=0.05)
    assert anchor.parent == obj and drag.parent == obj
    assert anchor.empty_display_type == "CUBE" and drag.empty_display_type == "SPHERE"
    assert anchor.empty_display_size == pytest.approx(0.05)
    rest = np.array(drag.arap_gs_handle.rest_matrix).reshape(4, 4)
    np.testing.assert_allclose(rest[:3, 3], high, atol=1e-6)  # snapped to the Gaussian, in the splat frame
    # aligned with the world's axes: in the splat frame, the inverse of the object's rotation
    np.testing.assert_allclose(rest[:3, :3], np.array(obj.matrix_world)[:3, :3].T, atol=1e-7)
    from arap_gs.blender import api
    assert [h.name for h in api.handles(obj)] == sorted([anchor.name, drag.name])


def test_handle_coordinates_read_and_move_in_world_axes(fresh, data):
    """On a splat imported Y-down (rotated -90 degrees about X), a handle's Location is its world
    position, and raising it along the world's Z raises it, as the 3D view shows it."""
    from arap_gs.blender import api

    obj = import_splat(data(FRUIT))
    obj.location = (0.5, -0.25, 1.0)
    obj.scale = (2.0, 2.0, 2.0)
    bpy.context.view_layer.update()
    p = positions(obj)
    top = world(obj, p[np.argmax(p[:, 2])])
    drag = add_handle(obj, "DRAG", top, at="CURSOR", radius=0.1)
    bpy.context.view_layer.update()
    np.testing.assert_allclose(np.array(drag.location), np.array(top), atol=1e-6)
    np.testing.assert_allclose(np.array(drag.matrix_world.translation), np.array(top), atol=1e-6)
    assert tuple(drag.rotation_euler) == (0.0, 0.0, 0.0) and tuple(drag.scale) == (1.0, 1.0, 1.0)
    assert drag.empty_display_size == pytest.approx(0.2)  # the radius in world units: 0.1 x 2
    drag.location.z += 0.3
    bpy.context.view_layer.update()
    np.testing.assert_allclose(np.array(drag.matrix_world.translation) - np.array(top), [0, 0, 0.3], atol=1e-6)
    entry = [h for h in api.recipe(obj)["handles"] if h["kind"] == "drag"][0]
    assert entry["radius"] == pytest.approx(0.1)  # the recipe stays in the splat frame
    # up in the world is -Y in the file's axes (Y-down), halved by the object's scale
    np.testing.assert_allclose(entry["translate"], [0.0, -0.15, 0.0], atol=1e-6)
    np.testing.assert_allclose(entry["rotate"]["quaternion"], [1, 0, 0, 0], atol=1e-7)
    obj.location.x += 1.0  # moving the splat carries its handles: no deformation
    bpy.context.view_layer.update()
    entry_after = [h for h in api.recipe(obj)["handles"] if h["kind"] == "drag"][0]
    np.testing.assert_allclose(entry_after["translate"], entry["translate"], atol=1e-6)


def test_recipe_is_in_the_splat_frame(fresh, data):
    """A world-space drag on a rotated, scaled object becomes the same motion in the file's axes."""
    from arap_gs.blender import api
    from arap_gs.bridge import handles as bh

    obj = import_splat(data(FRUIT))
    obj.scale = (2.0, 2.0, 2.0)
    obj.location = (1.0, 2.0, 3.0)
    bpy.context.view_layer.update()
    anchor, drag, low, high = place_handles(obj, radius=0.05)
    drag_handle(drag, (0.0, 0.0, 0.2), (0.0, 0.0, math.radians(30)))
    recipe = api.recipe(obj)
    entry = [h for h in recipe["handles"] if h["kind"] == "drag"][0]
    assert entry["radius"] == pytest.approx(0.05)
    np.testing.assert_allclose(entry["center"], high, atol=1e-6)
    # Independent reference: move sample points in world space, read them back in the local frame.
    to_world = np.array(obj.matrix_world)
    samples = high + np.array([[0.01, 0, 0], [0, 0.02, 0], [0, 0, -0.01]])
    start = samples @ to_world[:3, :3].T + to_world[:3, 3]
    c = np.array(drag.matrix_world.translation) - np.array([0.0, 0.0, 0.2])
    R = np.array(Euler((0, 0, math.radians(30)), "XYZ").to_matrix())
    moved = c + (start - c) @ R.T + np.array([0.0, 0.0, 0.2])
    local = (moved - to_world[:3, 3]) @ np.linalg.inv(to_world[:3, :3]).T
    np.testing.assert_allclose(bh.apply_entry(entry, samples), local, atol=1e-5)
    np.testing.assert_allclose(entry["scale"], [1, 1, 1], atol=1e-6)


@pytest.mark.parametrize("relative", [FRUIT, PLAYBOT])
def test_deform_reset_deform_matches_the_engine(fresh, data, tmp_path, addon, relative):
    source = data(relative)
    obj = import_splat(source)
    extent = float(np.linalg.norm(np.ptp(positions(obj), axis=0)))
    anchor, drag, low, high = place_handles(obj, radius=0.2 * extent)
    drag_handle(drag, (0.0, 0.0, 0.1 * extent), (math.radians(20), 0.0, 0.0))
    from arap_gs.blender import api
    recipe = api.recipe(obj)

    assert bpy.ops.arap_gs.deform() == {"FINISHED"}
    expected = engine_result(addon, source, recipe)
    assert_matches_scene(obj, expected)
    summary = json.loads(obj.arap_gs.last_report)
    assert summary["moved_gaussians"] > 0

    assert bpy.ops.arap_gs.reset() == {"FINISHED"}
    rest = addon.load_ply(source)
    assert_matches_scene(obj, rest)
    out = tmp_path / "reset.ply"
    assert bpy.ops.arap_gs.export_ply(filepath=str(out)) == {"FINISHED"}
    assert out.read_bytes() == source.read_bytes()  # Reset is exact

    assert bpy.ops.arap_gs.deform() == {"FINISHED"}
    assert_matches_scene(obj, expected)
    # Deforming again without moving anything solves from the rest state: the same result.
    assert bpy.ops.arap_gs.deform() == {"FINISHED"}
    assert_matches_scene(obj, expected)

    edited_file = tmp_path / "edited.ply"
    assert bpy.ops.arap_gs.export_ply(filepath=str(edited_file)) == {"FINISHED"}
    exported = addon.load_ply(edited_file)
    for field in ("means", "rotations", "log_scales", "f_rest", "f_dc", "opacity"):
        np.testing.assert_array_equal(getattr(exported, field), getattr(expected, field), err_msg=field)
    bpy.ops.arap_gs.import_ply(filepath=str(edited_file), axis="Y_DOWN")
    assert_matches_scene(bpy.context.active_object, expected)


def test_deform_without_handles_reports(fresh, data):
    obj = import_splat(data(FRUIT))
    bpy.context.view_layer.objects.active = obj
    with pytest.raises(RuntimeError, match="no handles"):
        bpy.ops.arap_gs.deform()
    add_handle(obj, "ANCHOR", world(obj, positions(obj)[0]), at="NEAREST", radius=0.05)
    bpy.context.view_layer.objects.active = obj
    with pytest.raises(RuntimeError, match="only anchors"):
        bpy.ops.arap_gs.deform()


def test_selected_points_handle_covers_the_selection(fresh, data):
    obj = import_splat(data(FRUIT))
    p = positions(obj)
    chosen = np.argsort(p[:, 0])[:50]
    selection = np.zeros(len(p), dtype=bool)
    selection[chosen] = True
    select_points(obj, selection)
    bpy.context.view_layer.objects.active = obj
    bpy.ops.object.mode_set(mode="EDIT")
    assert bpy.ops.arap_gs.add_handle(kind="DRAG", at="SELECTED") == {"FINISHED"}
    bpy.ops.object.mode_set(mode="OBJECT")
    handle = [o for o in obj.children if o.arap_gs_handle.is_handle][0]
    center = p[chosen].mean(axis=0)
    np.testing.assert_allclose(np.array(handle.arap_gs_handle.rest_matrix).reshape(4, 4)[:3, 3], center, atol=1e-5)
    spread = np.linalg.norm(p[chosen] - center, axis=1).max()
    assert handle.empty_display_size == pytest.approx(1.05 * spread, rel=1e-4)


def test_selected_points_without_selection_is_an_error(fresh, data):
    obj = import_splat(data(FRUIT))
    select_points(obj, np.zeros(len(positions(obj)), dtype=bool))
    with pytest.raises(RuntimeError, match="are selected"):
        bpy.ops.arap_gs.add_handle(kind="DRAG", at="SELECTED")


def test_live_mode_follows_the_handle_and_finishes_with_a_full_update(fresh, data, addon):
    from arap_gs.blender import live

    source = data(FRUIT)
    obj = import_splat(source)
    anchor, drag, low, high = place_handles(obj, radius=0.05)
    obj.arap_gs.live = True
    settle(live, obj, 1000.0)  # switching Live on solves once
    rest_rot = column(obj, "rot_0")
    drag_handle(drag, (0.0, 0.0, 0.05), (0.0, 0.0, math.radians(25)))  # the handler records the move
    assert obj.name in live._pending
    t = live.last_move(obj.name)
    assert live.tick(now=t + 0.01) == {obj.name: "live"}
    # The engine's own sequence: a coarse Deformer (the live preferences) solves the moves.
    from arap_gs.blender import api
    recipe = api.recipe(obj)
    scene = addon.load_ply(source)
    coarse = addon.Deformer(scene, live.live_recipe(recipe, live.LIVE_NODES, live.LIVE_ITERATIONS))
    coarse.solve(recipe["handles"])
    expected_live = scene.copy()
    coarse.apply(expected_live, positions_only=True)
    np.testing.assert_allclose(positions(obj), expected_live.means, atol=1e-6)
    np.testing.assert_array_equal(column(obj, "rot_0"), rest_rot)  # live steps write positions only
    settle(live, obj, t + 10.0)  # released: the edit solved as Deform does it, in a worker thread
    assert_matches_scene(obj, engine_result(addon, source, recipe))
    assert obj.name not in live._pending


def settle(live, obj, now):
    """Ticks as the timer would once the handle rests: the release solve runs in its worker, a
    later tick writes its result."""
    assert live.tick(now=now) == {obj.name: "releasing"}
    live.wait_for_releases()
    assert live.tick(now=now + 0.01) == {obj.name: "full"}


def test_a_move_during_the_release_cancels_it(fresh, data, addon):
    from arap_gs.blender import api, live

    source = data(FRUIT)
    obj = import_splat(source)
    anchor, drag, low, high = place_handles(obj, radius=0.05)
    obj.arap_gs.live = True
    settle(live, obj, 1000.0)
    rotations = column(obj, "rot_0")
    drag_handle(drag, (0.0, 0.0, 0.05), (0.0, 0.0, math.radians(30)))
    t = live.last_move(obj.name)
    assert live.tick(now=t + 10.0) == {obj.name: "releasing"}
    first_job = live._pending[obj.name]["job"]
    drag_handle(drag, (0.0, 0.03, 0.0), (0.0, 0.0, 0.0))  # moved again before the result is written
    t2 = live.last_move(obj.name)
    assert live.tick(now=t2 + 0.01) == {obj.name: "live"}  # the live steps go on
    first_job.wait()
    assert live.tick(now=t2 + 0.02) == {}  # the stale result is dropped, not written
    np.testing.assert_array_equal(column(obj, "rot_0"), rotations)
    settle(live, obj, t2 + 10.0)
    assert_matches_scene(obj, engine_result(addon, source, api.recipe(obj)))


def test_write_recipe_is_read_by_the_engine(fresh, data, tmp_path, addon):
    obj = import_splat(data(FRUIT))
    anchor, drag, low, high = place_handles(obj, radius=0.05)
    drag_handle(drag, (0.0, 0.05, 0.0), (0.0, 0.0, 0.0))
    bpy.context.view_layer.objects.active = obj
    path = tmp_path / "edit.json"
    assert bpy.ops.arap_gs.write_recipe(filepath=str(path)) == {"FINISHED"}
    recipe = addon.load_recipe(path)
    assert recipe["nodes"] == 1500 and len(recipe["handles"]) == 2


@pytest.mark.parametrize("live_on", [False, True])
def test_reset_splat_keeps_the_handles_and_reset_all_moves_them_back(fresh, data, addon, live_on):
    """The panel's two Reset buttons: Reset Splat restores the Gaussians exactly and leaves the
    handles where they were moved (Deform applies the same edit again); Reset All restores the
    Gaussians and puts every handle back at rest, and a live splat does not follow the handles' way
    back (it stays not edited)."""
    from arap_gs.blender import api, live
    from arap_gs.blender.adapter import splat_object as so

    source = data(FRUIT)
    obj = import_splat(source)
    anchor, drag, low, high = place_handles(obj, radius=0.05)
    rest_pose = drag.matrix_world.copy()
    drag_handle(drag, (0.0, 0.0, 0.05), (0.0, 0.0, math.radians(25)))
    moved_pose = drag.matrix_world.copy()
    assert bpy.ops.arap_gs.deform() == {"FINISHED"}
    deformed = positions(obj).copy()
    if live_on:
        obj.arap_gs.live = True
        settle(live, obj, 1000.0)
    rest = addon.load_ply(source)

    bpy.context.view_layer.objects.active = obj
    assert bpy.ops.arap_gs.reset(handles=False) == {"FINISHED"}
    assert_matches_scene(obj, rest)
    assert not so.has_rest_copies(obj)
    assert drag.matrix_world == moved_pose  # the handles stay where they were moved
    assert bpy.ops.arap_gs.deform() == {"FINISHED"}
    np.testing.assert_array_equal(positions(obj), deformed)  # the same edit again

    assert bpy.ops.arap_gs.reset(handles=True) == {"FINISHED"}
    assert_matches_scene(obj, rest)
    assert not so.has_rest_copies(obj)
    assert (drag.matrix_world.translation - rest_pose.translation).length < 1e-6
    assert all(np.allclose(h.get("translate", 0), 0, atol=1e-6) for h in api.recipe(obj)["handles"])  # anchors: none
    if live_on:
        assert live.tick(now=live.time.monotonic() + 10.0) == {}  # nothing to follow: no live step
    assert_matches_scene(obj, rest)
    assert not so.has_rest_copies(obj)


def test_each_reset_button_says_what_it_does():
    from types import SimpleNamespace

    from arap_gs.blender.operators.edit import ARAPGS_OT_reset

    splat_only = ARAPGS_OT_reset.description(bpy.context, SimpleNamespace(handles=False))
    everything = ARAPGS_OT_reset.description(bpy.context, SimpleNamespace(handles=True))
    assert "handles stay" in splat_only and "back to where it was placed" in everything
