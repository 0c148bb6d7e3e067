"""The splat formats in Blender: import and export of compressed PLY, SPZ, SOG, .splat and glTF
through the operators, as a user runs them (Blender 5.3's own SPZ importer reading the
add-on's files is in check_native.py)."""

import bpy
import numpy as np
import pytest

import splat_data as sd

SOURCE = "fruit_drops/fruit_drops_minimal.ply"   # SH degree 3, un-normalised quaternions
FORMATS = {"compressed-ply": ".compressed.ply", "spz": ".spz", "sog": ".sog", "splat": ".splat", "gltf": ".glb"}


def import_file(path, **options):
    assert bpy.ops.arap_gs.import_ply(filepath=str(path), **options) == {"FINISHED"}
    return bpy.context.active_object


def test_the_import_browser_lists_every_format():
    props = bpy.ops.arap_gs.import_ply.get_rna_type().properties
    shown = props["filter_glob"].default.split(";")
    # Blender matches the patterns against whole paths: a SOG folder's meta.json needs "*/meta.json"
    # (the browser itself is checked in a window: tests/blender/window_session.py).
    assert {"*.ply", "*.spz", "*.sog", "*.splat", "*.glb", "*.gltf", "*/meta.json", "*/lod-meta.json"} <= set(shown)
    assert all(len(pattern) < 16 for pattern in shown)  # Blender copies each into 16 bytes
    exports = bpy.ops.arap_gs.export_ply.get_rna_type().properties
    assert {item.identifier for item in exports["file_format"].enum_items} == {"auto", "ply", *FORMATS}


@pytest.mark.parametrize("fmt", sorted(FORMATS))
def test_import_gives_what_the_engine_reads(fresh, data, tmp_path, addon, fmt):
    """A file the engine wrote imports as exactly the scene the engine reads from it."""
    path = tmp_path / ("scene" + FORMATS[fmt])
    addon.save_splats(addon.load_ply(data(SOURCE)), path)
    expected = addon.load_splats(path)
    obj = import_file(path, axis="NONE")
    assert obj.name == "scene" and sd.count(obj) == len(expected)
    np.testing.assert_array_equal(sd.positions(obj), expected.means)
    from arap_gs.blender.adapter import splat_object as so
    held = so.scene_from_object(obj, keep_layout=False)
    assert held.sh_degree == expected.sh_degree
    for name in ("means", "f_dc", "f_rest", "opacity", "log_scales"):
        np.testing.assert_array_equal(getattr(held, name), getattr(expected, name), err_msg=name)
    # Blender 5.3's splats hold unit quaternions; the mesh storage keeps them as read.
    unit = expected.rotations / np.linalg.norm(expected.rotations, axis=1, keepdims=True)
    np.testing.assert_allclose(held.rotations, unit if sd.is_native(obj) else expected.rotations, atol=1e-6)


@pytest.mark.parametrize("fmt", sorted(FORMATS))
def test_export_writes_what_the_engine_writes(fresh, data, tmp_path, addon, fmt):
    """Export in a format (chosen by name, and by the File Format option) gives the same bytes as the
    engine writing the object's scene in that format: the operator adds nothing and loses nothing."""
    obj = import_file(data(SOURCE))
    as_ply = tmp_path / "object.ply"
    assert bpy.ops.arap_gs.export_ply(filepath=str(as_ply)) == {"FINISHED"}
    by_name = tmp_path / ("by_name" + FORMATS[fmt])
    assert bpy.ops.arap_gs.export_ply(filepath=str(by_name)) == {"FINISHED"}
    by_option = tmp_path / "by_option.ply"
    assert bpy.ops.arap_gs.export_ply(filepath=str(by_option), file_format=fmt) == {"FINISHED"}
    written = tmp_path / ("by_option" + FORMATS[fmt])
    assert not by_option.exists() and written.exists()
    reference = tmp_path / ("engine" + FORMATS[fmt])
    addon.save_splats(addon.load_ply(as_ply), reference)
    assert by_name.read_bytes() == reference.read_bytes() == written.read_bytes()
    assert obj.name in bpy.data.objects


