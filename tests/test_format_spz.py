"""Niantic SPZ (v1-v4 read, v3/v4 write): against splat-transform (which packs and unpacks through
Niantic's own library) in both directions, against the quantisation bounds derived from the bit widths
(native/formats/spz_layout.hpp), the RUB <-> RDF axes, SH degree 4, extensions, and hostile files.
"""

import gzip
import math
import struct
import types

import numpy as np
import pytest

import arap_gs
import splat_transform
from conftest import data_file
from scene_compare import differences

SOURCES = ["donut/donut.ply", "fruit_drops/fruit_drops_minimal.ply", "playbot/playbot_lod5.ply"]

# Quantisation bounds, from the encodings (spz_layout.hpp). Each adds the float32 rounding of the
# decoded value (a few ulps at the attribute's magnitude), nothing more.
POSITION = 2.0 ** -13 + 1e-5            # 24-bit fixed point with 12 fractional bits: half a step
LOG_SCALE = 1 / 32 + 1e-5               # u8 steps of 1/16 in log scale: half a step
OPACITY = 1 / 510 + 1e-6                # u8 steps of 1/255 after the sigmoid: half a step
F_DC = 0.5 / (0.15 * 255) + 1e-5        # u8 steps of 1/(0.15*255) in f_dc: half a step
SH1 = 4.5 / 128 + 1e-6                  # round to 1/128, then to a multiple of 8/128 (5 bits): 0.5 + 4 units
SH_REST = 8.5 / 128 + 1e-6              # ... multiple of 16/128 (4 bits): 0.5 + 8 units
# Smallest three: the three stored components within e = 0.5*sqrt(1/2)/511 each; the largest (>= 1/2),
# recomputed from them, within 3e; the quaternion within sqrt(3e^2 + 9e^2) = sqrt(12) e, the angle
# within twice that.
ROTATION = 2 * math.sqrt(12) * 0.5 * math.sqrt(0.5) / 511 + 1e-5
# What the encodings can hold: values outside are clamped to these.
LOG_SCALE_RANGE = (-10.0, 255 / 16 - 10)
F_DC_RANGE = (-0.5 / 0.15, 0.5 / 0.15)
SH_RANGE = (-1.0, 127 / 128)


# ---------------------------------------------------------------------------------------------------------
# Helpers: raw PLY (splat-transform writes infinite logits for opacity bytes 0 and 255), raw SPZ bytes.

def read_ply_raw(path):
    """splat-transform's binary PLY output as a scene-like namespace (float properties only)."""
    data = path.read_bytes()
    end = data.index(b"end_header\n") + len(b"end_header\n")
    lines = data[:end].decode().splitlines()
    count = next(int(line.split()[2]) for line in lines if line.startswith("element vertex"))
    names = [line.split()[2] for line in lines if line.startswith("property float")]
    rows = np.frombuffer(data, dtype="<f4", count=count * len(names), offset=end).reshape(count, len(names))
    col = {n: rows[:, i].astype(np.float64) for i, n in enumerate(names)}
    rest = sorted((n for n in names if n.startswith("f_rest_")), key=lambda n: int(n[7:]))
    degree = {0: 0, 9: 1, 24: 2, 45: 3}[len(rest)]
    s = types.SimpleNamespace(
        means=np.column_stack([col["x"], col["y"], col["z"]]),
        f_dc=np.column_stack([col[f"f_dc_{i}"] for i in range(3)]),
        opacity=col["opacity"],
        log_scales=np.column_stack([col[f"scale_{i}"] for i in range(3)]),
        rotations=np.column_stack([col[f"rot_{i}"] for i in range(4)]),
        f_rest=np.column_stack([col[n] for n in rest]) if rest else np.zeros((count, 0)),
        sh_degree=degree)
    return Raw(s, count)


class Raw:
    def __init__(self, ns, count):
        self.__dict__.update(ns.__dict__)
        self.count = count

    def __len__(self):
        return self.count


