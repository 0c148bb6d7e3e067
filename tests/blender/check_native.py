"""Blender 5.3+'s own splat objects: what ARAP-GS's import makes, and objects made by
Blender's own PLY importer, adopted as they are (run.py runs this file only where
Blender has native splats; the other lanes check that the mesh storage is used)."""

import math
import os
import pathlib

import bpy
import numpy as np
import pytest
from mathutils import Matrix, Vector

import splat_data as sd

PLAYBOT = "playbot/playbot_lod4.ply"
FRUIT = "fruit_drops/fruit_drops_minimal.ply"


def blender_import(path):
    """Blender's own File > Import > Stanford PLY."""
    assert bpy.ops.wm.ply_import(filepath=str(path)) == {"FINISHED"}
    obj = bpy.context.active_object
    assert sd.is_native(obj)
    return obj


def sigmoid(x):
    return 1 / (1 + np.exp(-np.asarray(x, dtype=np.float64)))


def unit(q):
    q = np.asarray(q, dtype=np.float64)
    return q / np.linalg.norm(q, axis=1, keepdims=True)


def assert_same_splats(a, b, opacity_atol=1e-7, scale_rtol=1e-6, rotation_atol=1e-7):
    """Two scenes show the same Gaussians: positions and SH exact; opacity compared after the sigmoid,
    scales after the exp and rotations normalised, each within what float32 keeps of Blender's conversion."""
    np.testing.assert_array_equal(a.means, b.means)
    np.testing.assert_array_equal(a.f_dc, b.f_dc)
    np.testing.assert_array_equal(a.f_rest, b.f_rest)
    np.testing.assert_allclose(sigmoid(a.opacity), sigmoid(b.opacity), atol=opacity_atol, rtol=0)
    np.testing.assert_allclose(np.exp(a.log_scales.astype(np.float64)), np.exp(b.log_scales.astype(np.float64)),
                               rtol=scale_rtol)
    np.testing.assert_allclose(unit(a.rotations), unit(b.rotations), atol=rotation_atol, rtol=0)


def add_handles(obj, radius_fraction=0.2):
    from arap_gs.blender import api

    p = sd.positions(obj)
    extent = float(np.linalg.norm(np.ptp(p, axis=0)))
    axis = int(np.argmax(np.ptp(p, axis=0)))
    world = lambda q: tuple(obj.matrix_world @ Vector([float(v) for v in q]))  # noqa: E731
    api.add_handle(obj, "ANCHOR", at="NEAREST", location=world(p[np.argmin(p[:, axis])]),
                   radius=radius_fraction * extent)
    drag = api.add_handle(obj, "DRAG", at="NEAREST", location=world(p[np.argmax(p[:, axis])]),
                          radius=radius_fraction * extent)
    drag.location.z += 0.1 * extent
    drag.rotation_euler.x = math.radians(20)
    bpy.context.view_layer.update()
    return drag


def test_import_makes_a_native_splat_with_exact_columns(fresh, data, addon):
    from arap_gs.blender.adapter import splat_object as so

    obj = bpy.context.active_object if bpy.ops.arap_gs.import_ply(filepath=str(data(PLAYBOT))) else None
    assert sd.is_native(obj) and so.is_native(obj) and so.is_splat(obj)
    assert {a.name for a in obj.data.attributes} >= {"position", "rotation", "scale", "radiance:base",
                                                     "arapgs_rotation", "arapgs_log_scale", "arapgs_opacity"}
    sd.builtins_agree_with_exact(obj)


def test_blender_import_is_a_splat_object(fresh, data):
    from arap_gs.blender import api
    from arap_gs.blender.adapter import splat_object as so
    from arap_gs.blender.selection import active_splat

    obj = blender_import(data(PLAYBOT))
    assert so.is_splat(obj) and not obj.arap_gs.is_splat  # adopted as it is: nothing written on import
    assert active_splat(bpy.context) == obj
    assert so.record(obj)["sh_degree"] == 2 and so.count(obj) == len(obj.data.points)
    with pytest.raises(ValueError, match="no handles"):
        api.recipe(obj)


@pytest.mark.parametrize("relative", [PLAYBOT, FRUIT])
def test_blender_import_then_export_keeps_what_blender_kept(fresh, data, tmp_path, addon, relative):
    source = data(relative)
    obj = blender_import(source)
    out = tmp_path / "out.ply"
    assert bpy.ops.arap_gs.export_ply(filepath=str(out)) == {"FINISHED"}
    original, exported = addon.load_ply(source), addon.load_ply(out)
    assert_same_splats(exported, original)
    assert exported.extra_names == original.extra_names  # extra properties survive Blender's import
    for name in original.extra_names:
        np.testing.assert_array_equal(exported.extra(name), original.extra(name))
    assert not exported.has_normals  # Blender's importer drops normals


