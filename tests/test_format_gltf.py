"""glTF 2.0 splats (KHR_gaussian_splatting): exact round trips for float storage, the axes and
attribute layout checked by an independent parser (tests/gltf_files.py), node transforms and
several primitives, quantised rotations against their bound, splat-transform's GLB read against
the PLY it came from, and hostile files (one line naming the file each).
"""

import json
import math
import struct

import numpy as np
import pytest

from arap_gs.scene import load_splats, save_splats, scene_from_arrays, splat_format
import gltf_files as gf
import splat_transform
from conftest import data_file
from gltf_files import EXT, Builder, sh_colour, sh_name

FLIP = np.array([-1.0, -1.0, 1.0])  # the engine's RDF <-> glTF's LUF (the 180-degree turn about z)
ULP = 2.0 ** -24  # float32's relative rounding


def random_scene(n=500, degree=3, seed=0):
    rng = np.random.default_rng(seed)
    q = rng.normal(size=(n, 4)).astype(np.float32)
    q /= np.linalg.norm(q, axis=1, keepdims=True)
    m = (degree + 1) ** 2 - 1
    return scene_from_arrays(rng.normal(size=(n, 3)).astype(np.float32) * 3, rng.normal(size=(n, 3)).astype(np.float32),
                             rng.normal(size=n).astype(np.float32) * 3, rng.uniform(-7, 1, size=(n, 3)).astype(np.float32),
                             q, f_rest=rng.normal(size=(n, 3 * m)).astype(np.float32) if m else None)


def matrices(q_wxyz):
    q = np.asarray(q_wxyz, np.float64)
    q = q / np.linalg.norm(q, axis=1, keepdims=True)
    w, x, y, z = q.T
    return np.stack([np.stack([1 - 2 * (y * y + z * z), 2 * (x * y - w * z), 2 * (x * z + w * y)], -1),
                     np.stack([2 * (x * y + w * z), 1 - 2 * (x * x + z * z), 2 * (y * z - w * x)], -1),
                     np.stack([2 * (x * z - w * y), 2 * (y * z + w * x), 1 - 2 * (x * x + y * y)], -1)], 1)


def covariances(scene_like):
    r = matrices(scene_like.rotations)
    s = np.exp(np.asarray(scene_like.log_scales, np.float64))
    rs = r * s[:, None, :]
    return rs @ rs.transpose(0, 2, 1)


def sigmoid(x):
    return 1.0 / (1.0 + np.exp(-np.asarray(x, np.float64)))


@pytest.mark.parametrize("name", ["scene.glb", "scene.gltf"])
def test_float_round_trip_is_exact(tmp_path, name):
    scene = random_scene()
    path = tmp_path / name
    save_splats(scene, path)
    assert splat_format(path) == "gltf"
    back, info = load_splats(path, return_info=True)
    assert info["detail"].startswith(name.split(".")[1])
    assert back.sh_degree == 3 and len(back) == len(scene)
    for attribute in ("means", "rotations", "f_dc", "f_rest"):  # sign changes only: bit for bit
        assert np.array_equal(getattr(back, attribute), getattr(scene, attribute)), attribute
    # Scale and opacity are stored linear: exp / sigmoid and back, each rounded once to float32.
    ls = np.asarray(scene.log_scales, np.float64)
    assert np.all(np.abs(back.log_scales - ls) <= 1.01 * ULP + np.abs(ls) * ULP)
    o = sigmoid(scene.opacity)
    assert np.all(np.abs(sigmoid(back.opacity) - o) <= 2 * ULP * o + 1e-12)
    # And a file read by ours is written back with the same values (scales within their rounding).
    again = tmp_path / ("again." + name.split(".")[1])
    save_splats(back, again)
    _, first = gf.read_file(path)
    _, second = gf.read_file(again)
    for semantic in first:
        if semantic not in (f"{EXT}:SCALE", f"{EXT}:OPACITY"):
            assert np.array_equal(first[semantic], second[semantic]), semantic
    s1, s2 = first[f"{EXT}:SCALE"].astype(np.float64), second[f"{EXT}:SCALE"]
    assert np.all(np.abs(s2 - s1) <= s1 * ULP * (np.abs(np.log(s1)) + 2.01))