def clipped(scene):
    """The source as the encodings can hold it: the clamped attributes clamped (a scene-like namespace)."""
    m = (scene.sh_degree + 1) ** 2 - 1
    return Raw(types.SimpleNamespace(
        means=np.asarray(scene.means, np.float64), opacity=np.asarray(scene.opacity, np.float64),
        rotations=np.asarray(scene.rotations, np.float64),
        log_scales=np.clip(np.asarray(scene.log_scales, np.float64), *LOG_SCALE_RANGE),
        f_dc=np.clip(np.asarray(scene.f_dc, np.float64), *F_DC_RANGE),
        f_rest=np.clip(np.asarray(scene.f_rest, np.float64).reshape(len(scene), -1), *SH_RANGE) if m else
        np.zeros((len(scene), 0)),
        sh_degree=scene.sh_degree), len(scene))


def rotation_angles(qa, qb):
    """Angles between rotations, stable near zero (4 asin(|qa - qb|/2) with q and -q the same)."""
    qa = np.asarray(qa, np.float64)
    qb = np.asarray(qb, np.float64)
    qa = qa / np.linalg.norm(qa, axis=1, keepdims=True)
    qb = qb / np.linalg.norm(qb, axis=1, keepdims=True)
    qb = qb * np.where(np.sum(qa * qb, axis=1) < 0, -1.0, 1.0)[:, None]
    return 4 * np.arcsin(np.clip(np.linalg.norm(qa - qb, axis=1) / 2, 0, 1))


def assert_within_bounds(source, decoded, what):
    """Every attribute of `decoded` within its quantisation bound of `source` (clamped where it must be)."""
    d = differences(clipped(source), decoded)
    assert d["position"] <= POSITION, (what, d)
    assert d["log_scale"] <= LOG_SCALE, (what, d)
    assert d["opacity"] <= OPACITY, (what, d)
    assert d["f_dc"] <= F_DC, (what, d)
    assert rotation_angles(source.rotations, decoded.rotations).max(initial=0) <= ROTATION, what
    m = min(source.sh_degree, decoded.sh_degree)
    if m:
        k = (m + 1) ** 2 - 1
        ka = (source.sh_degree + 1) ** 2 - 1
        kb = (decoded.sh_degree + 1) ** 2 - 1
        a = clipped(source).f_rest.reshape(len(source), 3, ka)[:, :, :k]
        b = np.asarray(decoded.f_rest, np.float64).reshape(len(decoded), 3, kb)[:, :, :k]
        err = np.abs(a - b).max(axis=(0, 1))
        assert err[:3].max() <= SH1, (what, err)
        assert err[3:].max(initial=0) <= SH_REST, (what, err)
    return d


# SH bands 1-3 parity in (x, y, z) of each real basis function (the 3DGS basis, core/sh_basis.hpp).
PARITY = [(0, 1, 0), (0, 0, 1), (1, 0, 0),
          (1, 1, 0), (0, 1, 1), (0, 0, 0), (1, 0, 1), (0, 0, 0),
          (0, 1, 0), (1, 1, 1), (0, 1, 0), (0, 0, 1), (1, 0, 0), (0, 0, 1), (1, 0, 0)]
RUB_FLIP = (1, -1, -1)


def sh_signs(flip, count):
    return np.array([np.prod([f for f, p in zip(flip, PARITY[k]) if p]) for k in range(count)])


def sh_colour(f_dc, f_rest, degree, d):
    """The 3DGS SH colour (before the +0.5 and clamping) of one Gaussian in unit direction d."""
    c0, c1 = 0.28209479177387814, 0.4886025119029199
    c2 = [1.0925484305920792, -1.0925484305920792, 0.31539156525252005, -1.0925484305920792, 0.5462742152960396]
    c3 = [-0.5900435899266435, 2.890611442640554, -0.4570457994644658, 0.3731763325901154, -0.4570457994644658,
          1.445305721320277, -0.5900435899266435]
    x, y, z = d
    xx, yy, zz = x * x, y * y, z * z
    basis = [-c1 * y, c1 * z, -c1 * x,
             c2[0] * x * y, c2[1] * y * z, c2[2] * (2 * zz - xx - yy), c2[3] * x * z, c2[4] * (xx - yy),
             c3[0] * y * (3 * xx - yy), c3[1] * x * y * z, c3[2] * y * (4 * zz - xx - yy),
             c3[3] * z * (2 * zz - 3 * xx - 3 * yy), c3[4] * x * (4 * zz - xx - yy), c3[5] * z * (xx - yy),
             c3[6] * x * (xx - 3 * yy)]
    m = (degree + 1) ** 2 - 1
    rest = np.asarray(f_rest, np.float64).reshape(3, m)
    return c0 * np.asarray(f_dc, np.float64) + rest @ np.array(basis[:m])


