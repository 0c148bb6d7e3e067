"""PlayCanvas SOG v2 (a meta.json folder, a .sog zip, lod-meta.json sets) against the
third-party reference, @playcanvas/splat-transform:

- its files, read by us, equal its own decoding of them (to .ply) to float rounding;
- our files, read by it, equal our decoding of them; both stay within bounds derived
  from the format's quantisation of the source (and, for the lossy codebooks and the
  SH palette, within a stated factor of splat-transform's own encoder on the same scene);
- a lod-meta.json set it writes is read at each level;
- hostile files fail with a ValueError naming the file and the problem.
"""

import json
import os
import zipfile

import numpy as np
import pytest

import arap_gs
from conftest import data_file
from scene_compare import differences, rotation_angle_between, _sigmoid
from splat_transform import convert, convert_seeded

SOURCES = {
    "donut": "donut/donut.ply",  # SH 0, 45,624 Gaussians
    "fruit_drops": "fruit_drops/fruit_drops_minimal.ply",  # SH 3
    "playbot_lod5": "playbot/playbot_lod5.ply",  # SH 2
}
FORMS = ["zip", "folder"]

# Factors by which our lossy encoder may be worse than splat-transform's in RMS error on
# the same scene. Both codebooks are 256-entry 1-D quantisers (ours: Lloyd/k-means, the
# MSE optimum; theirs: a DP with sqrt-density weights that trades RMS for the tails), so
# ours should not lose on RMS at all; the SH palette is k-means with the same palette
# size on both sides (theirs random-seeded), allowed 10 % either way.
CODEBOOK_RMS_FACTOR = 1.0
PALETTE_RMS_FACTOR = 1.1


def _target(tmp, name, form):
    if form == "zip":
        return tmp / f"{name}.sog"
    (tmp / name).mkdir(exist_ok=True)
    return tmp / name / "meta.json"


def _meta(path):
    """meta.json of a folder or a .sog zip."""
    path = str(path)
    if path.endswith(".sog"):
        with zipfile.ZipFile(path) as z:
            return json.loads(z.read("meta.json"))
    with open(path) as f:
        return json.load(f)


def _reference_decoding(tmp, sog_path):
    """splat-transform's own reading of a SOG file, through a PLY it writes."""
    ply = tmp / (os.path.basename(os.path.dirname(sog_path) if str(sog_path).endswith("meta.json") else sog_path) + ".dec.ply")
    convert(sog_path, ply)
    return arap_gs.load_ply(ply)


def _arrays(scene):
    out = {k: np.asarray(getattr(scene, k), np.float64) for k in ("means", "log_scales", "f_dc", "opacity", "rotations")}
    out["f_rest"] = np.asarray(scene.f_rest, np.float64) if scene.sh_degree else np.zeros((len(scene), 0))
    return out


def _assert_same_floats(a, b):
    """Equal to float rounding: the decoders compute in double and store float32."""
    assert len(a) == len(b) and a.sh_degree == b.sh_degree
    xa, xb = _arrays(a), _arrays(b)
    for k in xa:
        tol = 2 * np.finfo(np.float32).eps * np.maximum(np.abs(xb[k]), 1e-30) + 1e-30
        bad = np.abs(xa[k] - xb[k]) > tol
        assert not bad.any(), f"{k}: {bad.sum()} values differ, max {np.abs(xa[k] - xb[k]).max()}"


# ---------------------------------------------------------------- order of the Gaussians


def _spread(v):
    v = v.astype(np.uint64) & 0x3FF
    v = (v ^ (v << 16)) & 0xFF0000FF
    v = (v ^ (v << 8)) & 0x0300F00F
    v = (v ^ (v << 4)) & 0x030C30C3
    v = (v ^ (v << 2)) & 0x09249249
    return v


