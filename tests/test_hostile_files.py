"""Hostile files, built by the tests from their structure: what a mutation run and hand-made
cases found in the splat readers and the JSON readers (docs/robustness.md).

- JSON nested tens of thousands of levels deep, in every JSON the engine reads, and values
  that would make a message echo megabytes;
- decompression bombs of a few kilobytes (constant lossless WebP images, zstd and gzip
  streams of one repeated byte, a level-of-detail set naming one file thousands of times)
  against the memory rule (io/decode_budget.hpp), its ``max_gaussians`` override, and an
  allocation failure reported as that rule's line;
- bytes that are not UTF-8 in a file's structure and in its name;
- FIFOs (no writer) where a file is expected;
- valid files that looked like another format: a ``.splat`` whose first bytes spell a magic,
  compressed PLY headers with long comments or other legal spacing; an empty ``.splat``.
"""

import gzip
import json
import os
import re
import resource
import struct
import subprocess
import sys
import time
import zipfile

import numpy as np
import pytest

import arap_gs
from arap_gs import deformation, samples
from conftest import ROOT
from splat_files import constant_sog_images, constant_webp, sog_meta

DEEP = 65_000


def deep_json(depth, opener="[", closer="]"):
    return opener * depth + closer * depth


def message_of(call):
    with pytest.raises(ValueError) as info:
        call()
    return str(info.value)


def assert_bounded_refusal(call, named, *, contains=None, max_chars=1200):
    """A clean ValueError naming ``named``, one line, short, printable; fast and without a large allocation."""
    peak_before = resource.getrusage(resource.RUSAGE_SELF).ru_maxrss  # KiB
    start = time.monotonic()
    text = message_of(call)
    elapsed = time.monotonic() - start
    grown = resource.getrusage(resource.RUSAGE_SELF).ru_maxrss - peak_before
    assert str(named) in text, text
    assert "\n" not in text and len(text) <= max_chars, (len(text), text[:300])
    if contains:
        assert re.search(contains, text), text
    assert elapsed < 10.0, elapsed  # generous for a loaded machine: the point is no decode of gigabytes
    assert grown < 256 * 1024, f"{grown / 1024:.0f} MB allocated for a refusal"
    return text


# ---------------------------------------------------------------------------- JSON nesting

def write_sog_folder(folder, meta_text, images):
    folder.mkdir()
    (folder / "meta.json").write_text(meta_text)
    for name, data in images.items():
        (folder / name).write_bytes(data)
    return folder


def write_sog_zip(path, meta_text, images):
    with zipfile.ZipFile(path, "w", zipfile.ZIP_STORED) as z:
        z.writestr("meta.json", meta_text)
        for name, data in images.items():
            z.writestr(name, data)
    return path


def meta_with_version(version_json):
    text = json.dumps(sog_meta(16))
    return text.replace('"version": 2', '"version": ' + version_json, 1)


@pytest.mark.parametrize("opener,closer", [("[", "]"), ('{"a":', "}")])
@pytest.mark.parametrize("form", ["zip", "folder"])
def test_sog_meta_nested_65000_deep_is_refused(tmp_path, form, opener, closer):
    meta = meta_with_version(deep_json(DEEP, opener, closer))
    images = constant_sog_images(4, 4)
    path = write_sog_zip(tmp_path / "deep.sog", meta, images) if form == "zip" else \
        write_sog_folder(tmp_path / "deep", meta, images)
    assert_bounded_refusal(lambda: arap_gs.load_splats(path), path, contains="nested more than 256 levels")


def test_sog_version_values_are_quoted_short(tmp_path):
    # Within the nesting limit a value can still be long: the message quotes an excerpt.
    for i, version in enumerate([deep_json(250), json.dumps("x" * 130_000), "[" + ",".join(["1"] * 50_000) + "]"]):
        path = write_sog_zip(tmp_path / f"v{i}.sog", meta_with_version(version), constant_sog_images(4, 4))
        assert_bounded_refusal(lambda: arap_gs.load_splats(path), path, contains="SOG version .* is not supported",
                               max_chars=600)


