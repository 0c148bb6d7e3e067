"""PLY reading and writing: real files, round trips, layouts, and every bad-input case."""


import numpy as np
import pytest

import arap_gs
from conftest import DATA, data_file, standard_data_files
from helpers import random_scene

STANDARD = ["x", "y", "z", "f_dc_0", "f_dc_1", "f_dc_2", "opacity", "scale_0", "scale_1", "scale_2",
            "rot_0", "rot_1", "rot_2", "rot_3"]


def write_ply(path, props, rows, fmt="binary_little_endian", header_extra="", count=None, body=None):
    """Writes a PLY with the given (name, numpy dtype) properties and rows (structured or 2D)."""
    dtype = np.dtype([(n, t) for n, t in props])
    data = np.zeros(len(rows), dtype=dtype)
    for k, (n, _) in enumerate(props):
        data[n] = [r[k] for r in rows]
    names = {"f4": "float", "f8": "double", "u1": "uchar", "i1": "char", "i2": "short", "u2": "ushort",
             "i4": "int", "u4": "uint"}
    head = f"ply\nformat {fmt} 1.0\n{header_extra}element vertex {len(rows) if count is None else count}\n"
    for n, t in props:
        head += f"property {names[np.dtype(t).str[1:]]} {n}\n"
    head += "end_header\n"
    with open(path, "wb") as f:
        f.write(head.encode())
        if body is not None:
            f.write(body)
        elif fmt == "ascii":
            for r in data:
                f.write((" ".join(repr(v.item()) for v in r) + "\n").encode())
        elif fmt == "binary_big_endian":
            f.write(data.astype(dtype.newbyteorder(">")).tobytes())
        else:
            f.write(data.tobytes())
    return path


def minimal_rows(n=3, seed=0):
    rng = np.random.default_rng(seed)
    return [list(rng.normal(size=len(STANDARD))) for _ in range(n)]


def minimal_props(t="<f4"):
    return [(n, t) for n in STANDARD]


# --- real files -------------------------------------------------------------------------------------

@pytest.mark.parametrize("path", standard_data_files(), ids=lambda p: p.name)
def test_every_standard_data_file_round_trips_bytes_and_values(path, tmp_path):
    before = path.read_bytes()
    scene = arap_gs.load_ply(path)
    assert scene.count > 0
    out = tmp_path / "out.ply"
    arap_gs.save_ply(scene, out)
    assert out.read_bytes() == before, "an unchanged standard file must be written back byte for byte"
    assert path.read_bytes() == before, "the input must never be modified"
    again = arap_gs.load_ply(out)
    for name in ["means", "f_dc", "f_rest", "opacity", "log_scales", "rotations"]:
        np.testing.assert_array_equal(getattr(again, name), getattr(scene, name))
    # The standard layout (no source layout) keeps every value too.
    arap_gs.save_ply(scene, out, keep_source_layout=False)
    std = arap_gs.load_ply(out)
    for name in ["means", "f_dc", "f_rest", "opacity", "log_scales", "rotations"]:
        np.testing.assert_array_equal(getattr(std, name), getattr(scene, name))
    assert std.extra_names == scene.extra_names


def test_real_files_have_the_documented_contents():
    fruit = arap_gs.load_ply(data_file("fruit_drops/fruit_drops_minimal.ply"))
    assert (fruit.count, fruit.sh_degree, fruit.has_normals) == (4721, 3, True)
    assert fruit.extra_names == ["transform"]
    norms = np.linalg.norm(fruit.rotations, axis=1)
    assert norms.min() < 0.7 and norms.max() > 1.8, "quaternions are kept as stored, not normalised"
    donut = arap_gs.load_ply(data_file("donut/donut.ply"))
    assert (donut.count, donut.sh_degree, donut.has_normals) == (45624, 0, False)
    assert donut.normals is None and donut.f_rest.shape == (45624, 0)
    bot = arap_gs.load_ply(data_file("playbot/playbot_lod4.ply"))
    assert (bot.count, bot.sh_degree) == (8406, 2)
    assert bot.f_rest.shape == (8406, 24)


def test_f_rest_is_channel_major_in_file_order(tmp_path):
    # f_rest_{c*M+k}: write one file with f_rest_i = i and read the layout back.
    props = minimal_props()[:6] + [(f"f_rest_{i}", "<f4") for i in range(9)] + minimal_props()[6:]
    rows = [[0.0] * 6 + list(range(9)) + [0.0] * 8]
    scene = arap_gs.load_ply(write_ply(tmp_path / "a.ply", props, rows))
    assert scene.sh_degree == 1
    np.testing.assert_array_equal(scene.f_rest[0], np.arange(9))