def test_gltf_with_its_bin_imports_and_exports(fresh, data, tmp_path, addon):
    """A .gltf (JSON, its buffer in a .bin beside it) imports as the engine reads it, and exporting to a
    .gltf name writes both files, which read back as the object's scene."""
    path = tmp_path / "text.gltf"
    addon.save_splats(addon.load_ply(data(SOURCE)), path)
    assert (tmp_path / "text.bin").is_file()
    obj = import_file(path, axis="NONE")
    assert obj.name == "text"
    np.testing.assert_array_equal(sd.positions(obj), addon.load_splats(path).means)
    out = tmp_path / "out.gltf"
    assert bpy.ops.arap_gs.export_ply(filepath=str(out), file_format="gltf") == {"FINISHED"}
    assert out.is_file() and (tmp_path / "out.bin").is_file() and not (tmp_path / "out.glb").exists()
    np.testing.assert_array_equal(addon.load_splats(out).means, addon.load_splats(path).means)
    # glTF Compression SPZ (the draft extension): the splats as one SPZ blob, a few times smaller
    spz = tmp_path / "small.glb"
    assert bpy.ops.arap_gs.export_ply(filepath=str(spz), gltf_compression="spz") == {"FINISHED"}
    scene, info = addon.load_splats(spz, return_info=True)
    assert "compression_spz_2" in info["detail"] and len(scene) == len(addon.load_splats(path))
    assert spz.stat().st_size < ((tmp_path / "out.bin").stat().st_size + out.stat().st_size) / 3


def test_export_sh_degree_option(fresh, data, tmp_path, addon):
    import_file(data(SOURCE))
    out = tmp_path / "low.spz"
    assert bpy.ops.arap_gs.export_ply(filepath=str(out), sh_degree="1") == {"FINISHED"}
    assert addon.load_splats(out).sh_degree == 1
    out3 = tmp_path / "v3.spz"
    assert bpy.ops.arap_gs.export_ply(filepath=str(out3), spz_version="3") == {"FINISHED"}
    assert out3.read_bytes()[:2] == b"\x1f\x8b" and out.read_bytes()[:4] == b"NGSP"


def test_a_failed_export_leaves_no_file(fresh, data, tmp_path):
    import_file(data(SOURCE))
    missing = tmp_path / "no_such_folder" / "out.spz"
    with pytest.raises(RuntimeError):
        bpy.ops.arap_gs.export_ply(filepath=str(missing))
    assert not missing.parent.exists()
    assert sorted(p.name for p in tmp_path.iterdir()) == []


@pytest.mark.parametrize("fmt", ["ply", *sorted(FORMATS)])
def test_an_export_failing_midway_keeps_the_previous_file_and_leaves_no_other(fresh, data, tmp_path, fmt):
    """A write that fails after part of the file is written (a file size limit, as a full disk
    does): Export reports it naming the file, the file that was there keeps its bytes, and no
    temporary file is left beside it."""
    import resource
    import signal

    import_file(data(SOURCE))
    target = tmp_path / ("out" + FORMATS.get(fmt, ".ply"))
    target.write_bytes(b"the previous export")
    previous = signal.signal(signal.SIGXFSZ, signal.SIG_IGN)  # over the limit: EFBIG, not a signal
    soft, hard = resource.getrlimit(resource.RLIMIT_FSIZE)
    resource.setrlimit(resource.RLIMIT_FSIZE, (20_000, hard))  # every format of the scene is larger
    try:
        with pytest.raises(RuntimeError, match=f"{target.name}.*(write failed|too large)"):
            bpy.ops.arap_gs.export_ply(filepath=str(target))
    finally:
        resource.setrlimit(resource.RLIMIT_FSIZE, (soft, hard))
        signal.signal(signal.SIGXFSZ, previous)
    assert target.read_bytes() == b"the previous export"
    assert sorted(p.name for p in tmp_path.iterdir()) == [target.name]


def test_a_corrupt_file_reports_and_creates_nothing(fresh, tmp_path):
    bad = tmp_path / "bad.spz"
    bad.write_bytes(b"NGSP\x04\x00\x00\x00" + b"\xff" * 24)
    with pytest.raises(RuntimeError, match="bad.spz"):
        bpy.ops.arap_gs.import_ply(filepath=str(bad))
    assert len(bpy.data.objects) == 0