def _morton_sort(means, idx):
    """splat-transform's writer order (its sortMortonOrder), written independently in numpy."""
    p = means[idx].astype(np.float64)
    lo, hi = p.min(axis=0), p.max(axis=0)
    span = hi - lo
    if not (span > 0).any():
        return idx
    mul = np.where(span == 0, 0.0, 1024.0 / np.where(span == 0, 1, span))
    cell = np.minimum(1023.0, (p - lo) * mul).astype(np.uint64)
    code = (_spread(cell[:, 2]) << 2) + (_spread(cell[:, 1]) << 1) + _spread(cell[:, 0])
    order = np.argsort(code, kind="stable")
    idx, code = idx[order], code[order]
    starts = np.flatnonzero(np.r_[True, code[1:] != code[:-1]])
    ends = np.r_[starts[1:], len(code)]
    for s, e in zip(starts, ends):
        if e - s > 256:
            idx[s:e] = _morton_sort(means, idx[s:e].copy())
    return idx


def writer_order(scene):
    means = np.asarray(scene.means)
    return _morton_sort(means, np.arange(len(means)))


def permuted(scene, order):
    a = _arrays(scene)
    rest = a["f_rest"][order] if scene.sh_degree else None
    return arap_gs.scene_from_arrays(a["means"][order].astype(np.float32), a["f_dc"][order].astype(np.float32),
                                     a["opacity"][order].astype(np.float32), a["log_scales"][order].astype(np.float32),
                                     a["rotations"][order].astype(np.float32),
                                     f_rest=None if rest is None else rest.astype(np.float32))


# ---------------------------------------------------------------- bounds of the quantisation

QUAT_COMPONENT_STEP = 1.0 / (255 * np.sqrt(2))  # half an 8-bit step of the √2-scaled components
# The three small components move by ≤ √3·step; the largest is rebuilt on the unit sphere,
# which (largest ≥ 1/2) at most doubles the chord; the rotation angle is twice the
# quaternion angle: 4·asin(chord / 2), with 1 % for the rebuilt component's own rounding.
ROTATION_BOUND = 4 * np.arcsin(1.01 * 2 * np.sqrt(3) * QUAT_COMPONENT_STEP / 2)
OPACITY_BOUND = 0.5 / 255 + 1e-6 + 1e-6  # rounding to 8 bits, the reader's clamp, float rounding


def position_bound(source, meta):
    """|Δv| ≤ δ·(1 + |v|)·e^δ, δ = half a 16-bit step of the log-domain range, plus float rounding."""
    mins, maxs = np.array(meta["means"]["mins"]), np.array(meta["means"]["maxs"])
    delta = 0.5 * (maxs - mins) / 65535
    v = np.abs(np.asarray(source.means, np.float64))
    return delta * (1 + v) * np.exp(delta) + 4 * np.finfo(np.float32).eps * (1 + v)


def nearest_codebook_error(values, codebook):
    """The error of each value's nearest entry: what an exact nearest labelling gives."""
    c = np.sort(np.asarray(codebook, np.float32).astype(np.float64))
    v = np.asarray(values, np.float64).ravel()
    j = np.clip(np.searchsorted(c, v), 1, len(c) - 1)
    return np.minimum(np.abs(v - c[j - 1]), np.abs(v - c[j]))


def codebook_gap_bound(values, codebook):
    """Half the gap between the entries around each value, or the distance to the end entry outside them."""
    c = np.sort(np.asarray(codebook, np.float32).astype(np.float64))
    v = np.asarray(values, np.float64).ravel()
    j = np.clip(np.searchsorted(c, v), 1, len(c) - 1)
    inside = (v >= c[0]) & (v <= c[-1])
    return np.where(inside, (c[j] - c[j - 1]) / 2, np.maximum(c[0] - v, v - c[-1]))


def rms(a, b):
    return float(np.sqrt(np.mean((np.asarray(a, np.float64) - np.asarray(b, np.float64)) ** 2)))