def test_layout_and_axes_independently_read(tmp_path):
    scene = random_scene(n=300)
    path = save_path = tmp_path / "a.glb"
    save_splats(scene, save_path)
    doc, att = gf.read_file(path)
    primitive = doc["meshes"][0]["primitives"][0]
    assert primitive["mode"] == 0
    assert primitive["extensions"][EXT]["kernel"] == "ellipse"
    assert doc["extensionsUsed"] == [EXT]
    means = np.asarray(scene.means, np.float64)
    assert np.array_equal(att["POSITION"], (means * FLIP).astype(np.float32))
    pos_acc = doc["accessors"][primitive["attributes"]["POSITION"]]
    assert np.allclose(pos_acc["min"], att["POSITION"].min(0)) and np.allclose(pos_acc["max"], att["POSITION"].max(0))
    # Covariance in glTF's frame is F Sigma F, from glTF's (x, y, z, w) quaternion and linear scales.
    q = att[f"{EXT}:ROTATION"].astype(np.float64)
    glb = type("S", (), {"rotations": q[:, [3, 0, 1, 2]], "log_scales": np.log(att[f"{EXT}:SCALE"].astype(np.float64))})
    F = np.diag(FLIP)
    assert np.allclose(covariances(glb), F @ covariances(scene) @ F, rtol=1e-5, atol=1e-12)
    assert np.allclose(np.linalg.norm(q, axis=1), 1, atol=1e-6)
    assert np.allclose(att[f"{EXT}:OPACITY"][:, 0], sigmoid(scene.opacity), rtol=1e-6)
    assert np.array_equal(att[sh_name(0, 0)], scene.f_dc)
    # SH follow the axes: the colour seen along F d in glTF equals the colour along d in the scene.
    rest = np.column_stack([att[sh_name(l, n)] for l in (1, 2, 3) for n in range(2 * l + 1)])  # (N, 45) coef-major
    gl_rest = rest.reshape(len(scene), 15, 3).transpose(0, 2, 1).reshape(len(scene), 45)
    d = np.random.default_rng(1).normal(size=(len(scene), 3))
    d /= np.linalg.norm(d, axis=1, keepdims=True)
    assert np.allclose(sh_colour(gl_rest, 3, d * FLIP), sh_colour(scene.f_rest, 3, d), atol=1e-5)
    # COLOR_0: the fallback colour, linear, alpha the opacity.
    colour = att["COLOR_0"].astype(np.float64) / 255
    srgb = np.clip(0.5 + 0.28209479177387814 * np.asarray(scene.f_dc, np.float64), 0, 1)
    linear = np.where(srgb <= 0.04045, srgb / 12.92, ((srgb + 0.055) / 1.055) ** 2.4)
    assert np.all(np.abs(colour[:, :3] - linear) <= 0.5 / 255 + 1e-9)
    assert np.all(np.abs(colour[:, 3] - sigmoid(scene.opacity)) <= 0.5 / 255 + 1e-9)


def _rotation_about(axis, angle):
    axis = np.asarray(axis, np.float64) / np.linalg.norm(axis)
    k = np.array([[0, -axis[2], axis[1]], [axis[2], 0, -axis[0]], [-axis[1], axis[0], 0]])
    return np.eye(3) + math.sin(angle) * k + (1 - math.cos(angle)) * k @ k


def _gltf_splats(n, degree, seed):
    rng = np.random.default_rng(seed)
    q = rng.normal(size=(n, 4))
    q /= np.linalg.norm(q, axis=1, keepdims=True)
    return dict(means=rng.normal(size=(n, 3)), quats_xyzw=q, scales=rng.uniform(0.01, 0.5, size=(n, 3)),
                opacity=rng.uniform(0.05, 0.95, size=n), sh0=rng.normal(size=(n, 3)),
                sh_rest=[[rng.normal(size=(n, 3)) * 0.3 for _ in range(2 * l + 1)] for l in range(1, degree + 1)])


def _expected_scene(splats, world):
    """The engine's scene for glTF splats placed by `world` (4x4), computed in numpy."""
    a, t = world[:3, :3], world[:3, 3]
    means = splats["means"] @ a.T + t
    q = splats["quats_xyzw"]
    local = type("S", (), {"rotations": q[:, [3, 0, 1, 2]], "log_scales": np.log(splats["scales"])})
    cov = a @ covariances(local) @ a.T
    F = np.diag(FLIP)
    return means * FLIP, F @ cov @ F


