"""Import and export of splat objects, as a user runs them (operators)."""

import bpy
import numpy as np
import pytest
from mathutils import Quaternion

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


def test_every_property_is_an_attribute(fresh, data, addon):
    source = data("fruit_drops/fruit_drops_minimal.ply")
    scene = addon.load_ply(source)
    obj = import_file(source, axis="NONE")
    mesh = obj.data
    n = scene.count
    assert len(mesh.vertices) == n
    co = np.empty(3 * n, dtype=np.float32)
    mesh.vertices.foreach_get("co", co)
    np.testing.assert_array_equal(co.reshape(n, 3), scene.means)
    names = [p[0] for p in scene.source_layout["properties"] if p[0] not in ("x", "y", "z")]
    assert "transform" in names and len(names) == 3 + 3 + 45 + 1 + 3 + 4 + 1
    for name in names:
        attr = mesh.attributes[name]
        assert (attr.data_type, attr.domain) == ("FLOAT", "POINT")
        values = np.empty(n, dtype=np.float32)
        attr.data.foreach_get("value", values)
        if name == "transform":
            expected = scene.extra("transform")
        elif name.startswith("f_rest_"):
            expected = scene.f_rest[:, int(name[7:])]
        else:
            field = {"f": "f_dc", "o": "opacity", "s": "log_scales", "r": "rotations", "n": "normals"}[name[0]]
            index = {"nx": 0, "ny": 1, "nz": 2}.get(name, int(name[-1]) if name[-1].isdigit() else None)
            array = getattr(scene, field)
            expected = array if index is None else array[:, index]
        np.testing.assert_array_equal(values, expected, err_msg=name)


def test_display_rotation_matches_mathutils(fresh, data, addon):
    scene = addon.load_ply(data("playbot/playbot_lod5.ply"))
    obj = import_file(data("playbot/playbot_lod5.ply"))
    n = scene.count
    euler = np.empty(3 * n, dtype=np.float32)
    obj.data.attributes["arapgs_rotation"].data.foreach_get("vector", euler)
    euler = euler.reshape(n, 3)
    for i in range(0, n, 97):  # an independent reference: mathutils' own conversion
        q = Quaternion([float(v) for v in scene.rotations[i]]).normalized()
        m_expected = np.array(q.to_matrix())
        from mathutils import Euler
        m_got = np.array(Euler([float(v) for v in euler[i]], "XYZ").to_matrix())
        np.testing.assert_allclose(m_got, m_expected, atol=1e-5)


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
    n = len(obj.data.vertices)
    obj.arap_gs.display_quality = False
    assert evaluated_splats(obj) == [("POINTCLOUD", n)]
    obj.arap_gs.display_quality = True
    drawn = evaluated_splats(obj)
    assert len(drawn) == n and set(drawn) == {("MESH", 12)}  # one icosahedron per Gaussian


def test_export_refuses_to_overwrite_its_source(fresh, copy_of):
    source = copy_of("lod_tiles/lod5_tile_0.ply")
    before = source.read_bytes()
    obj = import_file(source)
    obj.data.vertices[0].co.x += 1.0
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
    assert bpy.ops.arap_gs.export_ply(filepath=str(out), layout="STANDARD") == {"FINISHED"}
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