def test_lod_meta_nested_65000_deep_is_refused(tmp_path):
    (tmp_path / "lod-meta.json").write_text('{"version": 1, "lodLevels": 1, "filenames": ["a.sog"], "tree": '
                                             + deep_json(DEEP, '{"children": [', "]}") + "}")
    assert_bounded_refusal(lambda: arap_gs.load_splats(tmp_path / "lod-meta.json"), tmp_path / "lod-meta.json",
                           contains="nested more than 256")


def test_recipe_nested_65000_deep_is_refused(tmp_path):
    path = tmp_path / "edit.json"
    path.write_text('{"handles": ' + deep_json(DEEP) + "}")
    assert_bounded_refusal(lambda: deformation.load_recipe(path), path, contains="nested more than 256")
    # a long value is quoted as an excerpt
    path.write_text('{"nodes": "' + "9" * 200_000 + '"}')
    assert_bounded_refusal(lambda: deformation.load_recipe(path), path,
                           contains=r"must be an integer, got \"9{79}\.\.\. \(200002 bytes\)")


@pytest.mark.parametrize("name", ["transforms.json", "cameras.json"])
def test_camera_json_nested_65000_deep_is_refused(tmp_path, name):
    path = tmp_path / name
    key = "frames" if name == "transforms.json" else "cameras"
    path.write_text('{"' + key + '": ' + deep_json(DEEP) + "}" if name == "transforms.json" else deep_json(DEEP))
    assert_bounded_refusal(lambda: arap_gs.load_cameras(path), path, contains="nested more than 256")


def test_esrgan_model_json_nested_65000_deep_is_refused(tmp_path):
    path = tmp_path / "model.json"
    path.write_text('{"format": "layers-model", "modelTopology": ' + deep_json(DEEP) + "}")
    assert_bounded_refusal(lambda: arap_gs.load_prior(f"esrgan:{path}"), path, contains="nested more than 256")


def test_json_within_the_limit_still_reads(tmp_path):
    # 256 levels are allowed: an unknown key holding a 250-deep value is refused for its key, not its depth.
    path = tmp_path / "edit.json"
    path.write_text('{"extra": ' + deep_json(250) + "}")
    text = message_of(lambda: deformation.load_recipe(path))
    assert "unknown key 'extra'" in text and "nested" not in text


# ---------------------------------------------------------------------------- the memory rule

def test_sog_constant_webp_bomb_is_refused_by_the_rule(tmp_path):
    # 8.5 KB declaring 30,030,400 Gaussians: 5480 x 5480 constant images of ~32 bytes each.
    meta = json.dumps(sog_meta(30_030_400))
    images = {name: constant_webp(5480, 5480, (1, 2, 3, 252)) for name in constant_sog_images(4, 4)}
    for path in (write_sog_zip(tmp_path / "bomb.sog", meta, images), write_sog_folder(tmp_path / "bomb", meta, images)):
        text = assert_bounded_refusal(lambda: arap_gs.load_splats(path), path, contains="30030400 Gaussians")
        assert "64x" in text and "max_gaussians=30030400" in text and "--max-gaussians" in text


def test_sog_largest_webp_and_header_only_images_are_refused(tmp_path):
    side = 16383
    meta = json.dumps(sog_meta(side * side))
    images = {name: constant_webp(side, side, (1, 2, 3, 252)) for name in constant_sog_images(4, 4)}
    path = write_sog_zip(tmp_path / "largest.sog", meta, images)
    assert_bounded_refusal(lambda: arap_gs.load_splats(path), path, contains="max_gaussians")
    # images whose data stops after the 30-byte header: refused before any buffer is allocated
    cut = {name: data[:30] for name, data in images.items()}
    path = write_sog_zip(tmp_path / "cut.sog", json.dumps(sog_meta(1_000_000)), cut)
    assert_bounded_refusal(lambda: arap_gs.load_splats(path), path, contains="max_gaussians")


