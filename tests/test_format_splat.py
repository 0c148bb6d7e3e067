""".splat (antimatter15): the engine writes, splat-transform 2.7.1 reads it (it cannot write
.splat), both decode it alike, and the decoded scene is within the derived bounds.

Bounds (native/formats/splat_file.cpp): positions exact; log-scale through a float32 linear
scale; colour 0.5 + C0·f_dc and sigmoid(opacity) rounded to 8 bits (within 1/510) with
colours outside [0, 1] clamped; rotation bytes round(128·q/|q| + 128), which the reader
maps back as byte/127.5 − 1: each component within 1/127.5 of a scaled q, so the rotation
angle is within 2·asin(2/127.5).
"""

import math

import numpy as np
import pytest

import arap_gs
from conftest import data_file
from scene_compare import rotation_angle_between
from splat_files import read_plain_ply
from splat_transform import convert

C0 = 0.28209479177387814
SOURCES = ["donut/donut.ply", "fruit_drops/fruit_drops_minimal.ply", "playbot/playbot_lod5.ply",
           "lod_tiles/lod4_tile_0.ply"]


def sigmoid(x):
    return 1 / (1 + np.exp(-np.asarray(x, np.float64)))


def scene_of(means, rotations=None, log_scales=None, f_dc=None, opacity=None):
    n = len(means)
    return arap_gs.scene_from_arrays(
        np.asarray(means, np.float32), np.zeros((n, 3)) if f_dc is None else f_dc,
        np.zeros(n) if opacity is None else opacity, np.zeros((n, 3)) if log_scales is None else log_scales,
        np.tile([1, 0, 0, 0], (n, 1)) if rotations is None else rotations)


@pytest.fixture(params=SOURCES)
def written(request, tmp_path):
    """(source scene, our .splat of it, splat-transform's decoding of that file)."""
    source = arap_gs.load_ply(data_file(request.param))
    ours = tmp_path / "ours.splat"
    arap_gs.save_splats(source, ours)
    decoded = tmp_path / "decoded.ply"
    convert(ours, decoded)
    return source, ours, read_plain_ply(decoded)


def test_file_is_32_bytes_per_splat_without_sh(written):
    source, ours, theirs = written
    assert ours.stat().st_size == 32 * len(source)
    assert arap_gs.splat_format(ours) == "splat"
    assert theirs.sh_degree == 0 and arap_gs.load_splats(ours).sh_degree == 0


def test_splat_transform_decodes_it_within_the_bounds(written):
    source, _, theirs = written
    assert len(theirs) == len(source)
    assert np.array_equal(theirs.means, np.asarray(source.means))

    log_scales = np.asarray(source.log_scales, np.float64)
    # exp rounded to float32 (relative 2^-24), its log rounded to float32 again
    scale_bound = 2.0 ** -24 + np.spacing(np.abs(log_scales).astype(np.float32))
    assert np.all(np.abs(theirs.log_scales - log_scales) <= scale_bound)

    colour = 0.5 + C0 * np.asarray(source.f_dc, np.float64)
    decoded_colour = 0.5 + C0 * theirs.f_dc.astype(np.float64)
    inside = (colour >= 0) & (colour <= 1)
    assert np.all(np.abs(decoded_colour - colour)[inside] <= 1 / 510 + 1e-6)  # 1e-6: float32 f_dc
    # out of gamut: clamped to the nearest end exactly (bytes 0 and 255)
    assert np.array_equal(theirs.f_dc[colour < 0], np.full((colour < 0).sum(), np.float32(-0.5 / C0)))
    assert np.array_equal(theirs.f_dc[colour > 1], np.full((colour > 1).sum(), np.float32(0.5 / C0)))

    alpha_error = np.abs(sigmoid(theirs.opacity) - sigmoid(source.opacity))
    assert alpha_error.max() <= 1 / 510 + 1e-6  # 1e-6: the reader's alpha clamp

    angle = rotation_angle_between(theirs.rotations, source.rotations)
    assert angle.max() <= 2 * math.asin(2 / 127.5) + 1e-6


def test_engine_reads_it_back_as_splat_transform_does(written):
    _, ours, theirs = written
    back = arap_gs.load_splats(ours)
    for name in ("means", "log_scales", "f_dc", "opacity", "rotations"):
        assert np.array_equal(np.asarray(getattr(back, name)), getattr(theirs, name)), name


def test_some_colours_of_the_real_scenes_are_out_of_gamut():
    """The clamping branch of the bound test is exercised by real data, not vacuous."""
    colours = [0.5 + C0 * np.asarray(arap_gs.load_ply(data_file(s)).f_dc) for s in SOURCES]
    assert any(((c < 0) | (c > 1)).any() for c in colours)


