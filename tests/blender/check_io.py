"""Import and export of splat objects, as a user runs them (operators)."""

import bpy
import numpy as np
import pytest
from mathutils import Quaternion

import splat_data as sd

STANDARD_FILES = ["fruit_drops/fruit_drops_minimal.ply", "playbot/playbot_lod4.ply", "playbot/playbot_lod5.ply",
                  "donut/donut.ply", "lod_tiles/lod4_tile_0.ply", "lod_tiles/lod5_tile_0.ply"]


def import_file(path, **options):
    assert bpy.ops.arap_gs.import_ply(filepath=str(path), **options) == {"FINISHED"}
    return bpy.context.active_object


@pytest.mark.parametrize("relative", STANDARD_FILES)
def test_unedited_round_trip_is_byte_identical(fresh, data, tmp_path, relative):
    source = data(relative)
    obj = import_file(source)  # default axis conversion: a rotation the export takes out again
    assert obj.rotation_euler.x != 0
    out = tmp_path / "out.ply"
    assert bpy.ops.arap_gs.export_ply(filepath=str(out)) == {"FINISHED"}
    assert out.read_bytes() == source.read_bytes()


def expected_column(scene, name):
    """A PLY property's values in a scene, by its PLY name."""
    if name.startswith("f_rest_"):
        return scene.f_rest[:, int(name[7:])]
    field = {"f": "f_dc", "o": "opacity", "s": "log_scales", "r": "rotations", "n": "normals"}.get(name[0])
    if field is None or name == "transform":
        return scene.extra(name)
    index = {"nx": 0, "ny": 1, "nz": 2}.get(name, int(name[-1]) if name[-1].isdigit() else None)
    array = getattr(scene, field)
    return array if index is None else array[:, index]


def test_every_property_is_stored_exactly(fresh, data, addon):
    """Every PLY property is kept bit for bit: mesh attributes, or native splats' exact columns."""
    source = data("fruit_drops/fruit_drops_minimal.ply")
    scene = addon.load_ply(source)
    obj = import_file(source, axis="NONE")
    assert sd.count(obj) == scene.count
    np.testing.assert_array_equal(sd.positions(obj), scene.means)
    names = [p[0] for p in scene.source_layout["properties"] if p[0] not in ("x", "y", "z")]
    assert "transform" in names and len(names) == 3 + 3 + 45 + 1 + 3 + 4 + 1
    for name in names:
        np.testing.assert_array_equal(sd.column(obj, name), expected_column(scene, name), err_msg=name)
    if not sd.is_native(obj):
        for name in names:
            attr = obj.data.attributes[name]
            assert (attr.data_type, attr.domain) == ("FLOAT", "POINT")


def test_native_builtins_follow_blenders_conventions(fresh, data, addon):
    """What Blender 5.3 draws: unit quaternions, linear scales, sigmoid opacity, raw SH (numpy here)."""
    from arap_gs.blender import compat

    source = data("fruit_drops/fruit_drops_minimal.ply")
    obj = import_file(source, axis="NONE")
    assert sd.is_native(obj) == compat.has_native_splats()
    if not sd.is_native(obj):
        assert obj.type == "MESH" and obj.modifiers.get("ARAP-GS Display") is not None
        return
    scene = addon.load_ply(source)
    assert obj.modifiers.get("ARAP-GS Display") is None and len(obj.data.materials) == 0
    q = scene.rotations.astype(np.float64)
    np.testing.assert_allclose(sd.attribute(obj, "rotation"), q / np.linalg.norm(q, axis=1, keepdims=True),
                               atol=1e-7)
    np.testing.assert_allclose(sd.attribute(obj, "scale"), np.exp(scene.log_scales.astype(np.float64)), rtol=1e-6)
    base = sd.attribute(obj, "radiance:base")
    np.testing.assert_array_equal(base[:, :3], scene.f_dc)
    np.testing.assert_allclose(base[:, 3], 1 / (1 + np.exp(-scene.opacity.astype(np.float64))), atol=1e-7)
    m = scene.f_rest.shape[1] // 3
    assert sd.sh_count(obj) == m == 15
    for k in range(m):
        np.testing.assert_array_equal(sd.attribute(obj, f"radiance:sh_{k}"), scene.f_rest[:, [k, m + k, 2 * m + k]])
    np.testing.assert_array_equal(sd.attribute(obj, "arapgs_normal"), scene.normals)
    sd.builtins_agree_with_exact(obj)