def check_within_bounds(decoded, source, meta):
    """Per-attribute bounds of SOG's quantisation; returns the measured errors for the report."""
    assert len(decoded) == len(source) and decoded.sh_degree == source.sh_degree
    d, s = _arrays(decoded), _arrays(source)
    pos_err = np.abs(d["means"] - s["means"])
    assert (pos_err <= position_bound(source, meta)).all(), pos_err.max()
    angle = rotation_angle_between(decoded.rotations, source.rotations)
    assert angle.max() <= ROTATION_BOUND, (angle.max(), ROTATION_BOUND)
    op = np.abs(_sigmoid(d["opacity"]) - _sigmoid(s["opacity"]))
    assert op.max() <= OPACITY_BOUND, op.max()
    errors = {"position": pos_err.max(), "rotation": angle.max(), "opacity": op.max()}
    for key, book in (("log_scales", meta["scales"]["codebook"]), ("f_dc", meta["sh0"]["codebook"])):
        err = np.abs(d[key] - s[key]).ravel()
        # exactly the nearest entry of the file's own codebook (float rounding aside) ...
        assert (err <= nearest_codebook_error(s[key], book) + 1e-6 * (1 + np.abs(s[key].ravel()))).all(), key
        # ... hence within half a gap inside the codebook's range
        assert (err <= codebook_gap_bound(s[key], book) + 1e-6 * (1 + np.abs(s[key].ravel()))).all(), key
        errors[key] = err.max()
    return errors


# ---------------------------------------------------------------- splat-transform's files, our reader


@pytest.mark.parametrize("form", FORMS)
@pytest.mark.parametrize("name", SOURCES)
def test_reads_splat_transform_files_as_it_decodes_them(tmp, name, form):
    source = arap_gs.load_ply(data_file(SOURCES[name]))
    target = _target(tmp, name, form)
    convert(data_file(SOURCES[name]), target, "-g", "cpu")
    ours, info = arap_gs.load_splats(target, return_info=True)
    assert info["format"] == "sog" and info["detail"] == f"sog v2 ({form})" and info["lod_levels"] == 0
    assert arap_gs.splat_format(target) == "sog"
    _assert_same_floats(ours, _reference_decoding(tmp, target))
    # the folder itself (not only its meta.json) names the scene
    if form == "folder":
        _assert_same_floats(arap_gs.load_splats(target.parent), ours)
    # its order is the Morton order we write too, and its encoding obeys the same position,
    # rotation and opacity bounds (a check of the bounds and of the order function)
    reference = permuted(source, writer_order(source))
    meta = _meta(target)
    d, s = _arrays(ours), _arrays(reference)
    assert (np.abs(d["means"] - s["means"]) <= 2 * position_bound(reference, meta)).all()  # it truncates
    assert rotation_angle_between(ours.rotations, reference.rotations).max() <= 2 * ROTATION_BOUND


# ---------------------------------------------------------------- our files, splat-transform's reader


@pytest.mark.parametrize("form", FORMS)
@pytest.mark.parametrize("name", SOURCES)
def test_writes_files_splat_transform_reads_within_bounds(tmp, name, form):
    source = arap_gs.load_ply(data_file(SOURCES[name]))
    target = _target(tmp, name, form)
    arap_gs.save_splats(source, target)
    ours = arap_gs.load_splats(target)
    theirs = _reference_decoding(tmp, target)
    _assert_same_floats(ours, theirs)  # decoder agreement on our file
    meta = _meta(target)
    assert meta["version"] == 2 and meta["count"] == len(source)
    reference = permuted(source, writer_order(source))
    errors = check_within_bounds(ours, reference, meta)
    print(name, form, {k: float(f"{v:.3g}") for k, v in errors.items()})


JS_SEEDS = (1, 2, 3)  # splat-transform's k-means starts from random centroids: its median over three seeds