def test_node_transforms_move_means_covariances_and_sh(tmp_path):
    splats = _gltf_splats(64, 2, seed=3)
    b = Builder()
    mesh = b.splat_mesh(**splats)
    r = _rotation_about([1, 2, 0.5], 0.7)
    w, x, y, z = (lambda m: (lambda qw: (qw, (m[2, 1] - m[1, 2]) / (4 * qw), (m[0, 2] - m[2, 0]) / (4 * qw),
                                         (m[1, 0] - m[0, 1]) / (4 * qw)))(math.sqrt(1 + np.trace(m)) / 2))(r)
    child = b.node(root=False, mesh=mesh, translation=[0.5, -1, 2], rotation=[x, y, z, w], scale=[2, 2, 2])
    b.node(children=[child], matrix=[1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1, 0, 3, 0, 0, 1])
    path = b.glb(tmp_path / "nodes.glb")
    scene = load_splats(path)
    world = np.eye(4)
    world[:3, 3] = [3, 0, 0]
    local = np.eye(4)
    local[:3, :3] = r * 2
    local[:3, 3] = [0.5, -1, 2]
    means, cov = _expected_scene(splats, world @ local)
    assert np.allclose(scene.means, means, atol=1e-5)
    assert np.allclose(covariances(scene), cov, rtol=1e-4, atol=1e-9)
    # SH rotate with the node: colour'(R d) = colour(d), in glTF's frame, then flipped.
    d = np.random.default_rng(4).normal(size=(64, 3))
    d /= np.linalg.norm(d, axis=1, keepdims=True)
    gl_rest = np.column_stack([c for band in splats["sh_rest"] for c in band]).reshape(64, 8, 3)
    gl_rest = gl_rest.transpose(0, 2, 1).reshape(64, 24)
    assert np.allclose(sh_colour(scene.f_rest, 2, (d @ r.T) * FLIP), sh_colour(gl_rest, 2, d), atol=1e-4)
    assert np.allclose(sigmoid(scene.opacity), splats["opacity"], rtol=1e-6)


def test_non_uniform_node_scale_maps_covariances(tmp_path):
    splats = _gltf_splats(50, 1, seed=10)
    b = Builder()
    b.node(mesh=b.splat_mesh(**splats), scale=[1, 2, 0.5], rotation=[0, 0, math.sin(0.3), math.cos(0.3)])
    scene = load_splats(b.glb(tmp_path / "stretched.glb"))
    world = np.eye(4)
    world[:3, :3] = _rotation_about([0, 0, 1], 0.6) @ np.diag([1, 2, 0.5])
    means, cov = _expected_scene(splats, world)
    assert np.allclose(scene.means, means, atol=1e-5)
    assert np.allclose(covariances(scene), cov, rtol=1e-4, atol=1e-9)


def test_several_primitives_join_into_one_scene(tmp_path):
    a, c = _gltf_splats(10, 0, seed=5), _gltf_splats(7, 1, seed=6)
    b = Builder()
    b.node(mesh=b.splat_mesh(**a))
    b.node(mesh=b.splat_mesh(**c), translation=[1, 2, 3])
    b.node(mesh=0, translation=[0, 0, -4])  # the same mesh placed twice: read twice
    scene, info = load_splats(b.gltf(tmp_path / "many.gltf"), return_info=True)
    assert "3 splat primitives" in info["detail"]
    assert len(scene) == 27 and scene.sh_degree == 1
    rest = np.asarray(scene.f_rest).reshape(27, 3, 3)
    assert np.all(rest[:10] == 0) and np.all(rest[17:] == 0) and np.any(rest[10:17] != 0)
    assert np.allclose(scene.means[:10], a["means"] * FLIP, atol=1e-6)
    assert np.allclose(scene.means[10:17], (c["means"] + [1, 2, 3]) * FLIP, atol=1e-6)
    assert np.allclose(scene.means[17:], (a["means"] + [0, 0, -4]) * FLIP, atol=1e-6)