def test_display_rotation_matches_mathutils(fresh, data, addon):
    """The orientation Blender shows is the file's quaternion (w, x, y, z), read by mathutils."""
    from mathutils import Euler

    scene = addon.load_ply(data("playbot/playbot_lod5.ply"))
    obj = import_file(data("playbot/playbot_lod5.ply"))
    n = scene.count
    if sd.is_native(obj):
        shown = [Quaternion([float(v) for v in q]).to_matrix() for q in sd.attribute(obj, "rotation")[::97]]
    else:
        euler = sd.attribute(obj, "arapgs_rotation", 3)
        shown = [Euler([float(v) for v in e], "XYZ").to_matrix() for e in euler[::97]]
    for i, m_got in zip(range(0, n, 97), shown):  # an independent reference: mathutils' own conversion
        q = Quaternion([float(v) for v in scene.rotations[i]]).normalized()
        np.testing.assert_allclose(np.array(m_got), np.array(q.to_matrix()), atol=1e-5)


def evaluated_splats(obj):
    """[(instanced object type, element count)] of what the depsgraph draws for ``obj``."""
    depsgraph = bpy.context.evaluated_depsgraph_get()
    drawn = []
    for inst in depsgraph.object_instances:  # read during iteration: the items are temporary
        if inst.is_instance and inst.parent and inst.parent.original == obj:
            data = inst.object.data
            size = len(data.points) if inst.object.type == "POINTCLOUD" else len(data.vertices)
            drawn.append((inst.object.type, size))
    return drawn


def test_display_modes_produce_one_splat_per_gaussian(fresh, data):
    obj = import_file(data("playbot/playbot_lod5.ply"))
    n = sd.count(obj)
    if sd.is_native(obj):  # Blender draws the object itself: no instances, the evaluated data is the splat
        evaluated = obj.evaluated_get(bpy.context.evaluated_depsgraph_get())
        assert evaluated.type == "POINTCLOUD" and evaluated.data.type == "GAUSSIAN_SPLAT"
        assert len(evaluated.data.points) == n and evaluated_splats(obj) == []
        return
    obj.arap_gs.display_quality = False
    assert evaluated_splats(obj) == [("POINTCLOUD", n)]
    obj.arap_gs.display_quality = True
    drawn = evaluated_splats(obj)
    assert len(drawn) == n and set(drawn) == {("MESH", 12)}  # one icosahedron per Gaussian


@pytest.mark.parametrize("quality", [False, True])
def test_dimensions_are_the_box_of_the_gaussians(fresh, data, quality):
    """The object's bounds (N panel Dimensions, Object.bound_box) hold the box around the Gaussians'
    centres in every display mode: the display's points and instances once gave 0 x 0 x 0. (How
    much more they hold is Blender's: 4.5 adds each point's radius, 4.2 the largest radius to every
    side, 3.4 nothing.)"""
    obj = import_file(data("playbot/playbot_lod5.ply"))
    if not sd.is_native(obj):
        obj.arap_gs.display_quality = quality
    bpy.context.view_layer.update()
    p = sd.positions(obj).astype(np.float64)
    corners = np.array([tuple(c) for c in obj.bound_box])
    assert (corners.min(axis=0) <= p.min(axis=0) + 1e-5).all() and (corners.max(axis=0) >= p.max(axis=0) - 1e-5).all()
    dimensions = np.array(obj.dimensions) / np.abs(np.array(obj.scale))
    assert (dimensions >= np.ptp(p, axis=0) - 1e-5).all(), dimensions