def test_adopted_splat_deforms_like_the_engine(fresh, data, tmp_path, addon):
    from arap_gs.blender import api
    from arap_gs.blender.adapter import splat_object as so

    source = data(PLAYBOT)
    obj = blender_import(source)
    obj.arap_gs.nodes = 1200
    held = so.scene_from_object(obj, keep_layout=False)  # the Gaussians as Blender holds them
    before = {name: sd.attribute(obj, name) for name in ("position", "rotation", "scale", "radiance:base")}
    add_handles(obj)
    recipe = api.recipe(obj)
    summary = api.deform(obj)
    assert summary["moved_gaussians"] > 1000 and summary["warnings"] == []

    expected, _ = addon.deform(held, recipe)
    np.testing.assert_array_equal(sd.positions(obj), expected.means)
    m = expected.f_rest.shape[1] // 3
    for k in (0, m - 1):
        np.testing.assert_array_equal(sd.attribute(obj, f"radiance:sh_{k}"), expected.f_rest[:, [k, m + k, 2 * m + k]])
    np.testing.assert_allclose(sd.attribute(obj, "rotation"), unit(expected.rotations), atol=1e-7)
    np.testing.assert_allclose(sd.attribute(obj, "scale"), np.exp(expected.log_scales.astype(np.float64)), rtol=1e-6)

    # The engine's CLI on the file gives the same splats, within what Blender's import rounded.
    out = tmp_path / "edited.ply"
    assert bpy.ops.arap_gs.export_ply(filepath=str(out)) == {"FINISHED"}
    cli, _ = addon.deform(addon.load_ply(source), recipe)
    assert_same_splats(addon.load_ply(out), cli, rotation_atol=2e-6)

    # Reset restores Blender's own attributes bit for bit.
    assert api.reset(obj) is True
    for name, values in before.items():
        np.testing.assert_array_equal(sd.attribute(obj, name), values, err_msg=name)


def test_edits_keep_the_builtins_in_step_with_the_exact_columns(fresh, data, addon):
    from arap_gs.blender import api

    assert bpy.ops.arap_gs.import_ply(filepath=str(data(PLAYBOT))) == {"FINISHED"}
    obj = bpy.context.active_object
    obj.arap_gs.nodes = 1200
    add_handles(obj)
    api.deform(obj)
    sd.builtins_agree_with_exact(obj)
    obj.arap_gs.interpolation = "affine"  # scales change too
    api.deform(obj)
    sd.builtins_agree_with_exact(obj)


def test_a_change_blender_makes_wins_over_a_stale_exact_column(fresh, data, tmp_path, addon):
    """Rotating a few Gaussians' built-in quaternions (as a Geometry Nodes transform would) is kept on export."""
    from arap_gs.blender import api

    source = data(PLAYBOT)
    assert bpy.ops.arap_gs.import_ply(filepath=str(source), axis="NONE") == {"FINISHED"}
    obj = bpy.context.active_object
    rotation = sd.attribute(obj, "rotation")
    changed = np.arange(0, len(rotation), 500)
    rotation[changed] = [0.0, 1.0, 0.0, 0.0]
    obj.data.attributes["rotation"].data.foreach_set("value", rotation.reshape(-1))
    out = api.export_ply(obj, tmp_path / "out.ply")
    exported, original = addon.load_ply(out), addon.load_ply(source)
    np.testing.assert_array_equal(exported.rotations[changed], rotation[changed])
    kept = np.setdiff1d(np.arange(len(rotation)), changed)
    np.testing.assert_array_equal(exported.rotations[kept], original.rotations[kept])  # exact elsewhere
    np.testing.assert_array_equal(exported.log_scales, original.log_scales)


def test_bounds_follow_a_deformation(fresh, data):
    """Blender's bounding box (culling, framing) is recomputed after the add-on writes positions."""
    from arap_gs.blender import api

    assert bpy.ops.arap_gs.import_ply(filepath=str(data(PLAYBOT)), axis="NONE") == {"FINISHED"}
    obj = bpy.context.active_object
    add_handles(obj)
    obj.arap_gs.nodes = 1200
    before = np.array([tuple(c) for c in obj.bound_box])
    api.deform(obj)
    bpy.context.view_layer.update()
    assert np.abs(np.array([tuple(c) for c in obj.bound_box]) - before).max() > 0.05
    p = sd.positions(obj)
    corners = np.array([tuple(c) for c in obj.bound_box])
    # Blender pads point bounds by the point radius (0.01 when a cloud has no radius attribute).
    np.testing.assert_allclose(corners.min(axis=0), p.min(axis=0) - 0.01, atol=1e-6)
    np.testing.assert_allclose(corners.max(axis=0), p.max(axis=0) + 0.01, atol=1e-6)