def spz_v4(count, degree, fill=0):
    """An SPZ v4 file of ``count`` Gaussians whose every stream is zstd of one repeated byte."""
    import zstandard

    sizes = [9, 1, 3, 3, 4, 3 * ((degree + 1) ** 2 - 1)]
    streams = [zstandard.ZstdCompressor(level=19).compress(bytes([fill]) * (count * s)) for s in sizes if s * count]
    header = struct.pack("<IIIBBBBI", 0x5053474E, 4, count, degree, 12, 0, len(streams), 32) + bytes(12)
    toc = b"".join(struct.pack("<QQ", len(c), count * s) for c, s in zip(streams, [s for s in sizes if s * count]))
    return header + toc + b"".join(streams)


def test_spz_v4_zstd_bomb_is_refused_by_the_rule(tmp_path):
    path = tmp_path / "bomb.spz"
    path.write_bytes(spz_v4(2_000_000, 3))
    assert path.stat().st_size < 100_000
    assert_bounded_refusal(lambda: arap_gs.load_splats(path), path, contains="2000000 Gaussians .*SH degree 3")


def test_spz_gzip_bomb_is_refused_by_the_rule(tmp_path):
    count = 1_000_000
    body = struct.pack("<IIIBBBB", 0x5053474E, 2, count, 3, 12, 0, 0) + bytes(count * (9 + 1 + 3 + 3 + 3 + 45))
    path = tmp_path / "bomb.spz"
    path.write_bytes(gzip.compress(body, compresslevel=9))
    assert_bounded_refusal(lambda: arap_gs.load_splats(path), path, contains="1000000 Gaussians")


def test_max_gaussians_overrides_the_rule(tmp_path):
    path = tmp_path / "flat.spz"
    path.write_bytes(spz_v4(200_000, 0, fill=128))  # 11 MB decoded from about 1 KB: refused by the rule
    assert_bounded_refusal(lambda: arap_gs.load_splats(path), path, contains="max_gaussians=200000")
    scene = arap_gs.load_splats(path, max_gaussians=200_000)
    assert scene.count == 200_000 and np.all(scene.means == scene.means[0])
    text = message_of(lambda: arap_gs.load_splats(path, max_gaussians=199_999))
    assert str(path) in text and "200000 Gaussians" in text and "more than max_gaussians=199999" in text
    with pytest.raises(ValueError, match="max_gaussians: expected"):
        arap_gs.load_splats(path, max_gaussians=-5)


def test_max_gaussians_limits_every_format(tmp_path):
    scene = samples.head_on_neck(300, sh_degree=1)
    for name in ["s.ply", "s.compressed.ply", "s.splat", "s.spz", "s.sog", "s.glb", "s.gltf"]:
        arap_gs.save_splats(scene, tmp_path / name)
        assert arap_gs.load_splats(tmp_path / name, max_gaussians=300).count == 300
        text = message_of(lambda: arap_gs.load_splats(tmp_path / name, max_gaussians=299))
        assert str(tmp_path / name) in text and "more than max_gaussians=299" in text
    text = message_of(lambda: arap_gs.load_ply(tmp_path / "s.ply", max_gaussians=10))
    assert "more than max_gaussians=10" in text


def small_sog(tmp_path, name="part.sog"):
    path = tmp_path / name
    arap_gs.save_splats(samples.head_on_neck(200, sh_degree=0), path)
    return path


def test_lod_set_naming_one_file_many_times_is_refused(tmp_path):
    small_sog(tmp_path)
    for names in (["part.sog"] * 4000, ["part.sog", "./part.sog"], ["part.sog", ".//part.sog"]):
        leaves = [{"lods": {"0": {"file": i}}} for i in range(len(names))]
        (tmp_path / "lod-meta.json").write_text(json.dumps(
            {"version": 1, "lodLevels": 1, "filenames": names, "tree": {"children": leaves}}))
        assert_bounded_refusal(lambda: arap_gs.load_splats(tmp_path / "lod-meta.json"), tmp_path / "lod-meta.json",
                               contains="names the same scene file twice")


