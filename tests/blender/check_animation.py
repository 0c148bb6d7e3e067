"""Animated handles in Blender (blender/timeline.py): keyframed, bone-parented and constraint-driven
handles drive a real capture frame by frame; every frame bit for bit arap_gs.deform of its recipe in
any order of visits, after reopening the file and in a render; the bake, playback from it, the
sequence export and the CLI's animate of the add-on's track all give the same bits."""

import numpy as np
import pytest

import bpy
from mathutils import Vector

FIELDS = ("means", "rotations", "log_scales", "f_rest")
SOURCE = "playbot/playbot_lod5.ply"  # a real capture, 3,000 Gaussians, SH degree 2


def splat_with_handles(data, addon):
    """The capture with an anchor at its top and a drag at its bottom (world positions)."""
    from arap_gs.blender import api

    source = data(SOURCE)
    obj = api.import_ply(source, axis="Y_DOWN")
    obj.arap_gs.nodes = 800
    p = addon.load_ply(source).means
    to_world = lambda q: Vector(obj.matrix_world @ Vector([float(v) for v in q]))  # noqa: E731
    anchor = api.add_handle(obj, "ANCHOR", location=tuple(to_world(p[np.argmax(p[:, 1])])), radius=0.4)
    drag = api.add_handle(obj, "DRAG", at="NEAREST", location=tuple(to_world(p[np.argmin(p[:, 1])])), radius=0.4)
    scene = bpy.context.scene
    scene.frame_start, scene.frame_end = 1, 8
    return obj, anchor, drag


def keyframe(drag):
    drag.keyframe_insert("location", frame=1)
    drag.keyframe_insert("rotation_euler", frame=1)
    drag.location.z += 0.3
    drag.rotation_euler.x = 0.5
    drag.keyframe_insert("location", frame=8)
    drag.keyframe_insert("rotation_euler", frame=8)


def shown(obj, frame):
    """The splat's deformed fields after setting ``frame`` (as a user's frame change does)."""
    from arap_gs.blender.adapter import splat_object as so

    bpy.context.scene.frame_set(frame)
    scene = so.scene_from_object(obj, rest=False, keep_layout=False)
    return {k: getattr(scene, k).copy() for k in FIELDS}


def assert_same(a, b, what):
    for k in FIELDS:
        assert np.array_equal(a[k], b[k]), f"{what}: {k} differs by {np.abs(a[k] - b[k]).max()}"


def deformed(addon, obj, frames):
    """{frame: the fields arap_gs.deform gives for the frame's recipe} (the independent reference)."""
    from arap_gs.blender import api
    from arap_gs.blender.adapter import edit

    rest = edit.rest_scene(obj)
    out = {}
    for frame, recipe in api.frame_recipes(obj, frames).items():
        scene, _ = addon.deform(rest, recipe)
        out[frame] = {k: getattr(scene, k).copy() for k in FIELDS}
    return out


def test_keyframed_handle_drives_every_frame_in_any_order(fresh, data, addon):
    obj, _, drag = splat_with_handles(data, addon)
    keyframe(drag)
    assert not obj.arap_gs.animate
    frames = [1, 3, 8, 5, 2, 7]
    forward = {f: shown(obj, f) for f in frames}
    assert obj.arap_gs.animate, "Animate turns on by itself once a handle is animated"
    backward = {f: shown(obj, f) for f in reversed(frames)}
    shuffled = np.random.default_rng(7).permutation(frames + frames)
    for f in shuffled:
        assert_same(shown(obj, int(f)), forward[int(f)], f"frame {f} after a random visit")
    reference = deformed(addon, obj, frames)
    for f in frames:
        assert_same(forward[f], backward[f], f"frame {f} forward / backward")
        assert_same(forward[f], reference[f], f"frame {f} against arap_gs.deform")
    assert np.abs(forward[8]["means"] - forward[1]["means"]).max() > 0.1  # the drag moved it
    from arap_gs.blender.ui_state import FRAME_SHOWN
    assert FRAME_SHOWN[obj.name][1] == "EXACT"