def test_rest_copy_is_not_drawn_and_goes_with_reset(fresh, data):
    from arap_gs.blender import api

    assert bpy.ops.arap_gs.import_ply(filepath=str(data(PLAYBOT))) == {"FINISHED"}
    obj = bpy.context.active_object
    obj.arap_gs.nodes = 1200
    add_handles(obj)
    api.deform(obj)
    rest = obj.arap_gs.rest_points
    assert rest is not None and rest.users == 1 and getattr(rest, "type", "POINTS") == "POINTS"
    name = rest.name
    api.reset(obj)
    assert obj.arap_gs.rest_points is None and name not in bpy.data.pointclouds


@pytest.fixture
def spz_file():
    """An SPZ file written by a third-party writer (PlayCanvas splat-transform, on the host, by the lane)."""
    path = os.environ.get("ARAPGS_TEST_SPZ")
    if not path or not pathlib.Path(path).is_file():
        pytest.fail(f"ARAPGS_TEST_SPZ must name an SPZ file (the lane makes one with splat-transform), got {path!r}")
    return pathlib.Path(path)


def test_blender_spz_import_is_adopted_and_deforms(fresh, spz_file, tmp_path, addon):
    """An object from Blender's own SPZ importer: handles, Deform, export and Reset work on it as it is."""
    from arap_gs.blender import api
    from arap_gs.blender.adapter import splat_object as so

    assert bpy.ops.wm.spz_import(filepath=str(spz_file)) == {"FINISHED"}
    obj = bpy.context.active_object
    assert sd.is_native(obj) and so.is_splat(obj)
    obj.arap_gs.nodes = 1200
    held = so.scene_from_object(obj, keep_layout=False)
    out = tmp_path / "unedited.ply"
    api.export_ply(obj, out)
    assert_same_splats(addon.load_ply(out), held, opacity_atol=0, scale_rtol=0, rotation_atol=0)

    before = {name: sd.attribute(obj, name) for name in ("position", "rotation", "scale", "radiance:base")}
    add_handles(obj)
    recipe = api.recipe(obj)
    summary = api.deform(obj)
    assert summary["moved_gaussians"] > 1000
    expected, _ = addon.deform(held, recipe)
    np.testing.assert_array_equal(sd.positions(obj), expected.means)
    np.testing.assert_allclose(sd.attribute(obj, "rotation"), unit(expected.rotations), atol=1e-7)
    edited = tmp_path / "edited.ply"
    api.export_ply(obj, edited)
    assert_same_splats(addon.load_ply(edited), expected)
    assert api.reset(obj) is True
    for name, values in before.items():
        np.testing.assert_array_equal(sd.attribute(obj, name), values, err_msg=name)


def test_held_out_capture_deforms_and_exports_like_the_cli(fresh, data, tmp_path, addon):
    """The donut (a real capture no other check edits) as a native splat: export equals the CLI, byte for byte."""
    import subprocess
    import sys

    from arap_gs.blender import api

    source = data("donut/donut.ply")
    obj = api.import_ply(source, axis="Y_UP")
    obj.arap_gs.nodes = 2048
    add_handles(obj, radius_fraction=0.25)
    api.deform(obj)
    recipe = api.write_recipe(obj, tmp_path / "edit.json")
    exported = api.export_ply(obj, tmp_path / "edited.ply")
    cli = tmp_path / "cli.ply"
    package_parent = str(pathlib.Path(addon.__file__).resolve().parent.parent)
    subprocess.run([sys.executable, "-m", "arap_gs", "deform", str(source), "--recipe", str(recipe), "-o", str(cli)],
                   check=True, capture_output=True, env={**os.environ, "PYTHONPATH": package_parent})
    assert pathlib.Path(exported).read_bytes() == cli.read_bytes()