ALLOCATION_FAILURE = r"""
import resource, sys
sys.path.insert(0, sys.argv[2])
import arap_gs
try:
    arap_gs.load_splats(sys.argv[1], max_gaussians=1)  # loads the engine; refused at once
except ValueError:
    pass
with open("/proc/self/status") as f:
    size = next(int(line.split()[1]) for line in f if line.startswith("VmSize:")) * 1024
resource.setrlimit(resource.RLIMIT_AS, (size + (192 << 20), resource.RLIM_INFINITY))
try:
    arap_gs.load_splats(sys.argv[1], max_gaussians=2_000_000)
except ValueError as exc:
    print("ValueError:", exc)
except MemoryError as exc:
    print("MemoryError:", exc)
"""


def test_allocation_failure_is_the_rules_line(tmp_path):
    # 2M Gaussians at SH degree 3 decode to 472 MB; with 192 MB of address space left the
    # allocation fails, and the failure must name the file and the count, not say std::bad_alloc.
    path = tmp_path / "big.spz"
    path.write_bytes(spz_v4(2_000_000, 3))
    proc = subprocess.run([sys.executable, "-c", ALLOCATION_FAILURE, str(path), str(ROOT / "addon")],
                          capture_output=True, text=True, timeout=300, env=dict(os.environ, OMP_NUM_THREADS="1"))
    assert proc.returncode == 0, proc.stderr[-3000:]
    line = proc.stdout.strip()
    assert line.startswith("ValueError:"), line
    assert str(path) in line and "not enough memory to decode its 2000000 Gaussians" in line, line


def test_cli_reports_a_bomb_in_one_line(tmp_path):
    path = tmp_path / "bomb.spz"
    path.write_bytes(spz_v4(2_000_000, 3))
    proc = subprocess.run([sys.executable, "-m", "arap_gs", "info", str(path)], capture_output=True, text=True,
                          timeout=120, env=dict(os.environ, PYTHONPATH=str(ROOT / "addon")))
    assert proc.returncode == 2, proc.stderr
    assert proc.stderr.count("\n") == 1 and "Traceback" not in proc.stderr
    assert str(path) in proc.stderr and "--max-gaussians 2000000" in proc.stderr
    small = tmp_path / "flat.spz"
    small.write_bytes(spz_v4(20_000, 0, fill=128))
    proc = subprocess.run([sys.executable, "-m", "arap_gs", "info", str(small), "--max-gaussians", "20000"],
                          capture_output=True, text=True, timeout=120, env=dict(os.environ, PYTHONPATH=str(ROOT / "addon")))
    assert proc.returncode == 0, proc.stderr
    assert json.loads(proc.stdout)["count"] == 20_000


# ---------------------------------------------------------------------------- bytes that are not UTF-8

def ply_bytes(header_lines, body=b""):
    return b"ply\nformat binary_little_endian 1.0\n" + b"".join(line + b"\n" for line in header_lines) + \
        b"end_header\n" + body


BAD = b"\xff\xfe\x80name"
NOT_UTF8_STRUCTURES = {
    "property name": ("s.ply", ply_bytes([b"element vertex 1", b"property float " + BAD, b"property float " + BAD])),
    "property type": ("s.ply", ply_bytes([b"element vertex 1", b"property fl\xffoat x"])),
    "element": ("s.ply", ply_bytes([b"element vertex 1", b"property float x", b"element " + BAD + b" 2",
                                    b"property float y"])),
    "format line": ("s.ply", b"ply\nformat binary_\xff_endian 1.0\nend_header\n"),
    "header keyword": ("s.ply", ply_bytes([b"\xffelement vertex 1"])),
    "compressed element": ("s.ply", ply_bytes([b"element chunk 1", b"property float min_x",
                                                b"element " + BAD + b" 1", b"property float x"])),
}


@pytest.mark.parametrize("case", sorted(NOT_UTF8_STRUCTURES))
def test_messages_quoting_bytes_that_are_not_utf8_are_not_empty(tmp_path, case):
    name, data = NOT_UTF8_STRUCTURES[case]
    path = tmp_path / name
    path.write_bytes(data)
    text = assert_bounded_refusal(lambda: arap_gs.load_splats(path), path)
    assert "\\xff" in text, text