def test_bone_parented_handle_stays_in_the_edit(fresh, data, addon):
    """A handle parented to a bone of a posed, keyframed armature drives the splat."""
    from arap_gs.blender import api

    obj, _, drag = splat_with_handles(data, addon)
    armature = bpy.data.objects.new("Rig", bpy.data.armatures.new("Rig"))
    bpy.context.scene.collection.objects.link(armature)
    armature.location = drag.matrix_world.translation - Vector((0, 0, 0.5))
    bpy.context.view_layer.objects.active = armature
    bpy.ops.object.mode_set(mode="EDIT")
    bone = armature.data.edit_bones.new("Bone")
    bone.head, bone.tail = (0, 0, 0), (0, 0, 0.5)
    bpy.ops.object.mode_set(mode="OBJECT")
    world = drag.matrix_world.copy()
    drag.parent, drag.parent_type, drag.parent_bone = armature, "BONE", "Bone"
    bpy.context.view_layer.update()
    drag.matrix_world = world  # kept where it was: the bone's rest pose moves nothing
    pose_bone = armature.pose.bones["Bone"]
    pose_bone.rotation_mode = "XYZ"
    pose_bone.keyframe_insert("rotation_euler", frame=1)
    pose_bone.rotation_euler.x = 0.6
    pose_bone.keyframe_insert("rotation_euler", frame=8)
    frames = [8, 1, 4]
    got = {f: shown(obj, f) for f in frames}
    assert obj.arap_gs.animate
    recipe = api.frame_recipes(obj, [8])[8]
    assert [h["kind"] for h in recipe["handles"]] == ["anchor", "drag"], recipe["handles"]
    reference = deformed(addon, obj, frames)
    for f in frames:
        assert_same(got[f], reference[f], f"frame {f} (bone-parented handle)")
    assert np.abs(got[8]["means"] - got[1]["means"]).max() > 0.05


@pytest.mark.parametrize("kind", ["COPY_TRANSFORMS", "CHILD_OF", "FOLLOW_PATH"])
def test_constrained_handle_follows_its_target(fresh, data, addon, kind):
    obj, _, drag = splat_with_handles(data, addon)
    if kind == "FOLLOW_PATH":
        curve = bpy.data.curves.new("Path", "CURVE")
        spline = curve.splines.new("POLY")
        spline.points.add(1)
        start = drag.matrix_world.translation
        spline.points[0].co = (0, 0, 0, 1)
        spline.points[1].co = (0, 0.4, 0.4, 1)
        curve.use_path = True
        curve.path_duration = 8
        target = bpy.data.objects.new("Path", curve)
        target.location = start
        bpy.context.scene.collection.objects.link(target)
        constraint = drag.constraints.new("FOLLOW_PATH")
        constraint.target = target
        constraint.use_fixed_location = True
        constraint.keyframe_insert("offset_factor", frame=1)
        constraint.offset_factor = 1.0
        constraint.keyframe_insert("offset_factor", frame=8)
        drag.location = (0, 0, 0)
        drag.parent = None
    else:
        target = bpy.data.objects.new("Target", None)
        bpy.context.scene.collection.objects.link(target)
        target.matrix_world = drag.matrix_world
        target.keyframe_insert("location", frame=1)
        target.location.z += 0.3
        target.keyframe_insert("location", frame=8)
        constraint = drag.constraints.new(kind)
        constraint.target = target
        if kind == "CHILD_OF":
            bpy.context.view_layer.update()
            constraint.inverse_matrix = target.matrix_world.inverted()
    got = {f: shown(obj, f) for f in (8, 1)}
    assert obj.arap_gs.animate
    assert np.abs(got[8]["means"] - got[1]["means"]).max() > 0.05, "the constrained handle moved nothing"
    reference = deformed(addon, obj, [8, 1])
    for f in (8, 1):
        assert_same(got[f], reference[f], f"frame {f} ({kind})")