@pytest.mark.parametrize("name", SOURCES)
def test_lossy_parts_no_worse_than_splat_transform(tmp, name):
    """RMS of the codebook and palette errors, ours against splat-transform's encoder on the same scene
    (the median of its encodings with three fixed seeds of its Math.random)."""
    source = arap_gs.load_ply(data_file(SOURCES[name]))
    reference = _arrays(permuted(source, writer_order(source)))
    arap_gs.save_splats(source, tmp / "ours.sog")
    ours = _arrays(arap_gs.load_splats(tmp / "ours.sog"))
    theirs = []
    for seed in JS_SEEDS:
        convert_seeded(data_file(SOURCES[name]), tmp / f"theirs_{seed}.sog", seed, "-g", "cpu")
        theirs.append(_arrays(arap_gs.load_splats(tmp / f"theirs_{seed}.sog")))
    report = {}
    for key, factor in (("log_scales", CODEBOOK_RMS_FACTOR), ("f_dc", CODEBOOK_RMS_FACTOR),
                        ("f_rest", PALETTE_RMS_FACTOR)):
        if reference[key].size == 0:
            continue
        a = rms(ours[key], reference[key])
        b = float(np.median([rms(t[key], reference[key]) for t in theirs]))
        report[key] = (round(a, 6), round(b, 6))
        assert a <= factor * b, (key, a, b)
    print(name, "rms ours/theirs", report)


def test_palette_keeps_every_splat_when_the_count_fits(tmp):
    """2048 Gaussians get a 2048-entry palette: each its own entry, only the 8-bit codebook is lost."""
    s = _arrays(arap_gs.load_ply(data_file(SOURCES["playbot_lod5"])))
    n = 2048
    scene = arap_gs.scene_from_arrays(*(s[k][:n].astype(np.float32) for k in ("means", "f_dc", "opacity", "log_scales",
                                                                              "rotations")),
                                      f_rest=s["f_rest"][:n].astype(np.float32))
    target = _target(tmp, "fits", "folder")
    arap_gs.save_splats(scene, target)
    meta = _meta(target)
    assert meta["shN"]["count"] == n and meta["shN"]["bands"] == 2
    decoded = _arrays(arap_gs.load_splats(target))
    reference = _arrays(permuted(scene, writer_order(scene)))
    err = np.abs(decoded["f_rest"] - reference["f_rest"]).ravel()
    assert (err <= nearest_codebook_error(reference["f_rest"], meta["shN"]["codebook"]) + 1e-6).all()


def test_writing_is_deterministic_and_folder_keeps_other_files(tmp):
    source = arap_gs.load_ply(data_file(SOURCES["fruit_drops"]))
    (tmp / "a").mkdir()
    (tmp / "a" / "notes.txt").write_text("mine")
    arap_gs.save_splats(source, tmp / "a" / "meta.json")
    arap_gs.save_splats(source, tmp / "b" / "meta.json")  # the folder is created
    names = sorted(p.name for p in (tmp / "b").iterdir())
    assert names == ["means_l.webp", "means_u.webp", "meta.json", "quats.webp", "scales.webp", "sh0.webp",
                     "shN_centroids.webp", "shN_labels.webp"]
    for n in names:
        assert (tmp / "a" / n).read_bytes() == (tmp / "b" / n).read_bytes(), n
    assert (tmp / "a" / "notes.txt").read_text() == "mine"


def test_a_sog_zip_is_the_same_bytes_whenever_it_is_written(tmp):
    """The zip's timestamps are fixed: the same scene written seconds apart gives the same file
    (zip time has a 2 s resolution, so the writes are more than 2 s apart)."""
    import time

    source = arap_gs.load_ply(data_file(SOURCES["playbot_lod5"]))
    arap_gs.save_splats(source, tmp / "first.sog")
    time.sleep(2.1)
    arap_gs.save_splats(source, tmp / "second.sog")
    assert (tmp / "first.sog").read_bytes() == (tmp / "second.sog").read_bytes()