@pytest.mark.parametrize("quality", [False, True])
def test_the_bounds_geometry_draws_nothing(fresh, data, quality):
    """What gives a mesh splat its bounds is a face of no area from the box's lowest to its highest
    corner: no loose vertex (Blender draws those as dots in Object Mode: two selection-coloured dots
    at the box's corners once showed over the splat), no loose edge (drawn as a line; an edge
    extruded from a loose one keeps its loose flag), nothing with an area."""
    obj = import_file(data("playbot/playbot_lod5.ply"))
    if sd.is_native(obj):
        pytest.skip("Blender 5.3's own splats: no display geometry")
    obj.arap_gs.display_quality = quality
    bpy.context.view_layer.update()
    mesh = obj.evaluated_get(bpy.context.evaluated_depsgraph_get()).data  # the display's mesh part
    in_edges = {v for e in mesh.edges for v in e.vertices}
    in_faces = {key for f in mesh.polygons for key in f.edge_keys}
    assert len(mesh.vertices) > 0 and in_edges == set(range(len(mesh.vertices)))
    assert all(tuple(sorted(e.vertices)) in in_faces for e in mesh.edges)
    assert not any(e.is_loose for e in mesh.edges)  # the flag Blender 3.x draws loose edges by
    assert len(mesh.polygons) > 0 and max(f.area for f in mesh.polygons) == 0.0
    p = sd.positions(obj).astype(np.float64)
    corners = np.array([tuple(v.co) for v in mesh.vertices])
    np.testing.assert_allclose(corners.min(axis=0), p.min(axis=0), atol=1e-6)
    np.testing.assert_allclose(corners.max(axis=0), p.max(axis=0), atol=1e-6)


def test_displays_of_files_from_an_older_addon_are_rebuilt(fresh, data):
    """A file whose display node group is older than the add-on's gets the current one, every splat
    object keeping its Quality and Splat Size (display_upgrade.py runs this when a file is opened)."""
    from arap_gs.blender.adapter import display

    obj = import_file(data("playbot/playbot_lod5.ply"))
    if sd.is_native(obj):
        pytest.skip("Blender 5.3's own splats: no display")
    obj.arap_gs.display_quality, obj.arap_gs.splat_size = True, 1.5
    modifier = obj.modifiers[display.MODIFIER_NAME]
    modifier.node_group["arapgs_version"] = display.GROUP_VERSION - 1  # as an older add-on left it
    assert display.upgrade_old_displays() == 1
    assert modifier.node_group is not None and modifier.node_group["arapgs_version"] == display.GROUP_VERSION
    assert obj.arap_gs.display_quality and obj.arap_gs.splat_size == 1.5
    drawn = evaluated_splats(obj)
    assert len(drawn) == sd.count(obj) and set(drawn) == {("MESH", 12)}
    assert display.upgrade_old_displays() == 0  # nothing old left


def test_import_uses_the_splat_engine_when_nothing_else_renders(fresh, data):
    """Into a scene of EEVEE (Blender's default) with nothing else to render, an import sets the engine
    to Gaussian Splat, which draws the splat in Rendered shading and F12 (EEVEE below 4.2 draws no
    Points display); with other geometry, or with Import's option off, the scene keeps its engine.
    Blender 5.3's own splats are drawn by EEVEE: the engine stays."""
    from arap_gs.blender import compat

    scene = bpy.context.scene
    scene.render.engine = compat.eevee_engine_id()
    obj = import_file(data("playbot/playbot_lod5.ply"))
    assert scene.render.engine == (compat.eevee_engine_id() if sd.is_native(obj) else "ARAPGS_SPLAT")
    scene.render.engine = compat.eevee_engine_id()
    import_file(data("playbot/playbot_lod5.ply"), splat_engine=False)
    assert scene.render.engine == compat.eevee_engine_id()
    bpy.ops.mesh.primitive_cube_add()  # the default cube: Gaussian Splat would leave it out of F12
    import_file(data("playbot/playbot_lod4.ply"))
    assert scene.render.engine == compat.eevee_engine_id()


def nudge_first_gaussian(obj):
    if sd.is_native(obj):
        obj.data.attributes["position"].data[0].vector.x += 1.0
    else:
        obj.data.vertices[0].co.x += 1.0