@pytest.mark.parametrize("version", [3, 4])
def test_blenders_own_spz_importer_reads_our_files(fresh, data, tmp_path, addon, version):
    """Blender 5.3's importer decodes the SPZ the add-on writes to the same splats, placed where the
    add-on's own import (Y down) puts them: SPZ's y-up, z-back axes turned to Blender's by both."""
    path = tmp_path / f"ours_v{version}.spz"
    addon.save_splats(addon.load_ply(data("fruit_drops/fruit_drops_minimal.ply")), path, spz_version=version)
    assert bpy.ops.arap_gs.import_ply(filepath=str(path), axis="Y_DOWN") == {"FINISHED"}
    ours = bpy.context.active_object  # Y_DOWN: the engine scene keeps the PLY's axes, the object turns them
    ours_world = np.asarray(ours.matrix_world, np.float64)
    ours_positions = sd.positions(ours) @ ours_world[:3, :3].T + ours_world[:3, 3]
    assert bpy.ops.wm.spz_import(filepath=str(path)) == {"FINISHED"}
    theirs = bpy.context.active_object
    assert theirs is not ours and sd.count(theirs) == sd.count(ours)
    assert Matrix(theirs.matrix_world) == Matrix.Identity(4)
    theirs_positions = sd.attribute(theirs, "position", 3)
    # Both decode the same quantised integers; only float rounding differs.
    np.testing.assert_allclose(theirs_positions, ours_positions, atol=2e-6, rtol=0)
    scene = addon.load_splats(path)  # Blender's conventions: linear scale, sigmoid alpha, raw DC
    np.testing.assert_allclose(sd.attribute(theirs, "scale", 3), np.exp(scene.log_scales), rtol=1e-5, atol=0)
    base = sd.attribute(theirs, "radiance:base", 4)
    np.testing.assert_allclose(base[:, 3], 1 / (1 + np.exp(-scene.opacity.astype(np.float64))), atol=1e-6)
    np.testing.assert_allclose(base[:, :3], scene.f_dc, atol=1e-6)


@pytest.mark.parametrize("engine", ["BLENDER_WORKBENCH", "CYCLES", "BLENDER_EEVEE"])
def test_animated_native_splat_renders_each_frame_with_blenders_engines(fresh, data, addon, tmp_path, engine):
    """A render of frames (what Ctrl+F12 and `blender -b FILE -a` do) with Blender's own engines shows
    each frame's deformation of a native splat: the frames differ where the drag moved the splat, and
    the animation's frame is the still render of that frame set by hand."""
    from arap_gs.blender import api

    obj = api.import_ply(data(PLAYBOT), axis="Y_DOWN")
    obj.arap_gs.nodes = 800
    p = addon.load_ply(data(PLAYBOT)).means
    top = obj.matrix_world @ Vector([float(v) for v in p[np.argmin(p[:, 1])]])
    api.add_handle(obj, "ANCHOR", location=tuple(obj.matrix_world @ Vector([float(v) for v in p[np.argmax(p[:, 1])]])),
                   radius=0.4)
    drag = api.add_handle(obj, "DRAG", at="NEAREST", location=tuple(top), radius=0.4)
    drag.keyframe_insert("location", frame=1)
    drag.location.x += 0.35
    drag.keyframe_insert("location", frame=2)
    scene = bpy.context.scene
    camera = bpy.data.objects.new("Camera", bpy.data.cameras.new("Camera"))
    scene.collection.objects.link(camera)
    camera.location, camera.rotation_euler = (0.0, -4.0, 0.3), (math.radians(90), 0, 0)
    scene.camera = camera
    scene.render.engine = engine
    if engine == "CYCLES":
        scene.cycles.device, scene.cycles.samples, scene.cycles.seed = "CPU", 8, 0
    scene.render.resolution_x, scene.render.resolution_y = 40, 30
    scene.render.image_settings.file_format = "PNG"
    scene.frame_start, scene.frame_end = 1, 2
    scene.render.filepath = str(tmp_path / "anim_####")
    assert bpy.ops.render.render(animation=True) == {"FINISHED"}
    scene.frame_set(2)
    scene.render.filepath = str(tmp_path / "still.png")
    assert bpy.ops.render.render(write_still=True) == {"FINISHED"}

    def pixels(name):
        image = bpy.data.images.load(str(tmp_path / name))
        values = np.array(image.pixels[:], dtype=np.float32).reshape(30, 40, -1)[..., :3]
        bpy.data.images.remove(image)
        return values

    first, second, still = pixels("anim_0001.png"), pixels("anim_0002.png"), pixels("still.png")
    assert np.abs(first - second).max() > 0.2, "the frames do not differ: the render did not deform frame 2"
    # the animation's frame 2 is the still of frame 2 (to the engine's own noise), far from frame 1
    assert np.abs(second - still).mean() < 0.2 * np.abs(first - second).mean()