def test_a_linear_colour_space_is_named_in_the_detail(tmp_path):
    b = Builder()
    b.node(mesh=b.splat_mesh(**_gltf_splats(5, 0, seed=13)))
    b.doc["meshes"][0]["primitives"][0]["extensions"][EXT]["colorSpace"] = "lin_rec709_display"
    _, info = load_splats(b.glb(tmp_path / "linear.glb"), return_info=True)
    assert "colorSpace lin_rec709_display (the coefficients are kept as stored" in info["detail"]


def test_data_uri_and_quantised_attributes(tmp_path):
    splats = _gltf_splats(20, 0, seed=7)
    b = Builder()
    q = splats.pop("quats_xyzw")
    mesh = b.splat_mesh(quats_xyzw=q, **splats)
    attributes = b.doc["meshes"][mesh]["primitives"][0]["attributes"]
    attributes[f"{EXT}:ROTATION"] = b.accessor(np.round(q * 127), component=5120, normalized=True)
    attributes[f"{EXT}:OPACITY"] = b.accessor(np.round(splats["opacity"] * 65535), component=5123, normalized=True)
    b.node(mesh=mesh)
    scene = load_splats(b.gltf(tmp_path / "inline.gltf", data_uri=True))
    stored = np.maximum(np.round(q * 127) / 127, -1)
    expected = type("S", (), {"rotations": stored[:, [3, 0, 1, 2]] * [1, -1, -1, 1],
                              "log_scales": np.log(splats["scales"])})
    assert np.allclose(covariances(scene), covariances(expected), rtol=1e-5, atol=1e-12)
    assert np.allclose(sigmoid(scene.opacity), np.round(splats["opacity"] * 65535) / 65535, atol=1e-6)


def test_short_rotations_within_their_bound(tmp_path):
    scene = random_scene(n=2000, degree=0, seed=8)
    path = tmp_path / "short.glb"
    save_splats(scene, path, gltf_rotation="short")
    doc, att = gf.read_file(path)
    assert doc["accessors"][doc["meshes"][0]["primitives"][0]["attributes"][f"{EXT}:ROTATION"]]["componentType"] == 5122
    back = load_splats(path)
    # Each component within 0.5/32767, so |dq| <= sqrt(4) * 0.5/32767, and the rotation angle
    # 4 * asin(|dq| / 2) within 2 |dq| (after the reader's renormalisation, twice that at most).
    qa = np.asarray(scene.rotations, np.float64)
    qa /= np.linalg.norm(qa, axis=1, keepdims=True)
    qb = np.asarray(back.rotations, np.float64)
    qb /= np.linalg.norm(qb, axis=1, keepdims=True)
    qb *= np.sign(np.sum(qa * qb, axis=1))[:, None]
    angle = 4 * np.arcsin(np.minimum(np.linalg.norm(qa - qb, axis=1) / 2, 1))
    assert angle.max() <= 2 * 2 * (2 * 0.5 / 32767) + 1e-7
    assert angle.max() > 0  # quantised, not floats


def test_splat_transform_glb_reads_as_its_ply(tmp_path):
    source = data_file("fruit_drops/fruit_drops_minimal.ply")  # SH degree 3
    out = tmp_path / "st.glb"
    splat_transform.convert(source, out)
    ply = load_splats(source)
    glb, info = load_splats(out, return_info=True)
    assert info["format"] == "gltf" and glb.sh_degree == 3 and len(glb) == len(ply)
    assert np.array_equal(glb.means, ply.means)
    assert np.array_equal(glb.f_dc, ply.f_dc)
    # splat-transform turns quaternions by left-multiplying (another quaternion of the same
    # covariance: the ellipsoid is symmetric under the half turn): compare covariances.
    assert np.allclose(covariances(glb), covariances(ply), rtol=1e-5, atol=1e-12)
    assert np.allclose(glb.log_scales, ply.log_scales, atol=2e-6)
    assert np.allclose(sigmoid(glb.opacity), sigmoid(ply.opacity), atol=1e-7)
    assert np.allclose(glb.f_rest, ply.f_rest, atol=1e-5)


# ---------------------------------------------------------------------------------------------------------
# Hostile files: each refused with one line that names the file.