def decode_legacy(path):
    """The raw (RUB, as stored) contents of an SPZ v3 file, decoded here independently of the engine."""
    raw = gzip.decompress(path.read_bytes())
    magic, version, n, degree, bits, flags, _ = struct.unpack_from("<IIIBBBB", raw)
    assert (magic, version) == (0x5053474E, 3)
    m = (degree + 1) ** 2 - 1
    o = 16
    p = np.frombuffer(raw, np.uint8, n * 9, o).reshape(n, 3, 3).astype(np.int32)
    o += n * 9
    fixed = p[:, :, 0] | (p[:, :, 1] << 8) | (p[:, :, 2] << 16)
    fixed = np.where(fixed & 0x800000, fixed - (1 << 24), fixed)
    o += n * 4  # alphas, colours
    o += n * 3  # scales
    rot = np.frombuffer(raw, "<u4", n, o)
    o += n * 4
    sh = (np.frombuffer(raw, np.uint8, n * m * 3, o).reshape(n, m, 3).astype(np.float64) - 128) / 128
    quats = []
    for comp in rot:
        comp = int(comp)
        largest = comp >> 30
        q = [0.0] * 4
        for i in (3, 2, 1, 0):
            if i == largest:
                continue
            mag, neg = comp & 511, (comp >> 9) & 1
            comp >>= 10
            q[i] = math.sqrt(0.5) * mag / 511 * (-1 if neg else 1)
        q[largest] = math.sqrt(max(0.0, 1 - sum(v * v for v in q)))
        quats.append([q[3], q[0], q[1], q[2]])  # w, x, y, z
    return types.SimpleNamespace(means=fixed / float(1 << bits), rotations=np.array(quats),
                                 f_rest=sh.transpose(0, 2, 1).reshape(n, 3 * m), degree=degree)


def legacy_file(path, version=3, count=1, degree=0, bits=12, flags=0, body=None, tail=b"", magic=0x5053474E):
    """An SPZ v1-v3 file: one gzip stream of the 16-byte header, `body` (default: zero attributes) and `tail`."""
    pos = 6 if version == 1 else 9
    rot = 4 if version >= 3 else 3
    m = (degree + 1) ** 2 - 1
    if body is None:
        body = bytes(count * (pos + 1 + 3 + 3 + rot + 3 * m))
    head = struct.pack("<IIIBBBB", magic, version, count, degree, bits, flags, 0)
    path.write_bytes(gzip.compress(head + body + tail))
    return path


def zstd():
    try:
        import zstandard
    except ImportError:
        pytest.fail("the Python zstandard package is missing (Debian python3-zstandard, scripts/packages.txt)")
    return zstandard


def v4_file(path, count, degree, streams, bits=12, flags=0, extensions=b"", toc=None, num_streams=None,
            version=4, trailing=b""):
    """An SPZ v4 file: 32-byte header, extension records, table of contents, one zstd frame per stream."""
    frames = [zstd().ZstdCompressor().compress(s) for s in streams]
    toc_offset = 32 + len(extensions)
    head = struct.pack("<IIIBBBBI12x", 0x5053474E, version, count, degree, bits, flags,
                       len(frames) if num_streams is None else num_streams, toc_offset)
    pairs = toc if toc is not None else [(len(f), len(s)) for f, s in zip(frames, streams)]
    table = b"".join(struct.pack("<QQ", c, u) for c, u in pairs)
    path.write_bytes(head + extensions + table + b"".join(frames) + trailing)
    return path