def test_zero_quaternion_is_written_as_the_identity(tmp_path):
    scene = scene_of(np.zeros((2, 3)), rotations=np.array([[0, 0, 0, 0], [0, 0, 0, 3]], np.float32))
    out = tmp_path / "q.splat"
    arap_gs.save_splats(scene, out)
    records = np.frombuffer(out.read_bytes(), np.uint8).reshape(2, 32)
    assert records[0, 28:].tolist() == [255, 128, 128, 128]
    assert records[1, 28:].tolist() == [128, 128, 128, 255]
    back = arap_gs.load_splats(out)
    assert rotation_angle_between(back.rotations, [[1, 0, 0, 0], [0, 0, 0, 1]]).max() <= 2 * math.asin(2 / 127.5)


def test_bytes_decode_as_the_reader_defines(tmp_path):
    """One hand-made record: colour byte/255, alpha clamped before the logit, rotation
    byte/255·2 − 1 normalised."""
    record = np.zeros(1, [("p", "<f4", 3), ("s", "<f4", 3), ("c", "u1", 4), ("r", "u1", 4)])
    record["p"] = [1.5, -2, 3]
    record["s"] = [1, 0.5, 2]
    record["c"] = [0, 255, 51, 255]
    record["r"] = [255, 0, 128, 128]
    path = tmp_path / "one.splat"
    path.write_bytes(record.tobytes())
    s = arap_gs.load_splats(path)
    assert np.asarray(s.means).tolist() == [[1.5, -2, 3]]
    assert np.allclose(s.log_scales, np.log([[1, 0.5, 2]]), atol=1e-7)
    assert np.allclose(s.f_dc, [[-0.5 / C0, 0.5 / C0, (51 / 255 - 0.5) / C0]], atol=1e-6)
    assert np.isclose(s.opacity[0], math.log((1 - 1e-6) / 1e-6), atol=1e-5)
    r = np.array([1, -1, 1 / 255, 1 / 255])
    assert np.allclose(s.rotations, [r / np.linalg.norm(r)], atol=1e-7)


def test_size_not_a_multiple_of_32_is_refused(tmp_path):
    out = tmp_path / "ok.splat"
    arap_gs.save_splats(scene_of(np.zeros((3, 3))), out)
    bad = tmp_path / "bad.splat"
    bad.write_bytes(out.read_bytes()[:-5])
    with pytest.raises(ValueError, match=r"bad\.splat: a \.splat file holds 32 bytes per splat, but this one has 91"):
        arap_gs.load_splats(bad)


def test_empty_file_is_refused_and_never_written(tmp_path):
    """An empty .splat cannot be told from a failed download (the format has no header):
    reading one says it is empty, as splat-transform refuses it too, and an empty scene is
    not written as one."""
    out = tmp_path / "empty.splat"
    with pytest.raises(ValueError, match="empty.splat: a .splat file of 0 splats would be an empty file"):
        arap_gs.save_splats(scene_of(np.zeros((0, 3))), out)
    assert not out.exists()
    out.write_bytes(b"")
    with pytest.raises(ValueError, match="empty.splat: the file is empty"):
        arap_gs.load_splats(out)


def test_the_name_is_what_makes_it_a_splat(tmp_path):
    out = tmp_path / "x.splat"
    arap_gs.save_splats(scene_of(np.zeros((2, 3))), out)
    other = tmp_path / "x.bin"
    other.write_bytes(out.read_bytes())
    with pytest.raises(ValueError, match="x.bin: not a splat file"):
        arap_gs.load_splats(other)


def test_zero_scale_is_named_by_the_nonfinite_check(tmp_path):
    scene = scene_of(np.zeros((3, 3)), log_scales=np.array([[0, 0, 0], [-200, 0, 0], [0, 0, 0]], np.float32))
    out = tmp_path / "zero.splat"
    arap_gs.save_splats(scene, out)  # exp(-200) is 0 in float32: log(0) = -inf on reading
    with pytest.raises(ValueError, match="zero.splat"):
        arap_gs.load_splats(out)
    back, info = arap_gs.load_splats(out, drop_nonfinite=True, return_info=True)
    assert info["dropped_nonfinite"] == 1 and len(back) == 2


def test_sh_is_dropped_on_write(tmp_path):
    source = arap_gs.load_ply(data_file("fruit_drops/fruit_drops_minimal.ply"))
    assert source.sh_degree == 3
    out = tmp_path / "fruit.splat"
    arap_gs.save_splats(source, out)
    back = arap_gs.load_splats(out)
    assert back.sh_degree == 0 and len(back) == len(source)