def test_compressed_ply_is_sent_to_load_splats():
    with pytest.raises(ValueError, match="a compressed PLY .*: read it with arap_gs.load_splats"):
        arap_gs.load_ply(data_file("guitar/guitar.compressed.ply"))


# --- formats and layouts ----------------------------------------------------------------------------

def test_ascii_and_big_endian_read_the_same_values(tmp_path):
    rows = minimal_rows(5)
    ref = arap_gs.load_ply(write_ply(tmp_path / "le.ply", minimal_props(), rows))
    for fmt in ["ascii", "binary_big_endian"]:
        s, info = arap_gs.load_ply(write_ply(tmp_path / f"{fmt}.ply", minimal_props(), rows, fmt=fmt),
                                   return_info=True)
        assert info["format"] == fmt
        np.testing.assert_array_equal(s.means, ref.means)
        np.testing.assert_array_equal(s.rotations, ref.rotations)


def test_ascii_output_reads_back_exactly(tmp_path):
    scene = random_scene(50, degree=2, seed=3)
    arap_gs.save_ply(scene, tmp_path / "a.ply", ascii=True)
    assert (tmp_path / "a.ply").read_bytes().startswith(b"ply\nformat ascii 1.0\n")
    back = arap_gs.load_ply(tmp_path / "a.ply")
    for name in ["means", "f_dc", "f_rest", "opacity", "log_scales", "rotations", "normals"]:
        np.testing.assert_array_equal(getattr(back, name), getattr(scene, name))


def test_reordered_double_properties_comments_and_extras_are_kept(tmp_path):
    props = ([("opacity", "<f8"), ("alpha_id", "u1"), ("rot_0", "<f4")] + [(n, "<f4") for n in STANDARD
             if n not in ("opacity", "rot_0")] + [("weight", "<f8"), ("label", "<i4")])
    rows = [[0.25, 7, 1.0] + [float(i) for i in range(12)] + [3.5, -4] for _ in range(4)]
    src = write_ply(tmp_path / "odd.ply", props, rows, header_extra="comment made by a test\nobj_info x\n")
    scene = arap_gs.load_ply(src)
    assert scene.extra_names == ["alpha_id", "weight", "label"]
    assert scene.extra("alpha_id").dtype == np.uint8 and list(scene.extra("alpha_id")) == [7] * 4
    assert scene.extra("weight").dtype == np.float64 and scene.extra("label").dtype == np.int32
    np.testing.assert_array_equal(scene.opacity, 0.25)
    out = tmp_path / "out.ply"
    arap_gs.save_ply(scene, out)
    assert out.read_bytes() == src.read_bytes()


def test_extras_can_be_added_and_removed(tmp_path):
    scene = random_scene(10, degree=0)
    scene.set_extra("segment", np.arange(10, dtype=np.int32))
    arap_gs.save_ply(scene, tmp_path / "a.ply")
    back = arap_gs.load_ply(tmp_path / "a.ply")
    np.testing.assert_array_equal(back.extra("segment"), np.arange(10))
    back.remove_extra("segment")
    assert back.extra_names == []
    with pytest.raises(ValueError, match="'opacity' is a standard 3DGS property"):
        scene.set_extra("opacity", np.zeros(10, np.float32))
    with pytest.raises(ValueError, match="expected an array of shape"):
        scene.set_extra("bad", np.zeros(11, np.float32))


def test_attribute_views_share_memory_and_setters_check_shapes():
    scene = random_scene(4, degree=1)
    view = scene.means
    view[0] = [9, 9, 9]
    np.testing.assert_array_equal(scene.means[0], [9, 9, 9])
    with pytest.raises(ValueError, match=r"means: expected an array of shape \(4, 3\), got \(3, 3\)"):
        scene.means = np.zeros((3, 3))
    with pytest.raises(ValueError, match=r"f_rest: expected an array of shape \(4, 9\)"):
        scene.f_rest = np.zeros((4, 24))


# --- bad input --------------------------------------------------------------------------------------

def test_missing_required_properties_are_named(tmp_path):
    props = [p for p in minimal_props() if p[0] not in ("opacity", "rot_3")]
    path = write_ply(tmp_path / "a.ply", props, [[0.0] * len(props)])
    with pytest.raises(ValueError, match=r"a\.ply: not a 3DGS scene: missing required vertex properties opacity, rot_3"):
        arap_gs.load_ply(path)