def test_export_refuses_to_overwrite_its_source(fresh, copy_of):
    source = copy_of("lod_tiles/lod5_tile_0.ply")
    before = source.read_bytes()
    obj = import_file(source)
    nudge_first_gaussian(obj)
    with pytest.raises(RuntimeError, match="imported from; choose another name"):
        bpy.ops.arap_gs.export_ply(filepath=str(source))
    assert source.read_bytes() == before
    assert bpy.ops.arap_gs.export_ply(filepath=str(source), overwrite_source=True) == {"FINISHED"}
    assert source.read_bytes() != before


def test_import_of_a_bad_file_reports_and_creates_nothing(fresh, tmp_path):
    bad = tmp_path / "bad.ply"
    bad.write_bytes(b"ply\nformat binary_little_endian 1.0\nelement vertex 10\nproperty float x\nend_header\n")
    with pytest.raises(RuntimeError, match="bad.ply"):
        bpy.ops.arap_gs.import_ply(filepath=str(bad))
    assert len(bpy.data.objects) == 0


def test_standard_layout_export(fresh, data, tmp_path, addon):
    source = data("fruit_drops/fruit_drops_minimal.ply")
    import_file(source)
    out = tmp_path / "std.ply"
    assert bpy.ops.arap_gs.export_ply(filepath=str(out), ply_layout="STANDARD") == {"FINISHED"}
    a, b = addon.load_ply(source), addon.load_ply(out)
    assert [p[0] for p in b.source_layout["properties"]] == [p[0] for p in a.source_layout["properties"]]
    for field in ("means", "normals", "f_dc", "f_rest", "opacity", "log_scales", "rotations"):
        np.testing.assert_array_equal(getattr(a, field), getattr(b, field))
    np.testing.assert_array_equal(a.extra("transform"), b.extra("transform"))


def test_export_of_a_moved_object_equals_the_engine_transform(fresh, data, tmp_path, addon):
    from arap_gs.blender.adapter import splat_object as so

    source = data("fruit_drops/fruit_drops_minimal.ply")
    obj = import_file(source, axis="Y_DOWN")
    obj.rotation_euler = (obj.rotation_euler.x + 0.4, 0.3, -1.1)
    obj.location = (0.5, -2.0, 1.0)
    obj.scale = (2.0, 2.0, 2.0)
    bpy.context.view_layer.update()
    out = tmp_path / "moved.ply"
    assert bpy.ops.arap_gs.export_ply(filepath=str(out)) == {"FINISHED"}

    # The matrix from the file's axes to the placed object's, computed here independently.
    axis = np.eye(4)
    axis[1:3, 1:3] = [[0, 1], [-1, 0]]  # rotation of -90 degrees about X
    matrix = np.linalg.inv(axis) @ np.array(obj.matrix_world)
    np.testing.assert_allclose(so.data_transform(obj), matrix, atol=1e-6)

    exported, rest = addon.load_ply(out), addon.load_ply(source)
    expected = addon.transform_scene(rest.copy(), matrix)
    np.testing.assert_allclose(exported.means, rest.means @ matrix[:3, :3].T + matrix[:3, 3], atol=1e-5)
    np.testing.assert_allclose(exported.log_scales, rest.log_scales + np.log(2.0), atol=1e-5)
    for field in ("means", "rotations", "log_scales", "f_rest", "f_dc", "opacity"):
        np.testing.assert_allclose(getattr(exported, field), getattr(expected, field), atol=1e-5, err_msg=field)
    np.testing.assert_array_equal(exported.extra("transform"), rest.extra("transform"))


def test_export_without_transform_keeps_the_data(fresh, data, tmp_path):
    source = data("playbot/playbot_lod5.ply")
    obj = import_file(source)
    obj.location = (3.0, 0.0, 0.0)
    out = tmp_path / "kept.ply"
    assert bpy.ops.arap_gs.export_ply(filepath=str(out), apply_transform=False) == {"FINISHED"}
    assert out.read_bytes() == source.read_bytes()