def test_failed_write_leaves_nothing(tmp):
    s = _arrays(arap_gs.load_ply(data_file(SOURCES["playbot_lod5"])))
    means = s["means"].astype(np.float32)
    means[7, 1] = np.nan
    bad = arap_gs.scene_from_arrays(means, *(s[k].astype(np.float32) for k in ("f_dc", "opacity", "log_scales",
                                                                              "rotations")))
    with pytest.raises(ValueError, match="Gaussian 7 has a non-finite position"):
        arap_gs.save_splats(bad, tmp / "out" / "meta.json")
    with pytest.raises(ValueError, match="non-finite"):
        arap_gs.save_splats(bad, tmp / "out.sog")
    with pytest.raises(OSError):
        arap_gs.save_splats(arap_gs.load_ply(data_file(SOURCES["playbot_lod5"])), tmp / "no" / "such" / "meta.json")
    assert sorted(os.listdir(tmp)) == []


# ---------------------------------------------------------------- level-of-detail sets


def write_lod_set(target, *inputs):
    """splat-transform -g cpu IN0 -l 0 IN1 -l 1 ... TARGET (lod-meta.json). convert() puts its options
    before SOURCE, so all but the last level number go as options and that number as SOURCE."""
    args = ["-g", "cpu"]
    for level, path in enumerate(inputs):
        args += [path, "-l", str(level)]
    convert(args[-1], target, *args[:-1])


def test_reads_each_level_of_a_splat_transform_lod_set(tmp):
    fine, coarse = data_file("playbot/playbot_lod4.ply"), data_file("playbot/playbot_lod5.ply")
    (tmp / "lod").mkdir()
    lod_meta = tmp / "lod" / "lod-meta.json"
    write_lod_set(lod_meta, fine, coarse)
    meta = json.loads(lod_meta.read_text())
    assert meta["lodLevels"] == 2
    counts = {0: len(arap_gs.load_ply(fine)), 1: len(arap_gs.load_ply(coarse))}
    for level in (0, 1):
        scene, info = arap_gs.load_splats(lod_meta, lod_level=level, return_info=True)
        assert info["lod_levels"] == 2 and info["detail"] == f"sog v2 (folder), LOD {level} of 2"
        assert len(scene) == counts[level] and scene.sh_degree == 2
        # the level is its scenes (file units) one after another, each read as splat-transform reads it
        units = [f for f in meta["filenames"] if f.startswith(f"{level}_")]
        parts = [arap_gs.load_splats(tmp / "lod" / f) for f in units]
        for f, part in zip(units, parts):
            _assert_same_floats(part, _reference_decoding(tmp, tmp / "lod" / f))
        joined = np.concatenate([np.asarray(p.means) for p in parts])
        np.testing.assert_array_equal(np.asarray(scene.means), joined)
    default = arap_gs.load_splats(lod_meta)  # default level: the finest
    assert len(default) == counts[0]
    with pytest.raises(ValueError, match=r"level 2 does not exist; the set has levels 0\.\.1"):
        arap_gs.load_splats(lod_meta, lod_level=2)


def test_level_of_a_single_scene_is_refused(tmp):
    target = _target(tmp, "one", "zip")
    arap_gs.save_splats(arap_gs.load_ply(data_file(SOURCES["playbot_lod5"])), target)
    assert len(arap_gs.load_splats(target, lod_level=0)) == 3000
    with pytest.raises(ValueError, match="level 1 does not exist; a single SOG scene has only level 0"):
        arap_gs.load_splats(target, lod_level=1)


# ---------------------------------------------------------------- hostile files


@pytest.fixture
def folder(tmp):
    """A valid SOG folder (SH 2) to break."""
    target = _target(tmp, "scene", "folder")
    arap_gs.save_splats(arap_gs.load_ply(data_file(SOURCES["playbot_lod5"])), target)
    return target.parent