def test_zip_entry_and_meta_json_that_are_not_utf8(tmp_path):
    path = tmp_path / "names.sog"
    with zipfile.ZipFile(path, "w") as z:
        z.writestr("../AAAA-escape", b"x")
    # zipfile writes names as ASCII or UTF-8: put bytes that are not UTF-8 in both copies of the name
    path.write_bytes(path.read_bytes().replace(b"AAAA", b"\xff\xfe\x80\x81"))
    text = assert_bounded_refusal(lambda: arap_gs.load_splats(path), path, contains="zip entry")
    assert "climbs out" in text
    folder = tmp_path / "sog"
    folder.mkdir()
    (folder / "meta.json").write_bytes(b'{"version": 2, "\xff\xfe": 1}')
    text = assert_bounded_refusal(lambda: arap_gs.load_splats(folder), folder / "meta.json", contains="not valid JSON")
    assert "\\xff" in text
    (tmp_path / "lod-meta.json").write_bytes(b'{"version": 1, "lodLevels": 1, "filenames": ["\xff"], "tree": {}}')
    assert_bounded_refusal(lambda: arap_gs.load_splats(tmp_path / "lod-meta.json"), tmp_path / "lod-meta.json",
                           contains="not valid JSON")


def test_cli_prints_the_message_of_a_not_utf8_file(tmp_path):
    path = tmp_path / "s.ply"
    path.write_bytes(NOT_UTF8_STRUCTURES["property name"][1])
    proc = subprocess.run([sys.executable, "-m", "arap_gs", "info", str(path)], capture_output=True, text=True,
                          timeout=120, env=dict(os.environ, PYTHONPATH=str(ROOT / "addon")))
    assert proc.returncode == 2
    assert re.fullmatch(r"arap_gs info: error: \S.*\\xff.*\n", proc.stderr), proc.stderr


# ---------------------------------------------------------------------------- file names that are not UTF-8

def test_file_names_that_are_not_utf8(tmp_path):
    scene = samples.head_on_neck(50, sh_degree=0)
    folder = os.fsencode(tmp_path)
    raw = folder + b"/sc\xe9ne_\xff.ply"  # Latin-1 bytes: not UTF-8
    arap_gs.save_splats(scene, raw)
    (listed,) = [n for n in os.listdir(tmp_path)]  # str with surrogates, as os.listdir gives it
    assert os.fsencode(listed) == b"sc\xe9ne_\xff.ply"
    for name in (raw, os.path.join(str(tmp_path), listed)):
        assert arap_gs.load_splats(name).count == 50
        assert arap_gs.splat_format(name) == "ply"
        assert arap_gs.load_ply(name).count == 50
    broken = folder + b"/br\xffken.spz"
    with open(broken, "wb") as f:
        f.write(b"NGSP" + bytes(8))
    text = message_of(lambda: arap_gs.load_splats(broken))
    assert "br\\xffken.spz" in text and "\n" not in text
    text = message_of(lambda: arap_gs.load_splats(folder + b"/missing_\xff.ply"))
    assert "missing_\\xff.ply" in text and "not found" in text
    recipe = folder + b"/edit_\xff.json"
    with open(recipe, "w") as f:
        json.dump({"nodes": -1}, f)
    text = message_of(lambda: deformation.load_recipe(recipe))
    assert "edit_\\xff.json" in text and "nodes" in text
    with pytest.raises(ValueError, match="path: expected a file name"):
        arap_gs.load_splats(42)


# ---------------------------------------------------------------------------- FIFOs

FIFO_READS = r"""
import json, sys
sys.path.insert(0, sys.argv[1])
import arap_gs
from arap_gs import deformation, samples
results = {}
for label, call in [
    ("splat", lambda: arap_gs.load_splats(sys.argv[2] + "/scene.ply")),
    ("splat-named", lambda: arap_gs.load_splats(sys.argv[2] + "/scene.splat")),
    ("ply", lambda: arap_gs.load_ply(sys.argv[2] + "/scene.ply")),
    ("format", lambda: arap_gs.splat_format(sys.argv[2] + "/scene.ply")),
    ("sog-folder", lambda: arap_gs.load_splats(sys.argv[2] + "/sog")),
    ("recipe", lambda: deformation.load_recipe(sys.argv[2] + "/edit.json")),
    ("cameras", lambda: arap_gs.load_cameras(sys.argv[2] + "/transforms.json")),
]:
    try:
        call()
        results[label] = "read"
    except ValueError as exc:
        results[label] = str(exc)
print(json.dumps(results))
"""