def random_streams(count, degree, seed=0):
    """Random valid attribute bytes for `count` Gaussians (positions within +-2 at 12 fractional bits)."""
    rng = np.random.default_rng(seed)
    fixed = rng.integers(-2 << 12, 2 << 12, size=(count, 3)).astype(np.int64) & 0xFFFFFF
    pos = np.stack([fixed & 0xFF, (fixed >> 8) & 0xFF, fixed >> 16], axis=-1).astype(np.uint8).tobytes()
    rot = rng.integers(0, 1 << 32, size=count, dtype=np.uint64).astype("<u4")
    # keep each stored magnitude within the smallest-three range (|q_i| <= sqrt(1/2) is always true)
    m = (degree + 1) ** 2 - 1
    return [pos, rng.integers(1, 255, count, dtype=np.uint8).tobytes(),
            rng.integers(0, 256, 3 * count, dtype=np.uint8).tobytes(),
            rng.integers(0, 256, 3 * count, dtype=np.uint8).tobytes(), rot.tobytes(),
            rng.integers(0, 256, 3 * m * count, dtype=np.uint8).tobytes()][: 6 if m else 5]


def refused(path, *fragments):
    """Reading `path` fails with one line naming the file and each fragment."""
    with pytest.raises(ValueError) as e:
        arap_gs.load_splats(path)
    msg = str(e.value)
    assert "\n" not in msg and str(path) in msg, msg
    for f in fragments:
        assert f in msg, msg
    return msg


# ---------------------------------------------------------------------------------------------------------
# splat-transform <-> ours

@pytest.mark.parametrize("version", [3, 4])
@pytest.mark.parametrize("source", SOURCES)
def test_splat_transform_writes_ours_reads(source, version, tmp_path):
    src = data_file(source)
    original = arap_gs.load_ply(src)
    spz = tmp_path / "st.spz"
    splat_transform.convert(src, spz, "--spz-version", version)
    scene, info = arap_gs.load_splats(spz, return_info=True)
    assert info["format"] == "spz" and info["detail"] == f"spz v{version}"
    assert len(scene) == len(original) and scene.sh_degree == original.sh_degree
    assert_within_bounds(original, scene, f"{source} v{version}")


@pytest.mark.parametrize("version", [3, 4])
@pytest.mark.parametrize("source", SOURCES)
def test_ours_writes_splat_transform_reads(source, version, tmp_path):
    original = arap_gs.load_ply(data_file(source))
    spz = tmp_path / "ours.spz"
    arap_gs.save_splats(original, spz, spz_version=version)
    assert spz.read_bytes()[:2] == (b"NG" if version == 4 else b"\x1f\x8b")
    back = tmp_path / "back.ply"
    splat_transform.convert(spz, back)
    theirs = read_ply_raw(back)
    assert len(theirs) == len(original) and theirs.sh_degree == original.sh_degree
    assert_within_bounds(original, theirs, f"{source} v{version} via splat-transform")
    ours, info = arap_gs.load_splats(spz, return_info=True)
    assert info["detail"] == f"spz v{version}"
    assert_within_bounds(original, ours, f"{source} v{version} ours")
    # Both decoders read the same bytes: the same values (opacity bytes 0/255 aside, infinite there).
    d = differences(theirs, ours)
    assert d["position"] <= 1e-6 and d["log_scale"] <= 1e-5 and d["f_dc"] <= 1e-5 and d["f_rest"] <= 1e-6, d
    assert d["opacity"] <= OPACITY, d


def test_v3_and_v4_hold_the_same_values(tmp_path):
    original = arap_gs.load_ply(data_file(SOURCES[1]))
    arap_gs.save_splats(original, tmp_path / "a.spz", spz_version=3)
    arap_gs.save_splats(original, tmp_path / "b.spz")
    assert (tmp_path / "b.spz").read_bytes()[:5] == b"NGSP\x04"
    a, b = arap_gs.load_splats(tmp_path / "a.spz"), arap_gs.load_splats(tmp_path / "b.spz")
    for name in ("means", "f_dc", "f_rest", "opacity", "log_scales", "rotations"):
        np.testing.assert_array_equal(getattr(a, name), getattr(b, name))


# ---------------------------------------------------------------------------------------------------------
# Axes