def _edit_meta(folder, edit):
    meta = json.loads((folder / "meta.json").read_text())
    edit(meta)
    (folder / "meta.json").write_text(json.dumps(meta))


def _zip_folder(folder, target, extra=()):
    with zipfile.ZipFile(target, "w") as z:
        for p in sorted(folder.iterdir()):
            z.write(p, p.name)
        for name, data in extra:
            z.writestr(name, data)
    return target


def test_truncated_webp(folder):
    data = (folder / "quats.webp").read_bytes()
    (folder / "quats.webp").write_bytes(data[: len(data) // 2])
    with pytest.raises(ValueError, match=r"quats\.webp: WebP image is truncated or corrupt"):
        arap_gs.load_splats(folder)


def test_not_a_webp(folder):
    (folder / "scales.webp").write_bytes(b"RIFF\x10\x00\x00\x00JUNKJUNKJUNKJUNK")
    with pytest.raises(ValueError, match=r"scales\.webp: not a WebP image"):
        arap_gs.load_splats(folder)


def test_images_smaller_than_the_count(folder):
    _edit_meta(folder, lambda m: m.update(count=56 * 56 + 1))  # the images are 56 x 56
    with pytest.raises(ValueError, match=r"means_l\.webp: image is 56x56 = 3136 texels, fewer than the 3137"):
        arap_gs.load_splats(folder)


def test_count_of_two_to_the_forty(folder):
    _edit_meta(folder, lambda m: m.update(count=2**40))
    with pytest.raises(ValueError, match=r"meta\.json: 'count' is 1099511627776, outside 0\.\.268402689"):
        arap_gs.load_splats(folder)


@pytest.mark.parametrize("edit, message", [
    (lambda m: m.pop("scales"), "missing key 'scales'"),
    (lambda m: m["means"].pop("mins"), "missing key 'means.mins'"),
    (lambda m: m.update(count="3000"), "'count' must be an integer"),
    (lambda m: m["sh0"].update(codebook=[0.0] * 255), "'sh0.codebook' must be an array of 256 numbers"),
    (lambda m: m["quats"].update(files="quats.webp"), "'quats.files' must be an array of 1 file names"),
    (lambda m: m["shN"].update(bands=4), "'shN.bands' is 4, outside 1..3"),
    (lambda m: m.pop("version"), "SOG version 1 .meta.json without 'version'. is not supported"),
    (lambda m: m.update(version=3), "SOG version 3 is not supported; only version 2 is"),
    (lambda m: m["means"].update(files=["../means_l.webp", "means_u.webp"]), "climbs out with '..'"),
    (lambda m: m["shN"].update(count=100), r"palette label \d+, outside the palette of 100 entries"),
])
def test_bad_meta(folder, edit, message):
    _edit_meta(folder, edit)
    with pytest.raises(ValueError, match=message):
        arap_gs.load_splats(folder)


def test_meta_not_json(folder):
    (folder / "meta.json").write_text("{\"version\": 2,")
    with pytest.raises(ValueError, match=r"meta\.json: not valid JSON"):
        arap_gs.load_splats(folder / "meta.json")


@pytest.mark.parametrize("bad_name", ["../x", "/abs", "sub/../../x"])
def test_zip_entries_that_climb_out(folder, tmp, bad_name):
    target = _zip_folder(folder, tmp / "bad.sog", extra=[(bad_name, b"unused")])
    with pytest.raises(ValueError, match=f"bad.sog: zip entry '{bad_name}' is an absolute name or climbs out"):
        arap_gs.load_splats(target)


def test_zip_bomb_fails_before_inflating(folder, tmp):
    target = tmp / "bomb.sog"
    with zipfile.ZipFile(target, "w", compression=zipfile.ZIP_DEFLATED) as z:
        for p in sorted(folder.iterdir()):
            if p.name != "means_l.webp":
                z.write(p, p.name)
        with z.open("means_l.webp", "w", force_zip64=True) as entry:  # 1 GiB of zeros, about 1 MB deflated
            chunk = bytes(1 << 24)
            for _ in range(64):
                entry.write(chunk)
    assert target.stat().st_size < 4 << 20
    with pytest.raises(ValueError, match=r"zip entry 'means_l\.webp' declares 1073741824 bytes, more than the \d+ "
                                         r"this scene can need \(refused before inflating\)"):
        arap_gs.load_splats(target)


def test_zip_missing_entry_and_not_a_zip(folder, tmp):
    (folder / "sh0.webp").unlink()
    target = _zip_folder(folder, tmp / "short.sog")
    with pytest.raises(ValueError, match=r"short\.sog: zip entry 'sh0\.webp' is missing"):
        arap_gs.load_splats(target)
    junk = tmp / "junk.sog"
    junk.write_bytes(b"PK\x03\x04" + bytes(100))
    with pytest.raises(ValueError, match=r"junk\.sog: not a readable zip archive"):
        arap_gs.load_splats(junk)


def test_zip_entry_with_a_bad_crc(folder, tmp):
    target = _zip_folder(folder, tmp / "crc.sog")
    data = bytearray(target.read_bytes())
    with zipfile.ZipFile(target) as z:
        info = z.getinfo("meta.json")
    start = info.header_offset + 30 + len(info.filename)
    data[start + 5] ^= 0x01  # one bit of the stored meta.json
    target.write_bytes(bytes(data))
    with pytest.raises(ValueError, match=r"zip entry 'meta\.json' fails its CRC check"):
        arap_gs.load_splats(target)


def test_unknown_lod_level_in_a_damaged_set(tmp):
    (tmp / "lod").mkdir()
    lod_meta = tmp / "lod" / "lod-meta.json"
    write_lod_set(lod_meta, data_file("playbot/playbot_lod5.ply"))
    meta = json.loads(lod_meta.read_text())
    meta["counts"] = [1]
    lod_meta.write_text(json.dumps(meta))
    with pytest.raises(ValueError, match=r"level 0 should hold 1 Gaussians \('counts'\), its scenes hold 3000"):
        arap_gs.load_splats(lod_meta)
    meta["filenames"] = ["../0_0/meta.json"]
    lod_meta.write_text(json.dumps(meta))
    with pytest.raises(ValueError, match="climbs out with '..'"):
        arap_gs.load_splats(lod_meta)


def test_a_scene_of_identical_copies_takes_the_large_palette_path_and_ends(tmp):
    """20k Gaussians tiled from 4,721 (every SH vector repeated: the palette's tree k-means, used when
    count x palette size passes 2^26, cannot split such clusters; it once recursed until the stack
    overflowed). Copies of one vector decode to one palette entry."""
    base = arap_gs.load_ply(data_file(SOURCES["fruit_drops"]))
    reps = 5
    n = len(base) * reps
    tile = lambda a: np.tile(np.asarray(a), (reps,) + (1,) * (np.asarray(a).ndim - 1))  # noqa: E731
    offsets = np.repeat(np.arange(reps)[:, None] * np.array([[3.0, 0, 0]]), len(base), axis=0)
    scene = arap_gs.scene_from_arrays(tile(base.means) + offsets.astype(np.float32), tile(base.f_dc),
                                      tile(base.opacity), tile(base.log_scales), tile(base.rotations),
                                      f_rest=tile(base.f_rest))
    arap_gs.save_splats(scene, tmp / "copies.sog")
    back = arap_gs.load_splats(tmp / "copies.sog")
    assert len(back) == n and back.sh_degree == 3
    # Identical vectors have the same nearest entry: the copies add no distinct SH rows.
    distinct_source = len(np.unique(np.asarray(base.f_rest), axis=0))
    assert len(np.unique(np.asarray(back.f_rest), axis=0)) <= distinct_source
    assert np.isfinite(back.f_rest).all()