def test_fifos_are_refused_without_blocking(tmp_path):
    for name in ["scene.ply", "scene.splat", "edit.json", "transforms.json"]:
        os.mkfifo(tmp_path / name)
    (tmp_path / "sog").mkdir()
    os.mkfifo(tmp_path / "sog" / "meta.json")
    # In a child process: a reader that blocks on a FIFO never returns, and the timeout fails the test.
    proc = subprocess.run([sys.executable, "-c", FIFO_READS, str(ROOT / "addon"), str(tmp_path)],
                          capture_output=True, text=True, timeout=120)
    assert proc.returncode == 0, proc.stderr[-3000:]
    results = json.loads(proc.stdout)
    assert len(results) == 7
    for label, text in results.items():
        assert "FIFO" in text or "not a regular file" in text, (label, text)
        assert str(tmp_path) in text, (label, text)


# ---------------------------------------------------------------------------- valid files that looked like others

@pytest.mark.parametrize("magic", [b"\x1f\x8b\x08\x00", b"NGSP", b"PK\x03\x04", b"ply\n"])
def test_splat_file_whose_first_bytes_spell_a_magic_reads_as_splat(tmp_path, magic):
    scene = samples.head_on_neck(64, sh_degree=0)
    plain = tmp_path / "plain.splat"
    arap_gs.save_splats(scene, plain)
    data = bytearray(plain.read_bytes())
    data[0:4] = magic  # the first x coordinate
    odd = tmp_path / "odd.splat"
    odd.write_bytes(bytes(data))
    got, reference = arap_gs.load_splats(odd), arap_gs.load_splats(plain)
    assert got.count == 64
    assert got.means[0, 0] == np.frombuffer(magic, "<f4")[0] or np.isnan(got.means[0, 0])
    np.testing.assert_array_equal(got.means[1:], reference.means[1:])
    np.testing.assert_array_equal(got.means[0, 1:], reference.means[0, 1:])
    np.testing.assert_array_equal(got.rotations, reference.rotations)
    np.testing.assert_array_equal(got.f_dc, reference.f_dc)


def test_compressed_ply_with_long_comments_or_other_spacing_reads(tmp_path):
    scene = samples.head_on_neck(600, sh_degree=1)
    plain = tmp_path / "plain.compressed.ply"
    arap_gs.save_splats(scene, plain)
    data = plain.read_bytes()
    reference = arap_gs.load_splats(plain)
    comments = b"".join(b"comment %05d padding the header past 64 KiB\n" % i for i in range(2000))
    variants = {
        "long comments": data.replace(b"format binary_little_endian 1.0\n",
                                      b"format binary_little_endian 1.0\n" + comments, 1),
        "two spaces": data.replace(b"element chunk ", b"element  chunk  ", 1),
        "a tab": data.replace(b"element chunk ", b"element\tchunk\t", 1),
    }
    assert len(comments) > 65536
    for label, variant in variants.items():
        path = tmp_path / f"{label.replace(' ', '_')}.ply"
        path.write_bytes(variant)
        assert arap_gs.splat_format(path) == "compressed-ply", label
        got = arap_gs.load_splats(path)
        np.testing.assert_array_equal(got.means, reference.means, err_msg=label)
        np.testing.assert_array_equal(got.f_rest, reference.f_rest, err_msg=label)
        text = message_of(lambda: arap_gs.load_ply(path))
        assert "compressed PLY" in text and "load_splats" in text


def test_empty_splat_file_is_refused(tmp_path):
    path = tmp_path / "empty.splat"
    path.write_bytes(b"")
    assert_bounded_refusal(lambda: arap_gs.load_splats(path), path, contains="the file is empty")