def known_scene():
    """One Gaussian at (1, 2, 3), turned 50 degrees about an oblique axis, SH degree 1 with distinct values."""
    axis = np.array([1.0, 2.0, 3.0]) / math.sqrt(14)
    half = math.radians(50) / 2
    q = [math.cos(half), *(math.sin(half) * axis)]
    return arap_gs.scene_from_arrays(
        means=np.array([[1.0, 2.0, 3.0]]), f_dc=np.array([[0.5, -0.25, 1.0]]), opacity=np.array([1.5]),
        log_scales=np.array([[-3.0, -2.0, -1.0]]), rotations=np.array([q]),
        f_rest=np.array([[0.1, 0.2, 0.3, -0.4, -0.5, -0.6, 0.7, 0.75, 0.8]]))


def test_known_layout_lands_where_it_started_through_splat_transform(tmp_path):
    scene = known_scene()
    arap_gs.save_ply(scene, tmp_path / "src.ply")
    # ours -> splat-transform
    arap_gs.save_splats(scene, tmp_path / "ours.spz", spz_version=3)
    splat_transform.convert(tmp_path / "ours.spz", tmp_path / "back.ply")
    assert_within_bounds(scene, read_ply_raw(tmp_path / "back.ply"), "ours -> splat-transform")
    # splat-transform -> ours
    splat_transform.convert(tmp_path / "src.ply", tmp_path / "st.spz", "--spz-version", 3)
    assert_within_bounds(scene, arap_gs.load_splats(tmp_path / "st.spz"), "splat-transform -> ours")
    # On disk it is RUB: y and z negated (a missing or doubled flip would round-trip through ours alone).
    for name in ("ours.spz", "st.spz"):
        raw = decode_legacy(tmp_path / name)
        np.testing.assert_allclose(raw.means, [[1.0, -2.0, -3.0]], atol=POSITION)
        w, x, y, z = scene.rotations[0]
        assert rotation_angles(raw.rotations, [[w, x, -y, -z]])[0] <= ROTATION
        np.testing.assert_allclose(raw.f_rest[0], scene.f_rest[0] * np.tile(sh_signs(RUB_FLIP, 3), 3), atol=SH1)


def test_sign_table_is_the_half_turn_about_x():
    """The RUB flip diag(1, -1, -1) is the 180-degree turn about x: the engine's rotate_sh agrees."""
    rng = np.random.default_rng(3)
    coeffs = rng.normal(size=(5, 45)).astype(np.float32)
    turned = arap_gs.rotate_sh(coeffs, np.diag([1.0, -1.0, -1.0]))
    np.testing.assert_allclose(turned, coeffs * np.tile(sh_signs(RUB_FLIP, 15), 3), atol=1e-5)


def test_sh_colour_survives_the_rub_round_trip(tmp_path):
    """Colour in direction d before = colour of the stored (RUB) coefficients in F d = colour after."""
    original = arap_gs.load_ply(data_file(SOURCES[1]))  # SH degree 3
    arap_gs.save_splats(original, tmp_path / "a.spz", spz_version=3)
    raw = decode_legacy(tmp_path / "a.spz")
    back = arap_gs.load_splats(tmp_path / "a.spz")
    rng = np.random.default_rng(1)
    dirs = rng.normal(size=(6, 3))
    dirs /= np.linalg.norm(dirs, axis=1, keepdims=True)
    pick = np.flatnonzero(np.abs(np.asarray(original.f_rest)).max(axis=1) < 0.9)[:50]  # unclamped SH
    # Colour error bound: the SH error bounds weighted by the basis functions' magnitudes (<= their
    # constants' sums of |Y| over a band, bounded by sqrt((2l+1)/4pi) per band by the addition theorem).
    bound = SH1 * math.sqrt(3 / (4 * math.pi)) * math.sqrt(3) + SH_REST * (
        math.sqrt(5 / (4 * math.pi)) * math.sqrt(5) + math.sqrt(7 / (4 * math.pi)) * math.sqrt(7))
    for i in pick:
        for d in dirs:
            before = sh_colour(np.zeros(3), original.f_rest[i], 3, d)
            stored = sh_colour(np.zeros(3), raw.f_rest[i], 3, d * RUB_FLIP)
            after = sh_colour(np.zeros(3), back.f_rest[i], 3, d)
            assert np.abs(stored - before).max() <= bound
            np.testing.assert_allclose(after, stored, atol=1e-6)