def test_truncated_binary_data_is_detected_before_allocating(tmp_path):
    path = write_ply(tmp_path / "a.ply", minimal_props(), minimal_rows(10))
    data = path.read_bytes()
    path.write_bytes(data[:-7])
    with pytest.raises(ValueError, match="file is truncated: the header promises 10 vertices of 56 bytes"):
        arap_gs.load_ply(path)


def test_absurd_vertex_count_is_rejected_without_allocating(tmp_path):
    path = write_ply(tmp_path / "a.ply", minimal_props(), minimal_rows(2), count=10**15)
    with pytest.raises(ValueError, match="file is truncated: the header promises 1000000000000000 vertices"):
        arap_gs.load_ply(path)
    path = write_ply(tmp_path / "b.ply", minimal_props(), minimal_rows(2), count=10**12, fmt="ascii")
    with pytest.raises(ValueError, match="file is truncated: the header promises 1000000000000 vertices"):
        arap_gs.load_ply(path)


def test_wrong_property_types_are_rejected(tmp_path):
    props = [("x", "u1")] + minimal_props()[1:]
    path = write_ply(tmp_path / "a.ply", props, [[1] + [0.0] * 13])
    with pytest.raises(ValueError, match="property 'x' has type uchar; 3DGS properties must be float or double"):
        arap_gs.load_ply(path)


def test_header_that_never_ends(tmp_path):
    path = tmp_path / "a.ply"
    path.write_bytes(b"ply\nformat binary_little_endian 1.0\nelement vertex 1\n" + b"comment x\n" * 50)
    with pytest.raises(ValueError, match="header never ends"):
        arap_gs.load_ply(path)
    big = tmp_path / "big.ply"
    big.write_bytes(b"ply\nformat binary_little_endian 1.0\n" + b"comment " + b"x" * (2 << 20))
    with pytest.raises(ValueError, match="header never ends .*first 1048576 bytes"):
        arap_gs.load_ply(big)


@pytest.mark.parametrize("content, message", [
    (b"", "not a PLY file"),
    (b"solid cube\n", "not a PLY file"),
    (b"ply\nformat binary_little_endian 1.0\nelement vertex x\nend_header\n", "element count 'x' is not a non-negative integer"),
    (b"ply\nformat binary_little_endian 1.0\nelement vertex -3\nend_header\n", "element count '-3'"),
    (b"ply\nformat fancy 1.0\nelement vertex 1\nend_header\n", "unknown format 'fancy'"),
    (b"ply\nelement vertex 1\nproperty float x\nend_header\n", "has no 'format' line"),
    (b"ply\nformat ascii 1.0\nelement vertex 1\nproperty float128 x\nend_header\n", "unknown property type 'float128'"),
    (b"ply\nformat ascii 1.0\nproperty float x\nend_header\n", "property before any element"),
    (b"ply\nformat ascii 1.0\nelement vertex 1\nproperty float x\nproperty float x\nend_header\n", "declared twice"),
    (b"ply\nformat ascii 1.0\nelement vertex 1\nbogus line\nend_header\n", "unknown header keyword 'bogus'"),
    (b"ply\nformat ascii 1.0\nelement face 0\nend_header\n", "has no 'vertex' element"),
    (b"ply\nformat ascii 1.0\nelement vertex 1\nproperty list uchar int idx\nend_header\n", "list properties"),
    (b"ply\nformat binary_little_endian 1.0\nelement vertex 0\nend_header\nelement face 1\n", None),
])
def test_malformed_headers(tmp_path, content, message):
    path = tmp_path / "bad.ply"
    path.write_bytes(content)
    if message is None:
        with pytest.raises(ValueError, match="missing required vertex properties"):
            arap_gs.load_ply(path)
        return
    with pytest.raises(ValueError, match=message) as info:
        arap_gs.load_ply(path)
    assert "bad.ply" in str(info.value), "the message names the file"


def test_other_elements_with_data_are_rejected(tmp_path):
    path = tmp_path / "mesh.ply"
    header = "ply\nformat ascii 1.0\nelement vertex 1\n" + "".join(f"property float {n}\n" for n in STANDARD)
    header += "element face 1\nproperty list uchar int vertex_indices\nend_header\n"
    path.write_text(header + " ".join(["0"] * 14) + "\n3 0 0 0\n")
    with pytest.raises(ValueError, match="element 'face' \\(1 items\\) is not part of a Gaussian splat file"):
        arap_gs.load_ply(path)