def _base():
    b = Builder()
    b.node(mesh=b.splat_mesh(**_gltf_splats(8, 1, seed=9)))
    return b


def _edit(change):
    def make(tmp_path):
        b = _base()
        doc = json.loads(json.dumps(b.doc))
        binary = bytes(b.binary)
        doc["buffers"] = [{"byteLength": len(binary)}]
        doc, binary = change(doc, binary) or (doc, binary)
        return b.glb(tmp_path / "bad.glb", doc=doc, binary=binary)
    return make


def _set(path, value):
    def change(doc, binary):
        target = doc
        for key in path[:-1]:
            target = target[key]
        target[path[-1]] = value
        return doc, binary
    return change


def _gltf_with_uri(uri):
    def make(tmp_path):
        b = _base()
        path = b.gltf(tmp_path / "bad.gltf")
        doc = json.loads(path.read_text())
        doc["buffers"][0]["uri"] = uri
        path.write_text(json.dumps(doc))
        return path
    return make


def _raw(data):
    def make(tmp_path):
        path = tmp_path / "bad.glb"
        path.write_bytes(data)
        return path
    return make


def _nested(tmp_path):
    path = tmp_path / "deep.gltf"
    path.write_text('{"asset": {"version": "2.0"}, "extras": ' + "[" * 100000 + "]" * 100000 + "}")
    return path


def _nan(doc, binary):
    binary = bytearray(binary)
    binary[0:4] = struct.pack("<f", float("nan"))  # POSITION[0].x
    return doc, bytes(binary)


HOSTILE = {
    "accessor past its view": (_set(["accessors", 0, "count"], 9), "ends at byte"),
    "accessor offset past its view": (_set(["accessors", 0, "byteOffset"], 4096), "ends at byte"),
    "view past its buffer": (_set(["bufferViews", 0, "byteLength"], 10 ** 9), "which holds"),
    "buffer longer than the data": (_set(["buffers", 0, "byteLength"], 10 ** 12), "only"),
    "counts disagree": (_set(["accessors", 1, "count"], 4), "but POSITION has"),
    "stride shorter than an element": (_set(["bufferViews", 0, "byteStride"], 4), "less than one element"),
    "stride not a multiple of 4": (_set(["bufferViews", 0, "byteStride"], 13), "not a multiple of 4"),
    "huge stride": (_set(["bufferViews", 0, "byteStride"], 10 ** 9), "byteStride"),
    "huge count": (_set(["accessors", 0, "count"], 2 ** 62), "accessors[0].count"),
    "negative offset": (_set(["bufferViews", 0, "byteOffset"], -8), "byteOffset"),
    "wrong accessor type": (_set(["accessors", 0, "type"], "VEC2"), "must be VEC3"),
    "integer SH": (_set(["accessors", 4, "componentType"], 5121), "stored as unsigned byte"),
    "missing attribute": (lambda d, b: (d["meshes"][0]["primitives"][0]["attributes"].pop(f"{EXT}:SCALE"), (d, b))[1],
                          "has no KHR_gaussian_splatting:SCALE"),
    "partial SH degree": (lambda d, b: (d["meshes"][0]["primitives"][0]["attributes"].pop(sh_name(1, 2)), (d, b))[1],
                          "of the 3 coefficients of SH degree 1"),
    "not POINTS": (_set(["meshes", 0, "primitives", 0, "mode"], 4), "must be POINTS"),
    "accessor index out of range": (_set(["meshes", 0, "primitives", 0, "attributes", "POSITION"], 99), "accessors[99]"),
    "node cycle": (lambda d, b: (d["nodes"].append({"children": [1]}), d["nodes"][0].update(children=[1]),
                                 d["nodes"].__setitem__(1, {"children": [0]}), (d, b))[-1], "reached twice"),
    "unknown required extension": (_set(["extensionsRequired"], ["EXT_meshopt_compression"]), "EXT_meshopt_compression"),
    "NaN position": (_nan, "NaN"),
    "non-finite node matrix": (_set(["nodes", 0, "translation"], [0, 1e400, 0]), "not valid JSON"),
    "mirroring node": (_set(["nodes", 0, "scale"], [-1, 1, 1]), "mirrors"),
    "no splat primitive": (lambda d, b: (d["meshes"][0]["primitives"][0].pop("extensions"), (d, b))[1],
                           "no KHR_gaussian_splatting primitive"),
}


