"""Inputs the fuzzers (fuzz/, scripts/fuzz.sh) found bugs with, and headers that lie about sizes.

Every file in tests/fuzz_regressions/<harness>/ once crashed its harness (or leaked, ran
into undefined behaviour, allocated past the limit, or escaped with an exception that
is not a clean refusal). Each goes through the Python entry point that reads what its
harness reads, unpacked the way the harness unpacks it, and must now be refused with a
ValueError naming the file, or, named valid-*, read. Undefined behaviour shows only
under the sanitizers: scripts/sanitize.sh address runs this file against an ASan+UBSan
_core, and scripts/fuzz.sh replays every file through its harness. The second half is memory staying bounded: headers that
promise 2^40 items in a file of a few bytes must fail at once with a clean error, not
allocate for what they promise.
"""

import gzip
import pathlib
import re
import resource
import struct
import time

import pytest

import arap_gs
from arap_gs import deformation

REGRESSIONS = pathlib.Path(__file__).resolve().parent / "fuzz_regressions"
SEPARATOR = b"\n%%arapgs-next-file%%\n"  # fuzz/fuzz_harness.hpp kFileSeparator
SCENE_NAMES = ["input.ply", "input.splat", "input.spz", "input.sog", "input.compressed.ply"]  # fuzz_scene_file.cpp
LIE = 1 << 40


def split_files(data, max_files):
    return data.split(SEPARATOR, max_files - 1)


def write_parts(folder, names, data):
    for name, part in zip(names, split_files(data, len(names))):
        (folder / name).write_bytes(part)
    return folder


# harness -> (tmp folder, input bytes) -> (what the error must name, the calls that read it)
def _ply(tmp, data):
    path = tmp / "input.ply"
    path.write_bytes(data)
    return path, [lambda: arap_gs.load_ply(path)]


def _scene_file(tmp, data):
    path = tmp / SCENE_NAMES[data[0] % len(SCENE_NAMES)]
    path.write_bytes(data[1:])
    return path, [lambda: arap_gs.load_splats(path)]


def _recipe(tmp, data):
    path = tmp / "recipe.json"
    path.write_bytes(data)
    return path, [lambda: deformation.load_recipe(path)]


def _track(tmp, data):
    path = tmp / "track.json"
    path.write_bytes(data)
    return path, [lambda: arap_gs.load_track(path)]


def _colmap(extension):
    def unpack(tmp, data):
        folder = write_parts(tmp, [f"cameras.{extension}", f"images.{extension}", f"points3D.{extension}"], data)
        return folder, [lambda: arap_gs.read_colmap(folder, points=True), lambda: arap_gs.load_cameras(folder)]
    return unpack


def _camera_json(tmp, data):
    path = tmp / ("cameras.json" if data[0] & 1 else "transforms.json")
    path.write_bytes(data[1:])
    return path, [lambda: arap_gs.load_cameras(path)]


SOG_SCENE_FILES = ["meta.json", "means_l.webp", "means_u.webp", "scales.webp", "quats.webp", "sh0.webp",
                   "shN_centroids.webp", "shN_labels.webp"]  # fuzz_sog_files.cpp
SOG_LOD_FILES = ["lod-meta.json", "0.sog", "1.sog", "2.sog", "3/meta.json", "3/means_l.webp", "3/means_u.webp",
                 "3/scales.webp", "3/quats.webp", "3/sh0.webp"]


def _sog_files(tmp, data):
    lod = data[0] & 1
    (tmp / "3").mkdir()
    write_parts(tmp, SOG_LOD_FILES if lod else SOG_SCENE_FILES, data[1:])
    path = tmp / "lod-meta.json" if lod else tmp
    return tmp, [lambda: arap_gs.load_splats(path)]


GLTF_FILES = ["scene.gltf", "scene.bin", "sub/part.bin"]  # fuzz_gltf_files.cpp


def _gltf_files(tmp, data):
    if data[0] & 1:
        (tmp / "sub").mkdir()
        write_parts(tmp, GLTF_FILES, data[1:])
        path = tmp / "scene.gltf"
    else:
        path = tmp / "scene.glb"
        path.write_bytes(data[1:])
    return tmp, [lambda: arap_gs.load_splats(path)]


READERS = {
    "fuzz_ply_header": _ply,
    "fuzz_ply": _ply,
    "fuzz_scene_file": _scene_file,
    "fuzz_sog_files": _sog_files,
    "fuzz_gltf_files": _gltf_files,
    "fuzz_recipe": _recipe,
    "fuzz_track": _track,
    "fuzz_colmap_text": _colmap("txt"),
    "fuzz_colmap_binary": _colmap("bin"),
    "fuzz_camera_json": _camera_json,
    # fuzz_keras_model: the ESRGAN model reader is reachable from Python only through
    # arap_gs._refine (libtorch); its inputs are replayed by the harness in scripts/fuzz.sh.
}


def regression_inputs():
    found = sorted(p for p in REGRESSIONS.glob("*/*") if p.is_file() and p.parent.name in READERS)
    return [pytest.param(p, id=f"{p.parent.name}/{p.name}") for p in found]


@pytest.mark.parametrize("found", regression_inputs())
def test_fuzz_finding_is_a_clean_refusal(found, tmp_path):
    """A file named valid-* is a readable file the reader mishandled, and must now read;
    every other one must be refused naming the file."""
    named, reads = READERS[found.parent.name](tmp_path, found.read_bytes())
    for read in reads:
        if found.name.startswith("valid-"):
            read()
            continue
        with pytest.raises(ValueError, match=re.escape(str(named))):
            read()


