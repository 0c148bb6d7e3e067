"""File names and splat formats in the import and export operators (pure Python)."""

import pytest

from arap_gs.bridge.format_names import format_of_name, splat_name, with_format_ending
from arap_gs.bridge.settings import ExportSettings, ImportSettings


@pytest.mark.parametrize("name, expected", [
    ("a/scene.ply", "ply"), ("scene.compressed.ply", "compressed-ply"), ("S.SPZ", "spz"), ("x.sog", "sog"),
    ("x.splat", "splat"), ("out/meta.json", "sog"), ("scene", None), ("scene.json", None),
    ("x.glb", "gltf"), ("x.GLTF", "gltf")])
def test_format_of_name(name, expected):
    assert format_of_name(name) == expected


@pytest.mark.parametrize("path, fmt, expected", [
    ("/t/a_edited", "auto", "/t/a_edited.ply"),                 # no ending: PLY
    ("/t/a.spz", "auto", "/t/a.spz"),                           # the name decides
    ("/t/a.ply", "spz", "/t/a.spz"),
    ("/t/a.compressed.ply", "ply", "/t/a.ply"),                 # the longer ending is the format's
    ("/t/a.ply", "compressed-ply", "/t/a.compressed.ply"),
    ("/t/a.spz", "spz", "/t/a.spz"),
    ("/t/folder/meta.json", "sog", "/t/folder/meta.json"),      # a SOG folder stays one
    ("/t/folder/meta.json", "spz", "/t/folder.spz"),
    ("/t/a.sog", "splat", "/t/a.splat"),
    ("", "spz", ""),
    ("/t/a.ply", "gltf", "/t/a.glb"),                           # glTF's own ending: binary
    ("/t/a.gltf", "gltf", "/t/a.gltf"),                         # ... or JSON, as named
    ("/t/a.gltf", "ply", "/t/a.ply"),
])
def test_with_format_ending(path, fmt, expected):
    assert with_format_ending(path, fmt) == expected


@pytest.mark.parametrize("path, expected", [
    ("/t/guitar.compressed.ply", "guitar"), ("/t/bike.spz", "bike"), ("/t/robot/meta.json", "robot"),
    ("/t/a.b.ply", "a.b"), ("/t/x.sog", "x"), ("/t/.spz", "Splat"), ("/t/0_0/meta.json", "0_0"),
    ("/t/cat.glb", "cat"), ("/t/cat.gltf", "cat")])
def test_splat_name(path, expected):
    assert splat_name(path) == expected


def test_a_level_of_detail_set_is_named_after_its_folder_and_level(tmp_path):
    """splat-transform writes a set as robot/lod-meta.json and one folder per level's part
    (robot/0_0/meta.json, robot/2_0/meta.json, ...): the object is named after the scene."""
    robot = tmp_path / "robot"
    for part in ("0_0", "2_0", "2_1"):
        (robot / part).mkdir(parents=True)
        (robot / part / "meta.json").write_text("{}")
    (robot / "lod-meta.json").write_text("{}")
    assert splat_name(robot / "lod-meta.json") == "robot LOD 0"  # -1: the finest level, 0
    assert splat_name(robot / "lod-meta.json", lod_level=3) == "robot LOD 3"
    assert splat_name(robot / "2_0" / "meta.json") == "robot LOD 2"
    assert splat_name(robot / "2_1" / "meta.json") == "robot LOD 2 part 1"
    (robot / "lod-meta.json").unlink()  # without the set's file, 2_0 is a SOG folder like any other
    assert splat_name(robot / "2_0" / "meta.json") == "2_0"


def test_settings_refuse_bad_format_options():
    with pytest.raises(ValueError, match="file_format: expected one of"):
        ExportSettings(filepath="a.x", file_format="obj")
    with pytest.raises(ValueError, match="sh_degree: expected -1"):
        ExportSettings(filepath="a.ply", sh_degree=4)
    with pytest.raises(ValueError, match="spz_version: expected 3 or 4"):
        ExportSettings(filepath="a.spz", spz_version=2)
    with pytest.raises(ValueError, match="lod_level: expected -1"):
        ImportSettings(filepath="a.sog", lod_level=-2)