# ---------------------------------------------------------------------------------------------------------
# Versions, SH degree 4, extensions

def expected_from_streams(streams, count, degree):
    """The RDF scene values the reference decoder gives for raw attribute bytes (bands 1-3 of the SH)."""
    p = np.frombuffer(streams[0], np.uint8).reshape(count, 3, 3).astype(np.int64)
    fixed = p[:, :, 0] | (p[:, :, 1] << 8) | (p[:, :, 2] << 16)
    fixed = np.where(fixed & 0x800000, fixed - (1 << 24), fixed)
    m = (degree + 1) ** 2 - 1
    sh = (np.frombuffer(streams[5], np.uint8).reshape(count, m, 3).astype(np.float64) - 128) / 128
    k = min(m, 15)
    rest = sh[:, :k, :].transpose(0, 2, 1) * sh_signs(RUB_FLIP, k)
    return fixed / 4096.0 * RUB_FLIP, rest.reshape(count, 3 * k)


def test_v4_degree_4_reads_as_degree_3(tmp_path):
    streams = random_streams(40, 4)
    path = v4_file(tmp_path / "deg4.spz", 40, 4, streams)
    scene, info = arap_gs.load_splats(path, return_info=True)
    assert info["detail"] == "spz v4, SH degree 4 read as 3"
    assert scene.sh_degree == 3
    means, rest = expected_from_streams(streams, 40, 4)
    np.testing.assert_allclose(scene.means, means, atol=1e-6)
    np.testing.assert_allclose(scene.f_rest, rest, atol=1e-6)


def test_unknown_extension_is_skipped_and_coordinate_systems_are_honoured(tmp_path):
    streams = random_streams(30, 1)
    plain = arap_gs.load_splats(v4_file(tmp_path / "plain.spz", 30, 1, streams))
    unknown = struct.pack("<II", 0x12340001, 5) + b"\x01\x02\x03\x04\x05"
    other = arap_gs.load_splats(v4_file(tmp_path / "ext.spz", 30, 1, streams, flags=2, extensions=unknown))
    for name in ("means", "f_dc", "f_rest", "opacity", "log_scales", "rotations"):
        np.testing.assert_array_equal(getattr(plain, name), getattr(other, name))
    # Stored RDF: read as stored, no flip.
    rdf = struct.pack("<III", 0xADBE0003, 4, 6)
    scene, info = arap_gs.load_splats(v4_file(tmp_path / "rdf.spz", 30, 1, streams, flags=2,
                                              extensions=unknown + rdf), return_info=True)
    assert info["detail"] == "spz v4, stored RDF"
    means, rest = expected_from_streams(streams, 30, 1)
    np.testing.assert_allclose(scene.means, means * RUB_FLIP, atol=1e-6)
    np.testing.assert_allclose(scene.f_rest, rest * np.tile(sh_signs(RUB_FLIP, 3), 3), atol=1e-6)
    # Stored RBD (rotated family, the reference's RBD -> RDF): (x, y, z) -> (x, z, -y).
    rbd = struct.pack("<III", 0xADBE0003, 4, 14)
    scene = arap_gs.load_splats(v4_file(tmp_path / "rbd.spz", 30, 1, streams, flags=2, extensions=rbd))
    stored = means * RUB_FLIP
    np.testing.assert_allclose(scene.means, np.column_stack([stored[:, 0], stored[:, 2], -stored[:, 1]]),
                               atol=1e-6)
    # ... and its SH turned with it: colour'(turn d) == colour(d).
    turn = np.array([[1.0, 0, 0], [0, 0, 1], [0, -1, 0]])
    stored_rest = rest * np.tile(sh_signs(RUB_FLIP, 3), 3)
    for i in range(5):
        d = np.array([0.3, -0.5, 0.81]) / np.linalg.norm([0.3, -0.5, 0.81])
        np.testing.assert_allclose(sh_colour(np.zeros(3), scene.f_rest[i], 1, turn @ d),
                                   sh_colour(np.zeros(3), stored_rest[i], 1, d), atol=1e-5)


