"""PlayCanvas / SuperSplat compressed PLY: the real guitar file, both directions through
splat-transform 2.7.1 (the reference), the derived quantisation bounds, and hostile files.

Bounds (native/formats/compressed_ply_layout.hpp): position and log-scale within half a
step of 11 or 10 bits of the chunk's extent per axis; colour within half an 8-bit step of
the chunk's colour extent; opacity within 1/510 after the sigmoid; rotation within
4·asin(√6/2046) rad (smallest-three, 10 bits); SH within 1/64 (1/32 at the end bytes) over
[−4, 4], clamped outside.
"""

import math

import numpy as np
import pytest

import arap_gs
from conftest import data_file
from scene_compare import rotation_angle_between
from splat_files import (body_bytes, compressed_ply_bytes, header_lines, morton_order, read_compressed_ply,
                         read_plain_ply, standard_elements)
from splat_transform import convert

C0 = 0.28209479177387814
SOURCES = ["donut/donut.ply", "fruit_drops/fruit_drops_minimal.ply", "playbot/playbot_lod5.ply"]
# Opacity bytes 0 and 255: splat-transform decodes them to -inf and +inf, the engine to these.
ALPHA_EPS = 1e-6
LOGIT_ENDS = np.float32([math.log(ALPHA_EPS / (1 - ALPHA_EPS)), -math.log(1 / (1 - ALPHA_EPS) - 1)])


def sigmoid(x):
    return 1 / (1 + np.exp(-np.asarray(x, np.float64)))


def decoded_by_splat_transform(path, tmp_path):
    out = tmp_path / (path.name + ".decoded.ply")
    convert(path, out)
    return read_plain_ply(out)


def assert_same_decoding(ours, ref, alpha_bytes):
    """Our reading of a file equals splat-transform's, value for value, except that opacity
    bytes 0 and 255 give finite logits here where splat-transform gives ∓inf."""
    assert len(ours) == len(ref) and ours.sh_degree == ref.sh_degree
    for name in ("means", "log_scales", "f_dc", "rotations", "f_rest"):
        a, b = np.asarray(getattr(ours, name)).reshape(len(ref), -1), getattr(ref, name)
        assert np.array_equal(a, b), (name, np.abs(a - b).max())
    opacity = np.asarray(ours.opacity)
    ends = (alpha_bytes == 0) | (alpha_bytes == 255)
    assert np.array_equal(np.isinf(ref.opacity), ends)
    assert np.array_equal(opacity[~ends], ref.opacity[~ends])
    assert np.array_equal(opacity[alpha_bytes == 0], np.full((alpha_bytes == 0).sum(), LOGIT_ENDS[0]))
    assert np.array_equal(opacity[alpha_bytes == 255], np.full((alpha_bytes == 255).sum(), LOGIT_ENDS[1]))


def alpha_bytes_of(path):
    _, vertex, _ = read_compressed_ply(path)
    return vertex["packed_color"] & 0xFF


