"""The scripting API as docs/blender.md shows it: import -> handles -> deform -> render -> export."""

import bpy
import numpy as np
import pytest
from mathutils import Vector


def test_documented_pipeline(fresh, data, tmp_path, addon):
    from arap_gs.blender import api

    source = data("playbot/playbot_lod5.ply")
    obj = api.import_ply(source, axis="Y_DOWN")
    obj.arap_gs.nodes = 1000
    p = addon.load_ply(source).means
    low, high = p[np.argmin(p[:, 1])], p[np.argmax(p[:, 1])]
    to_world = lambda q: tuple(obj.matrix_world @ Vector([float(v) for v in q]))  # noqa: E731
    anchor = api.add_handle(obj, "ANCHOR", location=to_world(high), radius=0.4)
    drag = api.add_handle(obj, "DRAG", at="NEAREST", location=to_world(low), radius=0.4)
    assert api.handles(obj) == sorted([anchor, drag], key=lambda o: o.name)
    drag.location.z += 0.2
    drag.rotation_euler.x = 0.4
    bpy.context.view_layer.update()
    summary = api.deform(obj)
    assert summary["moved_gaussians"] > 100 and summary["warnings"] == []
    recipe_path = api.write_recipe(obj, tmp_path / "edit.json")

    cam = bpy.data.objects.new("Camera", bpy.data.cameras.new("Camera"))
    bpy.context.scene.collection.objects.link(cam)
    cam.location = (0.0, -5.0, 0.5)
    cam.rotation_euler = (np.radians(90), 0, 0)
    scene = bpy.context.scene
    scene.camera = cam
    scene.render.engine = "ARAPGS_SPLAT"
    scene.render.resolution_x, scene.render.resolution_y = 64, 48
    scene.render.filepath = str(tmp_path / "edited.png")
    assert bpy.ops.render.render(write_still=True) == {"FINISHED"}
    assert (tmp_path / "edited.png").stat().st_size > 100

    out = api.export_ply(obj, tmp_path / "edited.ply")
    expected, _ = addon.deform(addon.load_ply(source), addon.load_recipe(recipe_path))
    np.testing.assert_array_equal(addon.load_ply(out).means, expected.means)
    assert api.reset(obj) is True
    assert api.reset(obj) is False  # nothing left to reset


def test_handles_to_rest_undoes_the_drag(fresh, data):
    from arap_gs.blender import api

    obj = api.import_ply(data("playbot/playbot_lod5.ply"))
    drag = api.add_handle(obj, "DRAG", radius=0.3)
    before = drag.matrix_world.copy()
    drag.location.x += 1.0
    api.handles_to_rest(obj)
    assert (drag.matrix_world.translation - before.translation).length < 1e-6
    assert np.allclose(api.recipe(obj)["handles"][0]["translate"], 0, atol=1e-6)


def test_bad_placement_and_kind_are_errors(fresh, data):
    from arap_gs.blender import api

    obj = api.import_ply(data("playbot/playbot_lod5.ply"))
    with pytest.raises(ValueError, match="at: expected one of"):
        api.add_handle(obj, "DRAG", at="SOMEWHERE")
    with pytest.raises(ValueError, match="expected DRAG or ANCHOR"):
        api.add_handle(obj, "PULL")
    with pytest.raises(ValueError, match="radius must be > 0"):
        from arap_gs.blender.adapter import handles
        handles.create_handle(obj, "DRAG", (0, 0, 0), 0.0)
    empty = bpy.data.objects.new("NotASplat", bpy.data.meshes.new("m"))
    with pytest.raises(ValueError, match="no Gaussian splat layout"):
        api.recipe(empty)


def test_the_type_attribute_table_holds_this_blender():
    """tests/blender_type_attributes.json, which the plain-pytest property-name check reads, lists
    this Blender's own attribute names of the types the add-on subclasses (regenerate with
    tests/blender/type_attributes.py --update)."""
    import json
    import pathlib

    from type_attributes import this_blender, version

    table = json.loads((pathlib.Path(__file__).resolve().parents[1] / "blender_type_attributes.json").read_text())
    assert version() in table, f"no entry for Blender {version()}: run type_attributes.py --update in this lane"
    assert table[version()] == this_blender()


def test_the_progress_bar_is_drawn_as_this_blender_can():
    """compat.draw_progress_bar: UILayout.progress from 4.0 (factor, type, text), below it the splat
    settings' read-only refine_progress drawn as a slider (the window lane draws that one)."""
    functions = bpy.types.UILayout.bl_rna.functions
    assert ("progress" in functions) == (bpy.app.version >= (4, 0, 0))
    if "progress" in functions:
        assert {"factor", "type", "text"} <= {p.identifier for p in functions["progress"].parameters}
    prop = bpy.types.Object.bl_rna.properties["arap_gs"].fixed_type.properties["refine_progress"]
    assert prop.is_readonly and prop.subtype == "PERCENTAGE"