def test_v1_and_v2_layouts(tmp_path):
    # v1: float16 positions, first-three rotations; v2: fixed-point positions, first-three rotations.
    attrs = bytes([10]) + bytes([100, 200, 255]) + bytes([160, 0, 255])  # alpha, colour, scale
    rot3 = bytes([128, 64, 200])  # x, y, z = b / 127.5 - 1, w = sqrt(1 - |xyz|^2)
    halfs = np.array([[1.5, -2.0, 0.25]], dtype="<f2").tobytes()
    v1, info = arap_gs.load_splats(legacy_file(tmp_path / "v1.spz", version=1, body=halfs + attrs + rot3),
                                   return_info=True)
    assert info["detail"] == "spz v1"
    np.testing.assert_allclose(v1.means, [[1.5, 2.0, -0.25]])
    fixed = b"".join(struct.pack("<i", v)[:3] for v in (4096 * 3, -4096, 2048))
    v2, info = arap_gs.load_splats(legacy_file(tmp_path / "v2.spz", version=2, body=fixed + attrs + rot3),
                                   return_info=True)
    assert info["detail"] == "spz v2"
    np.testing.assert_allclose(v2.means, [[3.0, 1.0, -0.5]])
    xyz = np.array([128, 64, 200]) / 127.5 - 1
    q = np.array([math.sqrt(1 - xyz @ xyz), xyz[0], -xyz[1], -xyz[2]])
    np.testing.assert_allclose(v2.rotations[0], q, atol=1e-6)
    np.testing.assert_allclose(v2.opacity, [math.log((10 / 255) / (1 - 10 / 255))], rtol=1e-5)
    np.testing.assert_allclose(v2.f_dc[0], (np.array([100, 200, 255]) / 255 - 0.5) / 0.15, rtol=1e-5)
    np.testing.assert_allclose(v2.log_scales[0], [0.0, -10.0, 255 / 16 - 10], atol=1e-6)


# ---------------------------------------------------------------------------------------------------------
# Hostile files