def test_every_regression_folder_is_a_harness():
    harnesses = {p.stem for p in (REGRESSIONS.parent.parent / "fuzz").glob("fuzz_*.cpp")}
    assert harnesses, "fuzz/ has no harnesses"
    assert {p.name for p in REGRESSIONS.glob("*") if p.is_dir()} <= harnesses


# --- memory stays bounded -----------------------------------------------------------------------------------

STANDARD = ["x", "y", "z", "f_dc_0", "f_dc_1", "f_dc_2", "opacity", "scale_0", "scale_1", "scale_2",
            "rot_0", "rot_1", "rot_2", "rot_3"]


def ply_header(count, fmt="binary_little_endian", element="vertex", before=""):
    lines = ["ply", f"format {fmt} 1.0", before, f"element {element} {count}"]
    lines += [f"property float {n}" for n in STANDARD] + ["end_header"]
    return ("\n".join(line for line in lines if line) + "\n").encode()


def colmap_binary(cameras=None, images=None, points=None):
    """A binary model of one camera, one image and one point, any part replaced by the given bytes."""
    cam = struct.pack("<QiiQQ4d", 1, 1, 1, 64, 48, 50, 50, 32, 24)
    img = struct.pack("<Qi4d3di", 1, 1, 1, 0, 0, 0, 0, 0, 0, 1) + b"a.png\0" + struct.pack("<Q", 0)
    pts = struct.pack("<QQ3d3BdQ", 1, 1, 0, 0, 0, 1, 2, 3, 0.5, 0)
    return cameras or cam, images or img, points or pts


LYING = {
    "ply binary vertex count": ("scene.ply", ply_header(LIE) + bytes(56)),
    "ply ascii vertex count": ("scene.ply", ply_header(LIE, "ascii") + b"0 " * 14),
    "ply big-endian vertex count": ("scene.ply", ply_header(LIE, "binary_big_endian") + bytes(56)),
    "ply other element count": ("scene.ply", ply_header(1, before=f"element face {LIE}\nproperty uchar n")
                                + bytes(56)),
    "compressed ply chunk count": ("scene.compressed.ply",
                                   b"ply\nformat binary_little_endian 1.0\nelement chunk 1099511627776\n"
                                   b"property float min_x\nelement vertex 1099511627776\n"
                                   b"property uint packed_position\nend_header\n" + bytes(64)),
    "spz point count": ("scene.spz", gzip.compress(struct.pack("<IIIBBBB", 0x5053474E, 2, 0xFFFFFFFF, 0, 12, 0, 0)
                                                   + bytes(64))),
    "spz v4 point count": ("scene.spz", struct.pack("<IIIBBBB", 0x5053474E, 4, 0xFFFFFFFF, 3, 12, 0, 0) + bytes(64)),
}


def assert_fails_fast(read, named):
    peak_before = resource.getrusage(resource.RUSAGE_SELF).ru_maxrss  # KiB
    start = time.monotonic()
    with pytest.raises(ValueError, match=re.escape(str(named))):
        read()
    assert time.monotonic() - start < 2.0
    assert resource.getrusage(resource.RUSAGE_SELF).ru_maxrss - peak_before < 256 * 1024


@pytest.mark.parametrize("name", sorted(LYING))
def test_scene_header_lying_by_2_40_fails_fast(name, tmp_path):
    file_name, data = LYING[name]
    path = tmp_path / file_name
    path.write_bytes(data)
    assert_fails_fast(lambda: arap_gs.load_splats(path), path)
    if file_name == "scene.ply":
        assert_fails_fast(lambda: arap_gs.load_ply(path), path)


COLMAP_LIES = {
    "camera count": colmap_binary(cameras=struct.pack("<Q", LIE) + bytes(24)),
    "image count": colmap_binary(images=struct.pack("<Q", LIE) + bytes(73)),
    "point count": colmap_binary(points=struct.pack("<Q", LIE) + bytes(51)),
    "2D point count": colmap_binary(images=struct.pack("<Qi4d3di", 1, 1, 1, 0, 0, 0, 0, 0, 0, 1) + b"a.png\0"
                                    + struct.pack("<Q", LIE) + bytes(24)),
    "track length": colmap_binary(points=struct.pack("<QQ3d3BdQ", 1, 1, 0, 0, 0, 1, 2, 3, 0.5, LIE) + bytes(8)),
}


@pytest.mark.parametrize("name", sorted(COLMAP_LIES))
def test_colmap_binary_count_lying_by_2_40_fails_fast(name, tmp_path):
    for file_name, part in zip(["cameras.bin", "images.bin", "points3D.bin"], COLMAP_LIES[name]):
        (tmp_path / file_name).write_bytes(part)
    assert_fails_fast(lambda: arap_gs.read_colmap(tmp_path, points=True), tmp_path)


def test_colmap_text_with_a_2_40_pixel_camera_fails_fast(tmp_path):
    # 2^40 + 64 read as an int would be 64: a plausible size, so the reader must check before narrowing.
    (tmp_path / "cameras.txt").write_text(f"1 PINHOLE {LIE + 64} {LIE + 48} 50 50 32 24\n")
    (tmp_path / "images.txt").write_text("1 1 0 0 0 0 0 0 1 a.png\n\n")
    (tmp_path / "points3D.txt").write_text("")
    assert_fails_fast(lambda: arap_gs.load_cameras(tmp_path), tmp_path)


def test_empty_scene_reads_and_writes(tmp_path):
    """fuzz_ply/valid-empty-scene.ply: a PLY of 0 Gaussians offset null arrays in the reader and the writer."""
    scene = arap_gs.load_ply(REGRESSIONS / "fuzz_ply" / "valid-empty-scene.ply")
    assert scene.count == 0
    arap_gs.save_ply(scene, tmp_path / "copy.ply")
    assert arap_gs.load_ply(tmp_path / "copy.ply").count == 0