def test_bake_playback_and_invalidation(fresh, data, addon, tmp_path):
    from arap_gs.blender import api
    from arap_gs.blender.ui_state import FRAME_SHOWN

    obj, _, drag = splat_with_handles(data, addon)
    keyframe(drag)
    obj.arap_gs.bake_folder = str(tmp_path / "bake")
    exact = {f: shown(obj, f) for f in range(1, 9)}
    summary = api.bake(obj)
    assert summary["baked"] == 8 and summary["kept"] == 0 and summary["bytes"] > 0
    for f in (5, 1, 8):
        assert_same(shown(obj, f), exact[f], f"baked frame {f}")
        assert FRAME_SHOWN[obj.name][1] == "BAKED"
    status = api.bake_status(obj)
    assert status["complete"] == list(range(1, 9)) and not status["outdated"] and not status["stale"]
    assert api.bake(obj)["baked"] == 0  # nothing left to do: a bake resumes
    # another motion at frame 8 changes frames 2-8 (interpolated from it): those are solved again, not
    # read; frame 1 (its own key) still comes from the bake
    drag.location.x += 0.2
    drag.keyframe_insert("location", frame=8)
    moved = shown(obj, 8)
    assert FRAME_SHOWN[obj.name][1] == "EXACT"
    assert not np.array_equal(moved["means"], exact[8]["means"])
    assert_same(shown(obj, 1), exact[1], "frame 1 after the change")
    assert FRAME_SHOWN[obj.name][1] == "BAKED"
    status = api.bake_status(obj)
    assert status["outdated"] == list(range(2, 9)) and status["complete"] == [1]
    assert api.bake(obj)["baked"] == 7
    assert api.free_bake(obj) > 0 and not (tmp_path / "bake").exists()


def test_sequence_export_and_the_cli_reproduce_the_frames(fresh, data, addon, tmp_path):
    from arap_gs.animation import animate
    from arap_gs.blender import api

    obj, _, drag = splat_with_handles(data, addon)
    keyframe(drag)
    exact = {f: shown(obj, f) for f in (1, 4, 8)}
    written = api.export_sequence(obj, tmp_path / "walk.ply", frames=[1, 4, 8], apply_transform=False)
    assert [p.rsplit("/", 1)[-1] for p in written] == ["walk_0001.ply", "walk_0004.ply", "walk_0008.ply"]
    track = tmp_path / "walk.track.json"
    assert track.is_file()
    # the CLI's animate from the source file and the add-on's track: the same bits
    animate(str(data(SOURCE)), str(track), str(tmp_path / "cli_####.ply"))
    for f in (1, 4, 8):
        exported = addon.load_splats(tmp_path / f"walk_{f:04d}.ply")
        cli = addon.load_splats(tmp_path / f"cli_{f:04d}.ply")
        assert_same({k: getattr(exported, k) for k in FIELDS}, exact[f], f"exported frame {f}")
        assert_same({k: getattr(cli, k) for k in FIELDS}, exact[f], f"the CLI's frame {f}")
    # with the world transform baked (the default), as a still export writes it
    api.export_sequence(obj, tmp_path / "world_##.spz", frames=[4])
    assert (tmp_path / "world_04.spz").is_file()


def test_frames_after_reopening_the_file_and_in_a_render(fresh, data, addon, tmp_path):
    obj, _, drag = splat_with_handles(data, addon)
    keyframe(drag)
    exact = {f: shown(obj, f) for f in (3, 6)}
    path, name = str(tmp_path / "animated.blend"), obj.name
    bpy.ops.wm.save_as_mainfile(filepath=path)
    bpy.ops.wm.open_mainfile(filepath=path)
    obj = bpy.data.objects[name]
    assert_same(shown(obj, 6), exact[6], "frame 6 after reopening")
    bpy.context.scene.frame_set(1)
    # a render of frames 3 and 6 (what `blender -b FILE -a` does): each frame's own deformation
    scene = bpy.context.scene
    camera = bpy.data.objects.new("Camera", bpy.data.cameras.new("Camera"))
    scene.collection.objects.link(camera)
    camera.location, camera.rotation_euler = (0.0, -4.0, 0.3), (np.radians(90), 0, 0)
    scene.camera = camera
    scene.render.engine = "ARAPGS_SPLAT"
    scene.render.resolution_x, scene.render.resolution_y = 48, 36
    scene.frame_start, scene.frame_end, scene.frame_step = 3, 6, 3
    scene.render.filepath = str(tmp_path / "frame_####")
    scene.render.image_settings.file_format = "PNG"
    assert bpy.ops.render.render(animation=True) == {"FINISHED"}
    renders = [(tmp_path / f"frame_{f:04d}.png").read_bytes() for f in (3, 6)]
    assert renders[0] != renders[1]
    scene.frame_set(6)  # the render left the splat at its last frame, exactly
    from arap_gs.blender.adapter import splat_object as so

    last = so.scene_from_object(obj, rest=False, keep_layout=False)
    assert_same({k: getattr(last, k) for k in FIELDS}, exact[6], "frame 6 after the render")