@pytest.mark.parametrize("case", sorted(HOSTILE))
def test_hostile_glb(tmp_path, case):
    change, message = HOSTILE[case]
    path = _edit(change)(tmp_path)
    with pytest.raises(ValueError) as error:
        load_splats(path)
    text = str(error.value)
    assert str(path) in text and message in text and "\n" not in text, text


@pytest.mark.parametrize("make, message", [
    (_gltf_with_uri("../outside.bin"), "climbs out"),
    (_gltf_with_uri("/etc/passwd"), "absolute path"),
    (_gltf_with_uri("file:///etc/passwd"), "names a scheme"),
    (_gltf_with_uri("sub/%2E%2E/%2E%2E/x.bin"), "climbs out"),
    (_gltf_with_uri("data:application/octet-stream,rawbytes"), "not base64"),
    (_gltf_with_uri("data:application/octet-stream;base64,AAA*AAAA"), "not base64"),
    (_gltf_with_uri("missing.bin"), "not found"),
    (_raw(b"glTF" + struct.pack("<II", 2, 1 << 31)), "truncated"),
    (_raw(b"glTF" + struct.pack("<IIII", 2, 28, 10 ** 6, 0x4E4F534A) + b"{}  "), "truncated"),
    (_raw(b"glTF" + struct.pack("<II", 1, 12)), "version 1"),
    (_nested, "deep"),
], ids=["dotdot", "absolute", "scheme", "encoded-dotdot", "data-not-base64", "bad-base64", "missing-bin",
        "glb-length", "json-chunk-length", "glb-version", "nesting"])
def test_hostile_files(tmp_path, make, message):
    path = make(tmp_path)
    with pytest.raises(ValueError) as error:
        load_splats(path)
    text = str(error.value)
    assert str(path) in text and message in text and "\n" not in text, text


def test_write_refuses_what_gltf_cannot_hold(tmp_path):
    empty = scene_from_arrays(np.zeros((0, 3), np.float32), np.zeros((0, 3), np.float32), np.zeros(0, np.float32),
                              np.zeros((0, 3), np.float32), np.zeros((0, 4), np.float32))
    with pytest.raises(ValueError, match="0 splats"):
        save_splats(empty, tmp_path / "empty.glb")
    assert not list(tmp_path.iterdir())


def test_cli_convert_and_info_take_gltf(tmp_path):
    from test_cli import run_cli

    source = data_file("playbot/playbot_lod5.ply")
    out = tmp_path / "p.gltf"
    report = json.loads(run_cli("convert", source, out, "--gltf-rotation", "short", "-q").stdout)
    assert report["output"]["format"] == "gltf" and (tmp_path / "p.bin").exists()
    info = json.loads(run_cli("info", out).stdout)
    assert info["count"] == 3000 and info["sh_degree"] == 2
    back = tmp_path / "back.ply"
    run_cli("convert", out, back, "-q")
    assert np.array_equal(load_splats(back).means, load_splats(source).means)


def _spz_gltf(tmp_path, spz_bytes, count, translation=None):
    """A .glb whose one primitive is KHR_gaussian_splatting_compression_spz_2: the SPZ blob in a buffer
    view, the attributes' accessors without one (count only), as the draft's example."""
    b = Builder()
    b.binary += spz_bytes
    b.doc["bufferViews"].append({"buffer": 0, "byteLength": len(spz_bytes)})
    b.doc["extensionsUsed"].append(SPZ_EXT)
    b.doc["extensionsRequired"] = [SPZ_EXT]
    names = {"POSITION": "VEC3", f"{EXT}:ROTATION": "VEC4", f"{EXT}:SCALE": "VEC3", f"{EXT}:OPACITY": "SCALAR",
             sh_name(0, 0): "VEC3"}
    attributes = {}
    for name, kind in names.items():
        b.doc["accessors"].append({"componentType": 5126, "count": count, "type": kind})
        attributes[name] = len(b.doc["accessors"]) - 1
    b.doc["meshes"].append({"primitives": [{"attributes": attributes, "mode": 0, "extensions": {EXT: {
        "kernel": "ellipse", "colorSpace": "srgb_rec709_display", "extensions": {SPZ_EXT: {"bufferView": 0}}}}}]})
    b.node(mesh=0, **({"translation": translation} if translation else {}))
    return b.glb(tmp_path / "spz.glb")


