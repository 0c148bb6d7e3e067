"""The add-on's pure logic (arap_gs.bridge), without Blender."""

import numpy as np
import pytest
from scipy.spatial.transform import Rotation

import arap_gs
from arap_gs.bridge import columns as cols
from arap_gs.bridge import display as disp
from arap_gs.bridge import layout as lay
from conftest import data_file


@pytest.mark.parametrize("ply_type,values", [
    ("float", [0.0, -1.5, 3.25e-30]),
    ("char", [-128, 0, 127]),
    ("uchar", [0, 200, 255]),
    ("short", [-32768, 5, 32767]),
    ("ushort", [0, 40000, 65535]),
    ("int", [-2**31, 0, 2**31 - 1]),
    ("uint", [0, 2**31 + 7, 2**32 - 1]),
])
def test_storage_round_trip_is_exact(ply_type, values):
    original = np.array(values, dtype=lay._NUMPY[ply_type])
    stored = lay.to_storage(original, ply_type)
    assert stored.dtype in (np.float32, np.int32) and stored.flags.c_contiguous
    back = lay.from_storage(stored, ply_type)
    assert back.dtype == original.dtype
    np.testing.assert_array_equal(back, original)


def test_unknown_type_is_rejected():
    with pytest.raises(ValueError, match="unknown PLY property type 'half'"):
        lay.attribute_type("half")


def test_column_slots_follow_the_engine():
    assert cols.column_slot("f_rest_12") == ("f_rest", 12)
    assert cols.column_slot("f_rest_0") == ("f_rest", 0)
    assert cols.column_slot("f_rest_07") is None  # not canonical: an extra property
    assert cols.column_slot("rot_3") == ("rotations", 3)
    assert cols.column_slot("transform") is None


def test_columns_rebuild_the_same_file(tmp_path):
    path = data_file("fruit_drops/fruit_drops_minimal.ply")
    scene = arap_gs.load_ply(path)
    record = lay.scene_record(scene)
    assert record["properties"][-1] == ["transform", "float"]
    rebuilt = cols.scene_from_columns(scene.means.copy(), cols.scene_columns(scene), record)
    rebuilt.source_layout = lay.source_layout(record)
    out = tmp_path / "rebuilt.ply"
    arap_gs.save_ply(rebuilt, out)
    assert out.read_bytes() == path.read_bytes()


def test_missing_column_is_named():
    scene = arap_gs.load_ply(data_file("playbot/playbot_lod5.ply"))
    columns = cols.scene_columns(scene)
    del columns["f_rest_3"]
    with pytest.raises(ValueError, match="f_rest_3"):
        cols.scene_from_columns(scene.means, columns, lay.scene_record(scene))


def test_damaged_record_is_an_error():
    with pytest.raises(ValueError, match="no Gaussian splat layout"):
        lay.record_from_json("")
    with pytest.raises(ValueError, match="damaged"):
        lay.record_from_json('{"sh_degree": 1}')


def test_source_layout_binding_validates_types():
    scene = arap_gs.scene_from_arrays(np.zeros((1, 3)), np.zeros((1, 3)), np.zeros(1), np.zeros((1, 3)),
                                      [[1, 0, 0, 0]])
    assert scene.source_layout is None
    with pytest.raises(ValueError, match="unknown type 'flt'"):
        scene.source_layout = {"header_lines": [], "properties": [("x", "flt")]}


def test_euler_matches_scipy():
    rng = np.random.default_rng(1)
    q = rng.normal(size=(500, 4)) * rng.uniform(0.5, 2.0, size=(500, 1))  # un-normalised, as files store them
    q[:3] = [[1, 0, 0, 0], [0.7071, 0, 0.7071, 0], [0.7071, 0, -0.7071, 0]]  # identity and gimbal lock
    euler = disp.matrices_to_euler_xyz(disp.quaternion_matrices(q))
    np.testing.assert_allclose(disp.quaternions_to_euler_xyz(q), euler, atol=1e-5)
    # Blender's XYZ Euler is scipy's extrinsic "xyz": R = Rz Ry Rx.
    expected = Rotation.from_quat(q[:, [1, 2, 3, 0]]).as_matrix()
    got = Rotation.from_euler("xyz", euler.astype(np.float64)).as_matrix()
    np.testing.assert_allclose(got, expected, atol=2e-5)


def test_display_colour_and_alpha():
    f_dc = np.array([[0.0, 0.0, 0.0], [10.0, -10.0, 1.0]], dtype=np.float32)
    out = disp.display_color(f_dc, np.array([0.0, 2.0], dtype=np.float32))
    srgb = disp.linear_to_srgb(out[:, :3])
    np.testing.assert_allclose(srgb[0], 0.5, atol=1e-6)
    np.testing.assert_allclose(srgb[1], [1.0, 0.0, 0.5 + disp.SH_C0], atol=1e-6)
    np.testing.assert_allclose(out[:, 3], [0.5, 1 / (1 + np.exp(-2.0))], atol=1e-6)


def test_display_attributes_in_chunks_are_the_whole_arrays_computation(monkeypatch):
    """display_attributes computes CHUNK rows at a time; every row's values are those of one
    computation over the whole arrays (same float64 maths, one rounding to float32)."""
    rng = np.random.default_rng(5)
    n = 2 * 1000 + 37
    f_dc, opacity = rng.normal(size=(n, 3)).astype(np.float32), rng.normal(scale=5, size=n).astype(np.float32)
    log_scales = rng.normal(-4, 2, size=(n, 3)).astype(np.float32)
    rotations = rng.normal(size=(n, 4)).astype(np.float32)
    rotations[7] = [0.5, 0.5, -0.5, 0.5]  # gimbal lock: pitch of 90 degrees
    rotations[8] = 0.0
    log_scales[9] = 200.0  # overflows to inf
    monkeypatch.setattr(disp, "CHUNK", 1000)
    chunked = disp.display_attributes(f_dc, opacity, log_scales, rotations)
    log64 = log_scales.astype(np.float64)
    with np.errstate(over="ignore"):
        whole = {disp.COLOR: disp.display_color(f_dc, opacity), disp.SCALE: np.exp(log64).astype(np.float32),
                 disp.ROTATION: disp.quaternions_to_euler_xyz(rotations),
                 disp.RADIUS: np.exp(log64.mean(axis=1)).astype(np.float32)}
    for name in disp.DISPLAY_ATTRIBUTES:
        assert chunked[name].dtype == np.float32
        np.testing.assert_array_equal(chunked[name], whole[name], err_msg=name)