def per_splat_chunk_bounds(path, count):
    """(N, 18) float64: each splat's chunk record (splats are in file order, 256 per chunk)."""
    chunk, _, _ = read_compressed_ply(path)
    records = np.stack([chunk[name] for name in chunk.dtype.names], axis=1).astype(np.float64)
    return records[np.arange(count) // 256]


def quantisation_errors(decoded, source, path):
    """Max error / bound per attribute for a file written from ``source`` (decoded in file
    order, source reordered to match); every ratio must be ≤ 1."""
    n = len(source)
    order = morton_order(source.means)
    chunk = per_splat_chunk_bounds(path, n)
    steps = np.array([2047.0, 1023.0, 2047.0])
    ratios = {}

    def boxed(value, truth, lo, hi):
        extent = hi - lo
        bound = np.where(extent < 1e-5, extent, extent / (2 * steps)) + np.spacing(np.abs(truth).astype(np.float32))
        return (np.abs(value - truth) / bound).max(initial=0)

    src_means = np.asarray(source.means, np.float64)[order]
    ratios["position"] = boxed(np.asarray(decoded.means, np.float64), src_means, chunk[:, 0:3], chunk[:, 3:6])
    src_scales = np.clip(np.asarray(source.log_scales, np.float64)[order], -20, 20)
    ratios["log_scale"] = boxed(np.asarray(decoded.log_scales, np.float64), src_scales, chunk[:, 6:9], chunk[:, 9:12])

    src_colour = (np.asarray(source.f_dc, np.float64)[order] * C0 + 0.5).astype(np.float32)
    colour = 0.5 + C0 * np.asarray(decoded.f_dc, np.float64)
    colour_bound = (chunk[:, 15:18] - chunk[:, 12:15]) / 510 + 1e-6  # half a step; 1e-6: float32 rounding
    ratios["colour"] = (np.abs(colour - src_colour) / colour_bound).max(initial=0)

    opacity_error = np.abs(sigmoid(decoded.opacity) - sigmoid(np.asarray(source.opacity)[order]))
    ratios["opacity"] = opacity_error.max(initial=0) / (1 / 510 + ALPHA_EPS + 1e-7)

    component = math.sqrt(2) / 2046  # half a 10-bit step over [−1/√2, 1/√2]
    angle_bound = 4 * math.asin(math.sqrt(3) * component) + 1e-6
    angle = rotation_angle_between(decoded.rotations, np.asarray(source.rotations)[order])
    ratios["rotation"] = angle.max(initial=0) / angle_bound

    if source.sh_degree:
        src_rest = np.asarray(source.f_rest, np.float64).reshape(n, -1)[order]
        rest = np.asarray(decoded.f_rest, np.float64).reshape(n, -1)
        inside = np.abs(src_rest) <= 4
        ends = np.abs(rest) == 4
        err = np.abs(rest - src_rest)
        ratios["sh"] = max((err[inside & ~ends] / (1 / 64 + 1e-6)).max(initial=0),
                           (err[inside & ends] / (1 / 32 + 1e-6)).max(initial=0))
        assert np.array_equal(rest[~inside], 4 * np.sign(src_rest[~inside])), "SH outside [-4, 4] clamps to ±4"
    return ratios


# --- the real file --------------------------------------------------------------------------------

def test_guitar_reads_as_splat_transform_decodes_it(tmp_path):
    path = data_file("guitar/guitar.compressed.ply")
    assert arap_gs.splat_format(path) == "compressed-ply"
    scene, info = arap_gs.load_splats(path, return_info=True)
    assert info["format"] == "compressed-ply" and "355 chunks" in info["detail"]
    assert len(scene) == 90854 and scene.sh_degree == 0
    alpha = alpha_bytes_of(path)
    assert (alpha == 255).sum() == 667  # the file's fully opaque splats, finite here
    assert_same_decoding(scene, decoded_by_splat_transform(path, tmp_path), alpha)


# --- splat-transform writes, the engine reads -----------------------------------------------------

@pytest.mark.parametrize("source", SOURCES)
def test_reads_what_splat_transform_writes(source, tmp_path):
    theirs = tmp_path / "theirs.compressed.ply"
    convert(data_file(source), theirs)
    scene = arap_gs.load_splats(theirs)
    assert scene.sh_degree == arap_gs.load_ply(data_file(source)).sh_degree
    assert_same_decoding(scene, decoded_by_splat_transform(theirs, tmp_path), alpha_bytes_of(theirs))


# --- the engine writes ----------------------------------------------------------------------------

@pytest.mark.parametrize("source", SOURCES + ["lod_tiles/lod4_tile_0.ply"])
def test_writes_the_bytes_splat_transform_writes(source, tmp_path):
    """Same Morton order, chunks, bounds and packing: the bodies are identical; the headers
    differ only in the 'Generated by' comment."""
    ours, theirs = tmp_path / "ours.compressed.ply", tmp_path / "theirs.compressed.ply"
    arap_gs.save_splats(arap_gs.load_ply(data_file(source)), ours)
    convert(data_file(source), theirs)
    assert body_bytes(ours) == body_bytes(theirs)
    strip = lambda lines: [line for line in lines if not line.startswith("comment")]  # noqa: E731
    assert strip(header_lines(ours)) == strip(header_lines(theirs))


@pytest.mark.parametrize("source", SOURCES + ["lod_tiles/lod4_tile_0.ply"])
def test_written_file_is_within_the_bounds_and_splat_transform_reads_it_alike(source, tmp_path):
    original = arap_gs.load_ply(data_file(source))
    ours = tmp_path / "ours.compressed.ply"
    arap_gs.save_splats(original, ours)
    back = arap_gs.load_splats(ours)
    assert len(back) == len(original) and back.sh_degree == original.sh_degree
    ratios = quantisation_errors(back, original, ours)
    assert all(r <= 1 for r in ratios.values()), ratios
    assert_same_decoding(back, decoded_by_splat_transform(ours, tmp_path), alpha_bytes_of(ours))


def test_rewriting_a_decoded_file_stays_within_the_bounds(tmp_path):
    """The guitar decoded and written again: its splats requantise within the bounds of the
    new chunks (the order may change where decoded positions cross Morton cells)."""
    decoded = arap_gs.load_splats(data_file("guitar/guitar.compressed.ply"))
    again = tmp_path / "again.compressed.ply"
    arap_gs.save_splats(decoded, again)
    ratios = quantisation_errors(arap_gs.load_splats(again), decoded, again)
    assert all(r <= 1 for r in ratios.values()), ratios


@pytest.mark.parametrize("degree, columns", [(0, None), (1, 9), (2, 24), (3, 45)])
def test_sh_degree_sets_the_sh_element(degree, columns, tmp_path):
    out = tmp_path / "cut.compressed.ply"
    arap_gs.save_splats(arap_gs.load_ply(data_file("fruit_drops/fruit_drops_minimal.ply")), out, sh_degree=degree)
    _, _, sh = read_compressed_ply(out)
    assert (sh is None) if columns is None else (len(sh.dtype.names) == columns)
    assert arap_gs.load_splats(out).sh_degree == degree


def test_empty_scene_round_trips(tmp_path):
    empty = arap_gs.scene_from_arrays(np.zeros((0, 3)), np.zeros((0, 3)), np.zeros(0), np.zeros((0, 3)),
                                      np.zeros((0, 4)))
    out = tmp_path / "empty.compressed.ply"
    arap_gs.save_splats(empty, out)
    assert len(arap_gs.load_splats(out)) == 0


def test_zero_quaternion_is_written_as_the_identity(tmp_path):
    n = 3
    rotations = np.array([[0, 0, 0, 0], [2, 0, 0, 0], [0, 0, 0, -1]], np.float32)
    scene = arap_gs.scene_from_arrays(np.arange(9, dtype=np.float32).reshape(3, 3), np.zeros((n, 3)), np.zeros(n),
                                      np.zeros((n, 3)), rotations)
    out = tmp_path / "q.compressed.ply"
    arap_gs.save_splats(scene, out)
    back = np.asarray(arap_gs.load_splats(out).rotations)
    order = morton_order(scene.means)
    expected = np.array([[1, 0, 0, 0], [1, 0, 0, 0], [0, 0, 0, 1]], np.float32)[order]
    assert rotation_angle_between(back, expected).max() < 4e-3


def test_writer_refuses_nan_and_leaves_no_file(tmp_path):
    means = np.zeros((2, 3), np.float32)
    means[1, 0] = np.nan
    scene = arap_gs.scene_from_arrays(means, np.zeros((2, 3)), np.zeros(2), np.zeros((2, 3)),
                                      np.tile([1, 0, 0, 0], (2, 1)))
    out = tmp_path / "nan.compressed.ply"
    with pytest.raises(ValueError, match=r"nan\.compressed\.ply: cannot write Gaussian 1 .*position"):
        arap_gs.save_splats(scene, out)
    assert list(tmp_path.iterdir()) == []


# --- hostile files --------------------------------------------------------------------------------

def valid_file(tmp_path, n=300, degree=1):
    """A compressed PLY written by the engine from a real scene's first n Gaussians."""
    source = arap_gs.load_ply(data_file("fruit_drops/fruit_drops_minimal.ply"))
    m = (degree + 1) ** 2 - 1
    rest = np.asarray(source.f_rest).reshape(len(source), 3, 15)[:n, :, :m].reshape(n, 3 * m)
    scene = arap_gs.scene_from_arrays(np.asarray(source.means)[:n], np.asarray(source.f_dc)[:n],
                                      np.asarray(source.opacity)[:n], np.asarray(source.log_scales)[:n],
                                      np.asarray(source.rotations)[:n], f_rest=rest if m else None)
    path = tmp_path / "valid.compressed.ply"
    arap_gs.save_splats(scene, path)
    return path


def refused(path, pattern):
    with pytest.raises(ValueError, match=pattern) as e:
        arap_gs.load_splats(path)
    assert str(path) in str(e.value) and "\n" not in str(e.value)


def write(tmp_path, data, name="bad.compressed.ply"):
    path = tmp_path / name
    path.write_bytes(data)
    return path


@pytest.mark.parametrize("cut", [1, 16, 3000])
def test_truncated_body_is_refused(cut, tmp_path):
    data = valid_file(tmp_path).read_bytes()
    refused(write(tmp_path, data[:-cut]), "truncated")


def test_vertex_count_beyond_the_data_is_refused(tmp_path):
    body = body_bytes(valid_file(tmp_path, degree=0))  # 2 chunks, 300 splats
    refused(write(tmp_path, compressed_ply_bytes(standard_elements(2, 400), body)), "truncated")


def test_vertex_count_beyond_256_per_chunk_is_refused(tmp_path):
    body = body_bytes(valid_file(tmp_path, degree=0))
    refused(write(tmp_path, compressed_ply_bytes(standard_elements(1, 300), body)),
            "300 vertices needs 2 chunks of 256, but declares 1")
    refused(write(tmp_path, compressed_ply_bytes(standard_elements(3, 300), body)), "needs 2 chunks")


def test_a_2_to_the_40_count_is_refused_without_allocating(tmp_path):
    n = 2 ** 40
    body = body_bytes(valid_file(tmp_path, degree=0))
    refused(write(tmp_path, compressed_ply_bytes(standard_elements(n // 256, n), body)), "truncated")
    refused(write(tmp_path, compressed_ply_bytes(standard_elements(2, n), body)), "needs 4294967296 chunks")


@pytest.mark.parametrize("element, drop", [("vertex", "packed_scale"), ("chunk", "max_scale_y"),
                                           ("chunk", "min_g")])
def test_missing_property_is_refused(element, drop, tmp_path):
    elements = [(name, count, [(t, p) for t, p in props if not (name == element and p == drop)])
                for name, count, props in standard_elements(1, 10)]
    body = b"\0" * 4096
    refused(write(tmp_path, compressed_ply_bytes(elements, body)), f"'{element}' lacks the property '{drop}'")


@pytest.mark.parametrize("element, prop, bad_type", [("vertex", "packed_color", "float"),
                                                     ("chunk", "min_x", "double"),
                                                     ("sh", "f_rest_3", "float")])
def test_wrong_property_type_is_refused(element, prop, bad_type, tmp_path):
    elements = [(name, count, [(bad_type if (name == element and p == prop) else t, p) for t, p in props])
                for name, count, props in standard_elements(1, 10, sh_columns=9)]
    refused(write(tmp_path, compressed_ply_bytes(elements, b"\0" * 4096)),
            f"'{element}.{prop}' has type {bad_type}; expected")


def test_sh_element_of_the_wrong_width_or_length_is_refused(tmp_path):
    wide = standard_elements(1, 10)
    wide.append(("sh", 10, [("uchar", f"f_rest_{k}") for k in range(10)]))
    refused(write(tmp_path, compressed_ply_bytes(wide, b"\0" * 4096)), "has 10 properties; expected 9, 24 or 45")
    short = standard_elements(1, 10)
    short.append(("sh", 9, [("uchar", f"f_rest_{k}") for k in range(9)]))
    refused(write(tmp_path, compressed_ply_bytes(short, b"\0" * 4096)), "9 sh rows for 10 vertices")


def test_other_elements_and_lists_are_refused(tmp_path):
    extra = standard_elements(1, 10) + [("face", 1, [("uchar", "n")])]
    refused(write(tmp_path, compressed_ply_bytes(extra, b"\0" * 4096)), "only chunk, vertex and sh elements")
    twice = standard_elements(1, 10) + [("vertex", 10, [("uint", p) for p in ["packed_position"]])]
    refused(write(tmp_path, compressed_ply_bytes(twice, b"\0" * 4096)), "declares the element 'vertex' twice")
    listed = (b"ply\nformat binary_little_endian 1.0\nelement chunk 1\nproperty list uchar int idx\n"
              b"element vertex 1\nend_header\n" + b"\0" * 64)
    refused(write(tmp_path, listed), "list property")


@pytest.mark.parametrize("fmt", ["ascii", "binary_big_endian"])
def test_only_binary_little_endian_is_read(fmt, tmp_path):
    refused(write(tmp_path, compressed_ply_bytes(standard_elements(1, 1), b"\0" * 100, fmt=fmt)),
            f"must be binary_little_endian, but this file is {fmt}")


def test_nan_chunk_bounds_are_named_by_the_nonfinite_check(tmp_path):
    path = valid_file(tmp_path, degree=0)  # 300 splats: chunk 0 holds 256, chunk 1 holds 44
    data = bytearray(path.read_bytes())
    start = data.index(b"end_header\n") + len(b"end_header\n")
    data[start + 72 + 4: start + 72 + 8] = np.float32(np.nan).tobytes()  # chunk 1, min_y
    bad = write(tmp_path, bytes(data))
    with pytest.raises(ValueError, match="bad.compressed.ply.*(NaN|non-finite)"):
        arap_gs.load_splats(bad)
    scene, info = arap_gs.load_splats(bad, drop_nonfinite=True, return_info=True)
    assert info["dropped_nonfinite"] == 44 and len(scene) == 256