SPZ_EXT = "KHR_gaussian_splatting_compression_spz_2"


@pytest.mark.parametrize("version", [3, 4])
def test_spz_compressed_primitive_reads_as_its_spz(tmp_path, version):
    scene = load_splats(data_file("fruit_drops/fruit_drops_minimal.ply"))
    spz = tmp_path / "s.spz"
    save_splats(scene, spz, spz_version=version)
    expected = load_splats(spz)
    got, info = load_splats(_spz_gltf(tmp_path, spz.read_bytes(), len(scene)), return_info=True)
    assert SPZ_EXT in info["detail"]
    for attribute in ("means", "rotations", "f_dc", "f_rest", "opacity", "log_scales"):  # sign flips only
        assert np.array_equal(getattr(got, attribute), getattr(expected, attribute)), attribute
    # Its node moves it in glTF's axes.
    moved = load_splats(_spz_gltf(tmp_path, spz.read_bytes(), len(scene), translation=[1, 2, 3]))
    assert np.allclose(moved.means, np.asarray(expected.means) + np.array([1, 2, 3]) * FLIP, atol=1e-5)
    # The accessors' count must be the blob's.
    with pytest.raises(ValueError, match="but the SPZ data holds"):
        load_splats(_spz_gltf(tmp_path, spz.read_bytes(), len(scene) + 1))
    with pytest.raises(ValueError, match=r"spz.glb: meshes\[0\].primitives\[0\]'s SPZ data"):
        load_splats(_spz_gltf(tmp_path, spz.read_bytes()[:-100], len(scene)))


@pytest.mark.parametrize("suffix", [".glb", ".gltf"])
def test_spz_compressed_write_reads_back_within_spz_bounds(tmp_path, suffix):
    from test_format_spz import F_DC, F_DC_RANGE, LOG_SCALE, LOG_SCALE_RANGE, OPACITY, POSITION, SH1, SH_REST
    from scene_compare import differences

    scene = load_splats(data_file("fruit_drops/fruit_drops_minimal.ply"))
    path = tmp_path / ("c" + suffix)
    save_splats(scene, path, gltf_compression="spz")
    doc, _ = (json.loads((tmp_path / "c.gltf").read_text()), None) if suffix == ".gltf" else gf.split_glb(path.read_bytes())
    assert doc["extensionsRequired"] == [SPZ_EXT]
    blob_view = doc["meshes"][0]["primitives"][0]["extensions"][EXT]["extensions"][SPZ_EXT]["bufferView"]
    assert all("bufferView" not in a for a in doc["accessors"]) and blob_view == 0
    back, info = load_splats(path, return_info=True)
    assert SPZ_EXT in info["detail"] and back.sh_degree == 3
    d = differences(scene, back)
    assert d["position"] <= POSITION and d["opacity"] <= OPACITY
    # Log-scale and colour within their bounds inside the ranges SPZ holds (clamped outside).
    assert np.abs(back.log_scales - np.clip(scene.log_scales, *LOG_SCALE_RANGE)).max() <= LOG_SCALE
    assert np.abs(back.f_dc - np.clip(scene.f_dc, *F_DC_RANGE)).max() <= F_DC
    # v2 stores x, y, z of the w >= 0 quaternion in a byte each (within 1/255: |dv| <= sqrt(3)/255) and
    # recomputes w = sqrt(1 - |v|^2): |dw| = ||v'|^2 - |v|^2| / (w + w') <= (2|dv| + |dv|^2) / w. So each
    # rotation is within 4 asin(|dq| / 2), |dq| = sqrt(|dv|^2 + dw^2): loose as w -> 0, as v2 is.
    from scene_compare import rotation_angle_between, unit_quaternions
    q = unit_quaternions(scene.rotations)
    w = np.abs(q[:, 0])
    dv = math.sqrt(3) / 255
    dq = np.sqrt(dv ** 2 + np.minimum((2 * dv + dv ** 2) / np.maximum(w, 1e-12), 2) ** 2)
    bound = 4 * np.arcsin(np.minimum(dq / 2, 1)) + 1e-5
    assert np.all(rotation_angle_between(scene.rotations, back.rotations) <= bound)
    rest = np.abs(np.asarray(back.f_rest).reshape(-1, 3, 15) - np.asarray(scene.f_rest).reshape(-1, 3, 15))
    clipped = np.abs(np.asarray(scene.f_rest).reshape(-1, 3, 15)) > 0.99
    assert rest[:, :, :3][~clipped[:, :, :3]].max() <= SH1 and rest[:, :, 3:][~clipped[:, :, 3:]].max() <= SH_REST
    # The SPZ blob is an ordinary SPZ v2 file: it reads as one.
    blob = tmp_path / "blob.spz"
    if suffix == ".glb":
        _, binary = gf.split_glb(path.read_bytes())
        blob.write_bytes(binary[:doc["bufferViews"][0]["byteLength"]])
    else:
        blob.write_bytes((tmp_path / "c.bin").read_bytes())
    alone, spz_info = load_splats(blob, return_info=True)
    assert spz_info["detail"].startswith("spz v2")
    assert np.array_equal(alone.means, back.means) and np.array_equal(alone.f_rest, back.f_rest)
    # ... and splat-transform (Niantic's own SPZ library inside) reads the v2 blob as ours does.
    from test_format_spz import read_ply_raw
    theirs = tmp_path / "theirs.ply"
    splat_transform.convert(blob, theirs)
    t = read_ply_raw(theirs)
    assert np.allclose(t.means, alone.means, atol=1e-6) and np.allclose(t.f_rest, alone.f_rest, atol=1e-6)
    assert np.all(rotation_angle_between(t.rotations, alone.rotations) <= 1e-5)