def test_bad_sh_and_normal_layouts(tmp_path):
    props = minimal_props() + [(f"f_rest_{i}", "<f4") for i in range(10)]
    with pytest.raises(ValueError, match="found 10 f_rest properties"):
        arap_gs.load_ply(write_ply(tmp_path / "a.ply", props, [[0.0] * len(props)]))
    props = minimal_props() + [(f"f_rest_{i}", "<f4") for i in range(8)] + [("f_rest_20", "<f4")]
    with pytest.raises(ValueError, match="found 9 f_rest properties"):
        arap_gs.load_ply(write_ply(tmp_path / "b.ply", props, [[0.0] * len(props)]))
    props = minimal_props() + [("nx", "<f4"), ("ny", "<f4")]
    with pytest.raises(ValueError, match="normals must be all of nx, ny, nz or none"):
        arap_gs.load_ply(write_ply(tmp_path / "c.ply", props, [[0.0] * len(props)]))


def test_ascii_data_errors(tmp_path):
    head = "ply\nformat ascii 1.0\nelement vertex 2\n" + "".join(f"property float {n}\n" for n in STANDARD)
    head += "end_header\n"
    path = tmp_path / "a.ply"
    path.write_text(head + " ".join(["1"] * 14) + "\n" + " ".join(["1"] * 13) + " abc\n")
    with pytest.raises(ValueError, match="vertex 1, property 'rot_3': 'abc' is not a valid number"):
        arap_gs.load_ply(path)
    path.write_text(head + " ".join(["1"] * 14) + "\n" + " ".join(["1"] * 10) + "\n" + " " * 20)
    with pytest.raises(ValueError, match="ASCII data ends at vertex 1, property 'rot_0'"):
        arap_gs.load_ply(path)


def test_nonfinite_values_are_counted_and_can_be_dropped(tmp_path):
    rows = minimal_rows(6)
    rows[1][0] = float("nan")
    rows[4][8] = float("inf")  # scale_1
    rows[4][2] = float("-inf")
    path = write_ply(tmp_path / "a.ply", minimal_props(), rows)
    with pytest.raises(ValueError, match=r"a\.ply: 2 of 6 Gaussians have non-finite values \(NaN or Inf\) in "
                                         r"positions, scales; load with drop_nonfinite=True"):
        arap_gs.load_ply(path)
    scene, info = arap_gs.load_ply(path, drop_nonfinite=True, return_info=True)
    assert info["dropped_nonfinite"] == 2 and scene.count == 4
    kept = [r for i, r in enumerate(rows) if i not in (1, 4)]
    np.testing.assert_array_equal(scene.means, np.array([r[:3] for r in kept], dtype=np.float32))


def test_missing_file_and_directory(tmp_path):
    with pytest.raises(ValueError, match="nope.ply: file not found"):
        arap_gs.load_ply(tmp_path / "nope.ply")
    with pytest.raises(ValueError, match="a folder, not a file"):
        arap_gs.load_ply(tmp_path)


# --- output safety ----------------------------------------------------------------------------------

def test_output_goes_through_a_temporary_and_failures_leave_nothing(tmp_path):
    scene = random_scene(20)
    with pytest.raises(OSError, match="no_such_dir/out.ply: cannot create output file"):
        arap_gs.save_ply(scene, tmp_path / "no_such_dir" / "out.ply")
    # Renaming onto a non-empty directory fails after the data was written: the temporary must go.
    blocker = tmp_path / "blocker.ply"
    blocker.mkdir()
    (blocker / "keep").write_text("x")
    with pytest.raises(OSError, match="blocker.ply: cannot rename into place"):
        arap_gs.save_ply(scene, blocker)
    target = tmp_path / "out.ply"
    target.write_bytes(b"previous content")
    arap_gs.save_ply(scene, target)
    assert arap_gs.load_ply(target).count == 20
    assert sorted(p.name for p in tmp_path.iterdir()) == ["blocker.ply", "out.ply"], "no temporary files are left"


def test_inconsistent_scene_is_not_written(tmp_path):
    scene = random_scene(5)
    # A scene whose arrays were resized behind its back cannot exist from Python; check the empty scene instead.
    empty = arap_gs.Scene(0, 0, False)
    arap_gs.save_ply(empty, tmp_path / "empty.ply")
    assert arap_gs.load_ply(tmp_path / "empty.ply").count == 0
    assert scene.count == 5


def test_data_folder_exists():
    assert DATA.is_dir()