def test_truncated_gzip(tmp_path):
    arap_gs.save_splats(arap_gs.load_ply(data_file(SOURCES[2])), tmp_path / "a.spz", spz_version=3)
    data = (tmp_path / "a.spz").read_bytes()
    (tmp_path / "cut.spz").write_bytes(data[: len(data) // 2])
    refused(tmp_path / "cut.spz", "gzip")


def test_truncated_v4_streams(tmp_path):
    arap_gs.save_splats(arap_gs.load_ply(data_file(SOURCES[2])), tmp_path / "a.spz")
    data = (tmp_path / "a.spz").read_bytes()
    (tmp_path / "cut.spz").write_bytes(data[:-100])
    refused(tmp_path / "cut.spz", "truncated", "stream")
    (tmp_path / "head.spz").write_bytes(data[:20])
    refused(tmp_path / "head.spz", "truncated")


def test_counts_larger_than_the_data(tmp_path):
    refused(legacy_file(tmp_path / "a.spz", count=10, body=bytes(20)), "truncated")
    refused(legacy_file(tmp_path / "b.spz", count=0xFFFFFFFF, body=bytes(20)), "declares 4294967295 Gaussians",
            "max_gaussians=4294967295")
    streams = random_streams(10, 0)
    toc = [(len(zstd().ZstdCompressor().compress(s)), len(s)) for s in streams]
    refused(v4_file(tmp_path / "c.spz", 0xFFFFFFFF, 0, streams, toc=toc), "declares 4294967295 Gaussians",
            "max_gaussians=4294967295")


def test_decompression_bomb(tmp_path):
    # The header allows one Gaussian (16 + 20 bytes) and 1 MiB of extension records; the stream
    # inflates to 64 MiB.
    path = legacy_file(tmp_path / "bomb.spz", count=1, tail=bytes(64 << 20))
    refused(path, f"inflates past {36 + (1 << 20)} bytes")
    path = legacy_file(tmp_path / "bomb2.spz", count=1, flags=2, tail=bytes(64 << 20))
    refused(path, "inflates past")


def test_table_of_contents_that_lies(tmp_path):
    streams = random_streams(10, 1)
    frames = [len(zstd().ZstdCompressor().compress(s)) for s in streams]
    huge = [(c, u) for c, u in zip(frames, map(len, streams))]
    huge[5] = (frames[5], 1 << 60)
    refused(v4_file(tmp_path / "a.spz", 10, 1, streams, toc=huge), "SH stream holds 1152921504606846976")
    huge = [(c, u) for c, u in zip(frames, map(len, streams))]
    huge[0] = (1 << 62, len(streams[0]))
    refused(v4_file(tmp_path / "b.spz", 10, 1, streams, toc=huge), "truncated", "positions stream")
    refused(v4_file(tmp_path / "c.spz", 10, 1, streams, num_streams=255), "255 streams")
    refused(v4_file(tmp_path / "d.spz", 10, 1, streams, trailing=b"xx"), "2 bytes after the last stream")


def test_bad_magic_version_and_degree(tmp_path):
    refused(legacy_file(tmp_path / "a.spz", magic=0x12345678), "magic")
    refused(legacy_file(tmp_path / "b.spz", version=4), "version 4")
    refused(legacy_file(tmp_path / "c.spz", version=0), "version 0")
    refused(legacy_file(tmp_path / "d.spz", degree=5, body=b""), "SH degree 5")
    refused(v4_file(tmp_path / "e.spz", 10, 0, random_streams(10, 0), version=5), "version 5")
    refused(v4_file(tmp_path / "f.spz", 10, 5, random_streams(10, 0)), "SH degree 5")
    (tmp_path / "g.spz").write_bytes(b"\x1f\x8bnot really gzip at all")
    refused(tmp_path / "g.spz", "gzip")


def test_degree_that_does_not_match_the_data(tmp_path):
    one = 9 + 1 + 3 + 3 + 4
    refused(legacy_file(tmp_path / "a.spz", count=2, degree=1, body=bytes(2 * one)), "truncated")
    refused(legacy_file(tmp_path / "b.spz", count=2, degree=0, body=bytes(2 * (one + 9))),
            "the SH degree does not match the data")
    streams = random_streams(10, 1)
    refused(v4_file(tmp_path / "c.spz", 10, 2, streams), "SH stream holds 90 bytes")


def test_nonfinite_positions_are_named(tmp_path):
    halfs = np.array([[np.nan, 0, 0]], dtype="<f2").tobytes()
    path = legacy_file(tmp_path / "nan.spz", version=1, body=halfs + bytes(7) + bytes([128, 128, 128]))
    refused(path, "non-finite", "positions")
    scene = arap_gs.load_splats(path, drop_nonfinite=True)
    assert len(scene) == 0


def test_writer_refuses_what_spz_cannot_hold_and_leaves_nothing(tmp_path):
    scene = known_scene()
    scene.means = np.array([[np.inf, 0, 0]])
    with pytest.raises(ValueError, match="non-finite position"):
        arap_gs.save_splats(scene, tmp_path / "a.spz")
    scene.means = np.array([[1e7, 0, 0]])
    with pytest.raises(ValueError, match="24-bit fixed point"):
        arap_gs.save_splats(scene, tmp_path / "b.spz")
    assert list(tmp_path.iterdir()) == []


def test_large_coordinates_keep_their_place_with_fewer_fractional_bits(tmp_path):
    scene = known_scene()
    scene.means = np.array([[3000.0, -100.5, 7.25]])
    arap_gs.save_splats(scene, tmp_path / "a.spz")
    back = arap_gs.load_splats(tmp_path / "a.spz")
    np.testing.assert_allclose(back.means, scene.means, atol=2.0 ** -11)  # 11 fractional bits: half a step


def test_detection_is_by_content(tmp_path):
    arap_gs.save_splats(known_scene(), tmp_path / "a.spz", spz_version=3)
    arap_gs.save_splats(known_scene(), tmp_path / "b.spz")
    (tmp_path / "a.spz").rename(tmp_path / "gzipped.bin")
    (tmp_path / "b.spz").rename(tmp_path / "ngsp.ply")
    assert arap_gs.splat_format(tmp_path / "gzipped.bin") == "spz"
    assert arap_gs.splat_format(tmp_path / "ngsp.ply") == "spz"
    assert len(arap_gs.load_splats(tmp_path / "ngsp.ply")) == 1