def test_cli_deform_reads_and_writes_gltf(tmp_path):
    from test_cli import run_cli, write_inputs

    write_inputs(tmp_path)
    save_splats(load_splats(tmp_path / "bar.ply"), tmp_path / "bar.glb")
    run_cli("deform", tmp_path / "bar.ply", "--recipe", tmp_path / "edit.json", "-o", tmp_path / "out.ply", "-q")
    run_cli("deform", tmp_path / "bar.glb", "--recipe", tmp_path / "edit.json", "-o", tmp_path / "out.glb", "-q")
    from_ply, from_glb = load_splats(tmp_path / "out.ply"), load_splats(tmp_path / "out.glb")
    assert np.allclose(from_glb.means, from_ply.means, atol=1e-5)  # same recipe, same frame: the same edit
    assert np.abs(np.asarray(from_glb.means) - load_splats(tmp_path / "bar.glb").means).max() > 0.1  # it moved


def test_a_mesh_placed_by_many_nodes_is_refused_by_the_memory_rule(tmp_path):
    """Each placement is read as its own Gaussians: 200,000 nodes placing one 1,000-splat mesh declare
    200M Gaussians in a few MB, refused before anything that size is allocated."""
    from test_hostile_files import assert_bounded_refusal

    b = Builder()
    b.splat_mesh(**_gltf_splats(1000, 0, seed=11))
    b.doc["nodes"] = [{"mesh": 0} for _ in range(200_000)]
    b.doc["scenes"] = [{"nodes": list(range(200_000))}]
    path = b.glb(tmp_path / "placed.glb")
    assert_bounded_refusal(lambda: load_splats(path), path, contains="declares 200000000 Gaussians")


def test_glb_json_padded_with_nul_bytes_reads(tmp_path):
    b = _base()
    path = b.glb(tmp_path / "ok.glb")
    doc, binary = gf.split_glb(path.read_bytes())
    text = json.dumps(doc).encode()
    text += b"\0" * (4 + (-len(text) % 4))  # NUL bytes where the spec asks for spaces
    data = (struct.pack("<III", 0x46546C67, 2, 12 + 8 + len(text) + 8 + len(binary))
            + struct.pack("<II", len(text), 0x4E4F534A) + text + struct.pack("<II", len(binary), 0x004E4942) + binary)
    (tmp_path / "nul.glb").write_bytes(data)
    assert np.array_equal(load_splats(tmp_path / "nul.glb").means, load_splats(path).means)
