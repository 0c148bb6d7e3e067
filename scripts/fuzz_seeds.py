"""Seed corpora for the fuzz harnesses (fuzz/), written into a cache folder.

Usage: fuzz_seeds.py OUT_DIR [DATA_DIR] [MODEL_CACHE]

Writes OUT_DIR/<harness>/seeds/*: small files cut from the third-party test data
(DATA_DIR, ../shared/data: the PLY scenes to a few rows, the COLMAP model and the
camera JSON files to a few entries, as the real files start), from the ESRGAN
model.json and Real-ESRGAN .param files in MODEL_CACHE when they are there, and small generated ones that
reach the branches the real files do not (ASCII and big-endian PLY, lists, tracks
and 2D points, binary COLMAP, each recipe key, the splat formats' magic bytes).
Seeds also carry the hostile structures random mutation does not build (docs/robustness.md):
JSON nested past the engine's limit and just inside it, constant lossless WebP images that
declare millions of texels in a few bytes, SPZ v4 zstd streams of one repeated byte, LOD sets
that name one file twice, bytes that are not UTF-8 in names and keys, a .splat whose first
bytes spell a magic. Real SOG and SPZ v4 files come from the engine's own writers when the
engine is built (addon/arap_gs); without it those seeds are left out.
Nothing here goes into the repository: the seeds are made again on every run.
"""

import functools
import gzip
import io
import json
import pathlib
import struct
import sys
import tempfile
import zipfile

ROOT = pathlib.Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT / "tests"))
from splat_files import constant_sog_images, constant_webp, sog_meta  # noqa: E402  (the tests' VP8L writer)

SEPARATOR = b"\n%%arapgs-next-file%%\n"  # fuzz/fuzz_harness.hpp kFileSeparator
SCENE_NAME_BYTE = {"ply": 0, "splat": 1, "spz": 2, "sog": 3, "compressed.ply": 4}  # fuzz_scene_file.cpp
TYPE_SIZES = {"char": 1, "uchar": 1, "int8": 1, "uint8": 1, "short": 2, "ushort": 2, "int16": 2, "uint16": 2,
              "int": 4, "uint": 4, "int32": 4, "uint32": 4, "float": 4, "float32": 4, "double": 8, "float64": 8}


def ply_header(data):
    """(header lines, data offset, [(element, count, row bytes)]) of a binary PLY."""
    end = data.index(b"end_header\n") + len(b"end_header\n")
    lines = data[:end].decode("ascii").splitlines()
    elements = []
    for line in lines:
        w = line.split()
        if w and w[0] == "element":
            elements.append([w[1], int(w[2]), 0])
        elif w and w[0] == "property":
            elements[-1][2] += TYPE_SIZES[w[1]]
    return lines, end, elements


def cut_ply(data, rows):
    """The PLY with every element cut to at most `rows` rows (its header rewritten to match)."""
    lines, offset, elements = ply_header(data)
    body, out_lines, e = b"", [], 0
    for line in lines:
        w = line.split()
        if w and w[0] == "element":
            name, count, _ = elements[e]
            line = f"element {name} {min(count, rows.get(name, rows['*']))}"
            e += 1
        out_lines.append(line)
    for name, count, row in elements:
        keep = min(count, rows.get(name, rows["*"]))
        body += data[offset:offset + keep * row]
        offset += count * row
    return ("\n".join(out_lines) + "\n").encode("ascii") + body


def standard_ply(rows, degree=0, fmt="binary_little_endian", normals=False, extra=None):
    names = ["x", "y", "z"] + (["nx", "ny", "nz"] if normals else []) + ["f_dc_0", "f_dc_1", "f_dc_2"]
    names += [f"f_rest_{i}" for i in range((0, 9, 24, 45)[degree])]
    names += ["opacity", "scale_0", "scale_1", "scale_2", "rot_0", "rot_1", "rot_2", "rot_3"]
    header = ["ply", f"format {fmt} 1.0", "comment generated seed", f"element vertex {rows}"]
    header += [f"property float {n}" for n in names]
    if extra:
        header.append(f"property {extra} extra_value")
    header.append("end_header")
    values = [[0.1 * (i + 1) + 0.01 * j for j in range(len(names))] for i in range(rows)]
    head = ("\n".join(header) + "\n").encode("ascii")
    if fmt == "ascii":
        text = "".join(" ".join(f"{v:g}" for v in row) + (" 7" if extra else "") + "\n" for row in values)
        return head + text.encode("ascii")
    order = "<" if fmt == "binary_little_endian" else ">"
    body = b""
    for row in values:
        body += struct.pack(order + "f" * len(row), *row)
        if extra:
            body += struct.pack(order + {"uchar": "B", "int": "i", "double": "d"}[extra], 7)
    return head + body


def ply_seeds(data_dir):
    seeds = {}
    for path in sorted(data_dir.glob("*/*.ply")):
        raw = path.read_bytes()
        seeds[path.stem + ".ply"] = cut_ply(raw, {"chunk": 1, "vertex": 256, "*": 4} if "compressed" in path.name
                                            else {"*": 4})
    seeds["ascii.ply"] = standard_ply(3, fmt="ascii", extra="uchar")
    seeds["big_endian_sh1.ply"] = standard_ply(2, degree=1, fmt="binary_big_endian", normals=True)
    seeds["sh3_extra.ply"] = standard_ply(2, degree=3, extra="double")
    seeds["empty.ply"] = standard_ply(0)
    seeds["list_face.ply"] = (b"ply\nformat ascii 1.0\nelement vertex 0\nproperty float x\n"
                              b"element face 1\nproperty list uchar int vertex_indices\nend_header\n3 0 1 2\n")
    return seeds


def spz_payload(points, degree, version):
    header = struct.pack("<IIIBBBB", 0x5053474E, version, points, degree, 12, 0, 0)
    per_point = 9 + 1 + 3 + 3 + (4 if version >= 3 else 3) + 3 * (0, 3, 8, 15)[degree]
    return header + bytes((7 * i) % 251 for i in range(points * per_point))


def scene_seeds(data_dir):
    seeds = {}
    for name, raw in ply_seeds(data_dir).items():
        kind = "compressed.ply" if b"element chunk" in raw[:4096] else "ply"
        seeds[name] = bytes([SCENE_NAME_BYTE[kind]]) + raw
    seeds["four.splat"] = bytes([SCENE_NAME_BYTE["splat"]]) + b"".join(
        struct.pack("<3f3f4B4B", i, -i, 0.5 * i, 0.1, 0.2, 0.3, 200, 100, 50, 255, 128, 255, 128, 128)
        for i in range(4))
    for version in (1, 2, 3):
        seeds[f"v{version}.spz"] = bytes([SCENE_NAME_BYTE["spz"]]) + gzip.compress(spz_payload(3, 1, version))
    # SPZ v4: "NGSP" header followed by zstd streams; a zstd frame's magic starts the body.
    seeds["v4.spz"] = bytes([SCENE_NAME_BYTE["spz"]]) + struct.pack("<IIIBBBB", 0x5053474E, 4, 3, 0, 12, 0, 0) + \
        b"\x28\xb5\x2f\xfd" + bytes(16)
    meta = {"version": 2, "count": 2, "means": {"mins": [0, 0, 0], "maxs": [1, 1, 1], "files": ["means_l.webp",
                                                                                              "means_u.webp"]},
            "scales": {"codebook": [0.0] * 256, "files": ["scales.webp"]}, "quats": {"files": ["quats.webp"]},
            "sh0": {"codebook": [0.0] * 256, "files": ["sh0.webp"]}}
    buffer = io.BytesIO()
    with zipfile.ZipFile(buffer, "w", zipfile.ZIP_DEFLATED) as z:
        z.writestr("meta.json", json.dumps(meta))
        z.writestr("means_l.webp", b"RIFF\x1a\x00\x00\x00WEBPVP8L\x0d\x00\x00\x00\x2f\x01\x00\x00\x00")
    seeds["meta.sog"] = bytes([SCENE_NAME_BYTE["sog"]]) + buffer.getvalue()
    sog = bytes([SCENE_NAME_BYTE["sog"]])
    seeds["constant.sog"] = sog + zip_of({"meta.json": json.dumps(sog_meta(16)), **constant_sog_images(4, 4)})
    seeds["bomb.sog"] = sog + zip_of({"meta.json": json.dumps(sog_meta(30_030_400)),
                                      **{n: constant_webp(5480, 5480, (1, 2, 3, 252)) for n in constant_sog_images(4, 4)}})
    seeds["deep-version.sog"] = sog + zip_of({"meta.json": json.dumps(sog_meta(16)).replace(
        '"version": 2', '"version": ' + "[" * 300 + "]" * 300), **constant_sog_images(4, 4)})
    seeds["not-utf8-entry.sog"] = sog + zip_of({"meta.json": json.dumps(sog_meta(16)), **constant_sog_images(4, 4)},
                                               rename={"sh0.webp": b"sh0\xff.webp"})
    seeds["v4-real.spz"] = bytes([SCENE_NAME_BYTE["spz"]]) + spz_v4(5, 1, fill=None)
    seeds["v4-bomb.spz"] = bytes([SCENE_NAME_BYTE["spz"]]) + spz_v4(2_000_000, 3, fill=0)
    seeds["magic-gzip.splat"] = bytes([SCENE_NAME_BYTE["splat"]]) + b"\x1f\x8b\x08\x00" + seeds["four.splat"][5:]
    seeds["magic-ngsp.splat"] = bytes([SCENE_NAME_BYTE["splat"]]) + b"NGSP" + seeds["four.splat"][5:]
    seeds.update(engine_scene_seeds())
    return seeds


def zip_of(files, rename=None):
    """A stored zip of {name: bytes or str}; ``rename`` swaps names for raw bytes (not UTF-8) afterwards."""
    buffer = io.BytesIO()
    placeholders = {}
    with zipfile.ZipFile(buffer, "w", zipfile.ZIP_STORED) as z:
        for name, data in files.items():
            if rename and name in rename:
                placeholder = "X" * len(rename[name])
                placeholders[placeholder.encode()] = rename[name]
                name = placeholder
            z.writestr(name, data)
    out = buffer.getvalue()
    for placeholder, raw in placeholders.items():
        out = out.replace(placeholder, raw)
    return out


def spz_v4(count, degree, fill):
    """SPZ v4 with real zstd streams: of one repeated byte (``fill``), or varied bytes (``fill=None``)."""
    import zstandard

    sizes = [s for s in (9, 1, 3, 3, 4, 3 * ((degree + 1) ** 2 - 1)) if s * count]
    raw = [bytes([fill]) * (count * s) if fill is not None else bytes((31 * i + s) % 256 for i in range(count * s))
           for s in sizes]
    streams = [zstandard.ZstdCompressor(level=19).compress(r) for r in raw]
    header = struct.pack("<IIIBBBBI", 0x5053474E, 4, count, degree, 12, 0, len(streams), 32) + bytes(12)
    toc = b"".join(struct.pack("<QQ", len(c), len(r)) for c, r in zip(streams, raw))
    return header + toc + b"".join(streams)


@functools.lru_cache(maxsize=None)
def engine_scene_files():
    """{name: bytes} of small real SOG (zip and folder files) and SPZ files from the engine's writers,
    or {} when the engine is not built."""
    try:
        sys.path.insert(0, str(ROOT / "addon"))
        import arap_gs
        from arap_gs import samples
        arap_gs.load_splats  # noqa: B018  (loads the engine)
    except Exception as exc:  # noqa: BLE001
        print(f"fuzz_seeds: engine not available ({exc}); real SOG and SPZ seeds left out", file=sys.stderr)
        return {}
    out = {}
    with tempfile.TemporaryDirectory() as tmp:
        tmp = pathlib.Path(tmp)
        for degree in (0, 1):
            scene = samples.head_on_neck(24, sh_degree=degree)
            arap_gs.save_splats(scene, tmp / f"s{degree}.sog")
            arap_gs.save_splats(scene, tmp / f"s{degree}.spz")
            folder = tmp / f"folder{degree}"
            folder.mkdir()
            arap_gs.save_splats(scene, folder / "meta.json")
            out[f"s{degree}.sog"] = (tmp / f"s{degree}.sog").read_bytes()
            out[f"s{degree}.spz"] = (tmp / f"s{degree}.spz").read_bytes()
            out[f"folder{degree}"] = {p.name: p.read_bytes() for p in folder.iterdir()}
    return out


def engine_scene_seeds():
    files = engine_scene_files()
    return {name: bytes([SCENE_NAME_BYTE[name.rsplit(".", 1)[1]]]) + data for name, data in files.items()
            if not name.startswith("folder")}


SOG_SCENE_FILES = ["meta.json", "means_l.webp", "means_u.webp", "scales.webp", "quats.webp", "sh0.webp",
                   "shN_centroids.webp", "shN_labels.webp"]  # fuzz/fuzz_sog_files.cpp


def sog_files_seeds():
    """fuzz_sog_files: byte 0 even = a scene folder (meta.json + images), odd = a LOD set."""
    def folder(files):
        parts = [files.get(name, b"") for name in SOG_SCENE_FILES]
        while parts and not parts[-1]:
            parts.pop()
        return b"\0" + SEPARATOR.join(p.encode() if isinstance(p, str) else p for p in parts)

    def lod(meta, zips=(), folder_files=None):
        parts = [json.dumps(meta).encode() if not isinstance(meta, bytes) else meta, *zips]
        if folder_files:
            parts += [b""] * (4 - len(parts)) + [folder_files.get(n, b"") for n in SOG_SCENE_FILES[:6]]
        return b"\1" + SEPARATOR.join(p.encode() if isinstance(p, str) else p for p in parts)

    constant = {"meta.json": json.dumps(sog_meta(16)), **constant_sog_images(4, 4)}
    small_zip = zip_of(constant)
    seeds = {"constant-folder": folder(constant),
             "bomb-folder": folder({"meta.json": json.dumps(sog_meta(30_030_400)),
                                    **{n: constant_webp(5480, 5480, (1, 2, 3, 252)) for n in constant_sog_images(4, 4)}}),
             "deep-meta-folder": folder({**constant, "meta.json": "[" * 300 + "]" * 300}),
             "not-utf8-meta-folder": folder({**constant, "meta.json": b'{"version": 2, "\xff\xfe": 1}'})}
    tree = {"children": [{"lods": {"0": {"file": 0}}}, {"lods": {"0": {"file": 1}, "1": {"file": 2}}}]}
    seeds["lod-two-levels"] = lod({"version": 1, "lodLevels": 2, "filenames": ["0.sog", "1.sog", "2.sog"],
                                   "tree": tree}, [small_zip, small_zip, small_zip])
    seeds["lod-folder"] = lod({"version": 1, "lodLevels": 1, "filenames": ["0.sog", "3/meta.json"],
                               "tree": {"children": [{"lods": {"0": {"file": 0}}}, {"lods": {"0": {"file": 1}}}]}},
                              [small_zip], constant)
    seeds["lod-same-file-twice"] = lod({"version": 1, "lodLevels": 1, "filenames": ["0.sog", "./0.sog"],
                                        "tree": {"children": [{"lods": {"0": {"file": 0}}},
                                                              {"lods": {"0": {"file": 1}}}]}}, [small_zip])
    seeds["lod-deep-tree"] = lod(('{"version": 1, "lodLevels": 1, "filenames": ["0.sog"], "tree": '
                                  + '{"children": [' * 200 + '{"lods": {"0": {"file": 0}}}' + "]}" * 200 + "}").encode(),
                                 [small_zip])
    files = engine_scene_files()
    for degree in (0, 1):
        if f"folder{degree}" in files:
            seeds[f"engine-folder{degree}"] = folder(files[f"folder{degree}"])
            seeds[f"engine-lod{degree}"] = lod({"version": 1, "lodLevels": 1, "filenames": ["0.sog"],
                                                "tree": {"lods": {"0": {"file": 0}}}}, [files[f"s{degree}.sog"]])
    return seeds


def gltf_files_seeds():
    """fuzz_gltf_files: byte 0 even = a .glb, odd = scene.gltf + scene.bin + sub/part.bin
    (fuzz/fuzz_gltf_files.cpp). Hand-made files (tests/gltf_files.py's builder): nodes, several
    primitives, normalized and strided accessors, data URIs, URIs that climb out, a node cycle,
    JSON nested past the limit; and the engine's own .glb / .gltf when it is built."""
    from gltf_files import EXT, Builder
    import numpy as np

    def splats(n, degree):
        rng = np.random.default_rng(n + degree)
        q = rng.normal(size=(n, 4))
        q /= np.linalg.norm(q, axis=1, keepdims=True)
        return dict(means=rng.normal(size=(n, 3)), quats_xyzw=q, scales=rng.uniform(0.01, 1, (n, 3)),
                    opacity=rng.uniform(0, 1, n), sh0=rng.normal(size=(n, 3)),
                    sh_rest=[[rng.normal(size=(n, 3)) for _ in range(2 * l + 1)] for l in range(1, degree + 1)])

    def glb(builder, doc=None):
        with tempfile.TemporaryDirectory() as tmp:
            return b"\0" + builder.glb(pathlib.Path(tmp) / "x.glb", doc=doc).read_bytes()

    def gltf(doc, *buffers):
        return b"\1" + SEPARATOR.join([json.dumps(doc).encode(), *buffers])

    seeds = {}
    one = Builder()
    one.node(mesh=one.splat_mesh(**splats(4, 1)))
    seeds["one.glb"] = glb(one)
    many = Builder()
    mesh = many.splat_mesh(**splats(3, 0))
    child = many.node(root=False, mesh=many.splat_mesh(**splats(2, 2)), rotation=[0, 0.6, 0, 0.8], scale=[2, 2, 2])
    many.node(mesh=mesh, translation=[1, 2, 3], children=[child])
    many.node(mesh=mesh, matrix=[2, 0, 0, 0, 0, 2, 0, 0, 0, 0, 2, 0, 0, 0, 1, 1])
    seeds["nodes.glb"] = glb(many)
    quantised = Builder()
    s = splats(5, 0)
    q = s.pop("quats_xyzw")
    m = quantised.splat_mesh(quats_xyzw=q, **s)
    attributes = quantised.doc["meshes"][m]["primitives"][0]["attributes"]
    attributes[EXT + ":ROTATION"] = quantised.accessor(np.round(q * 32767), component=5122, normalized=True)
    attributes[EXT + ":OPACITY"] = quantised.accessor(np.round(s["opacity"] * 255), component=5121, normalized=True)
    quantised.doc["bufferViews"][0]["byteStride"] = 12
    quantised.node(mesh=m)
    seeds["quantised.glb"] = glb(quantised)
    cycle = json.loads(json.dumps(one.doc))
    cycle["nodes"] = [{"mesh": 0, "children": [1]}, {"children": [0]}]
    seeds["cycle.glb"] = glb(one, cycle)
    seeds["deep.gltf"] = b"\1" + ('{"asset": {"version": "2.0"}, "extras": ' + "[" * 300 + "]" * 300 + "}").encode()
    for name, uri in {"beside": "scene.bin", "sub": "sub/part.bin", "climb": "../scene.bin",
                      "encoded-climb": "sub/%2E%2E/%2E%2E/scene.bin", "absolute": "/etc/hostname"}.items():
        doc = json.loads(json.dumps(one.doc))
        doc["buffers"] = [{"byteLength": len(one.binary), "uri": uri}]
        seeds[f"{name}.gltf"] = gltf(doc, bytes(one.binary), bytes(one.binary))
    import base64
    doc = json.loads(json.dumps(one.doc))
    doc["buffers"] = [{"byteLength": len(one.binary),
                       "uri": "data:application/octet-stream;base64," + base64.b64encode(bytes(one.binary)).decode()}]
    seeds["data-uri.gltf"] = gltf(doc)
    try:
        sys.path.insert(0, str(ROOT / "addon"))
        import arap_gs
        from arap_gs import samples
        with tempfile.TemporaryDirectory() as tmp:
            tmp = pathlib.Path(tmp)
            scene = samples.head_on_neck(24, sh_degree=1)
            arap_gs.save_splats(scene, tmp / "e.glb")
            arap_gs.save_splats(scene, tmp / "e.gltf", gltf_rotation="short")
            seeds["engine.glb"] = b"\0" + (tmp / "e.glb").read_bytes()
            text = (tmp / "e.gltf").read_text().replace('"e.bin"', '"scene.bin"')
            seeds["engine.gltf"] = gltf(json.loads(text), (tmp / "e.bin").read_bytes())
    except Exception as exc:  # noqa: BLE001
        print(f"fuzz_seeds: engine not available ({exc}); the engine's glTF seeds left out", file=sys.stderr)
    return seeds


def recipe_seeds():
    full = {"nodes": 512, "k": 8, "k_interp": 4, "iterations": 5, "seed": 3, "weights": "uniform",
            "interpolation": "paper", "temperature": 0.5, "tolerance": 0.001, "rotation_fit": "svd", "start": "rest",
            "free_pieces": "follow", "region": {"box_min": [-1, -1, -1], "box_max": [1, 1, 1]},
            "handles": [{"kind": "drag", "center": [0, 0, 0], "radius": 0.1, "translate": [0, 0.2, 0],
                         "rotate": {"axis": [0, 0, 1], "degrees": 30}, "scale": [1, 1, 1.5]},
                        {"kind": "drag", "center": [1, 0, 0], "radius": 0.2,
                         "rotate": {"quaternion": [1, 0, 0, 0]}},
                        {"kind": "anchor", "center": [0, 1, 0], "radius": 0.3, "name": "base"}]}
    return {"full.json": json.dumps(full, indent=1).encode(), "empty.json": b"{}",
            "handles_only.json": json.dumps({"handles": full["handles"][:1]}).encode(),
            "region_null.json": b'{"region": null, "interpolation": "affine", "weights": "gaussian"}',
            "deep.json": b'{"handles": ' + b"[" * 300 + b"]" * 300 + b"}",
            "near-limit.json": b'{"region": ' + b'{"a": ' * 250 + b"1" + b"}" * 250 + b"}",
            "not-utf8-key.json": b'{"nodes\xff": 1}'}


def track_seeds():
    edit = {"nodes": 64, "k": 4, "region": {"box_min": [-1, -1, -1], "box_max": [1, 1, 1]},
            "handles": [{"kind": "anchor", "center": [0, 0, 0], "radius": 0.2, "name": "base"},
                        {"kind": "drag", "center": [0, 1, 0], "radius": 0.3, "name": "head"},
                        {"kind": "drag", "center": [1, 0, 0], "radius": 0.1}]}
    frames = [{"frame": -3, "handles": [{"name": "head", "translate": [0, 0.1, 0]},
                                        {"rotate": {"axis": [0, 0, 1], "degrees": 30}, "scale": [1, 2, 1]}]},
              {"frame": 1048574, "handles": [{"rotate": {"quaternion": [1, 0, 0, 0]}}, {}]}]
    track = {"format": "arap_gs.track", "version": 1, "scene": {"sha256": "0123456789abcdef" * 4, "count": 10},
             "edit": edit, "frames": frames}
    return {"full.json": json.dumps(track, indent=1).encode(),
            "one-frame.json": json.dumps(dict(track, frames=frames[:1])).encode(),
            "deep.json": b'{"frames": ' + b"[" * 300 + b"]" * 300 + b"}"}


def colmap_text_seeds(data_dir):
    model = data_dir / "snowmiku" / "sparse_8" / "0"
    seeds = {}
    if model.is_dir():
        cameras = (model / "cameras.txt").read_bytes()
        images = b"".join((model / "images.txt").read_bytes().splitlines(keepends=True)[:16])
        points = b"".join((model / "points3D.txt").read_bytes().splitlines(keepends=True)[:24])
        seeds["snowmiku.txt"] = SEPARATOR.join([cameras, images, points])
    cameras = (b"# Camera list\n1 PINHOLE 64 48 50 50 32 24\n2 OPENCV 64 48 50 51 32 24 0.01 -0.02 0.001 0\n"
               b"3 SIMPLE_RADIAL 32 32 40 16 16 0.03\n")
    images = (b"# Image list\n1 1 0 0 0 0 0 0 1 a.png\n10 20 2 30.5 0.7 5 -1\n"
              b"2 0.7071 0 0.7071 0 1 2 3 2 with space.jpg\n1.5 2.5 -1\n")
    points = b"# 3D points\n5 0 0 3 255 128 0 0.5 1 0 2 0\n6 1 1 4 0 0 0 1.25\n"
    seeds["tracks.txt"] = SEPARATOR.join([cameras, images, points])
    return seeds


def colmap_binary_seeds():
    cameras = struct.pack("<Q", 2)
    cameras += struct.pack("<iiQQ4d", 1, 1, 64, 48, 50, 50, 32, 24)
    cameras += struct.pack("<iiQQ8d", 2, 4, 64, 48, 50, 51, 32, 24, 0.01, -0.02, 0.001, 0)
    images = struct.pack("<Q", 2)
    images += struct.pack("<i4d3di", 1, 1, 0, 0, 0, 0, 0, 1, 1) + b"a.png\0" + struct.pack("<Q", 2)
    images += struct.pack("<ddq", 10, 20, 5) + struct.pack("<ddq", 30.5, 0.7, -1)
    images += struct.pack("<i4d3di", 2, 0.7071, 0, 0.7071, 0, 1, 2, 3, 2) + b"b.jpg\0" + struct.pack("<Q", 0)
    points = struct.pack("<Q", 2)
    points += struct.pack("<Q3d3Bd", 5, 0, 0, 3, 255, 128, 0, 0.5) + struct.pack("<Q", 2)
    points += struct.pack("<ii", 1, 0) + struct.pack("<ii", 2, 0)
    points += struct.pack("<Q3d3Bd", 6, 1, 1, 4, 0, 0, 0, 1.25) + struct.pack("<Q", 0)
    return {"model.bin": SEPARATOR.join([cameras, images, points])}


def camera_json_seeds(data_dir):
    seeds = {}
    snow = data_dir / "snowmiku"
    for name, byte, cut in (("transforms_input_8.json", 0, lambda d: {**d, "frames": d["frames"][:3]}),
                            ("cameras_fullres_3dgs.json", 1, lambda d: d[:3])):
        if (snow / name).exists():
            seeds[name] = bytes([byte]) + json.dumps(cut(json.loads((snow / name).read_text()))).encode()
    frame = {"file_path": "./images/r_0", "transform_matrix": [[1, 0, 0, 0], [0, 1, 0, 0], [0, 0, 1, 4], [0, 0, 0, 1]]}
    seeds["blender_nerf.json"] = b"\0" + json.dumps({"camera_angle_x": 0.69, "w": 80, "h": 60,
                                                      "frames": [frame]}).encode()
    seeds["nerfstudio.json"] = b"\0" + json.dumps({"camera_model": "OPENCV", "fl_x": 50, "fl_y": 51, "cx": 40,
                                                    "cy": 30, "w": 80, "h": 60, "k1": 0.01, "k2": 0, "p1": 0,
                                                    "p2": 0.001, "frames": [{**frame, "fl_x": 49}]}).encode()
    seeds["deep.json"] = b"\0" + b'{"frames": ' + b"[" * 300 + b"]" * 300 + b"}"
    seeds["gs_cameras.json"] = b"\1" + json.dumps([{"id": 0, "img_name": "0001", "width": 80, "height": 60,
                                                     "position": [0, 0, -4],
                                                     "rotation": [[1, 0, 0], [0, 1, 0], [0, 0, 1]],
                                                     "fx": 50, "fy": 50}]).encode()
    return seeds


def keras_seeds(model_cache):
    def layer(cls, name, inbound, **config):
        return {"class_name": cls, "config": {"name": name, **config},
                "inbound_nodes": [[[i, 0, 0, {}] for i in inbound]] if inbound else []}
    layers = [layer("InputLayer", "input", []),
              layer("Conv2D", "conv", ["input"], filters=1, kernel_size=[3, 3], strides=[1, 1], padding="same",
                    use_bias=True, activation="relu", dilation_rate=[1, 1]),
              layer("MultiplyBeta", "beta", ["conv"]),
              layer("Add", "add", ["conv", "beta"]),
              layer("Concatenate", "cat", ["add", "conv"], axis=-1),
              layer("UpSampling2D", "up", ["cat"], size=[2, 2], interpolation="nearest"),
              layer("Activation", "act", ["up"], activation="linear"),
              layer("PixelShuffle2x", "ps", ["act"], scale=2)]
    model = {"format": "layers-model", "modelTopology": {"model_config": {"class_name": "Functional", "config": {
        "layers": layers, "input_layers": [["input", 0, 0]], "output_layers": [["ps", 0, 0]]}}},
        "weightsManifest": [{"paths": ["group1-shard1of1.bin"], "weights": [
            {"name": "conv/kernel", "shape": [3, 3, 1, 1], "dtype": "float32"},
            {"name": "conv/bias", "shape": [1], "dtype": "float32"}]}]}
    shard = struct.pack("<10f", *[0.1 * i for i in range(10)])
    seeds = {"tiny.json": json.dumps(model).encode() + SEPARATOR + shard}
    for path in sorted(model_cache.glob("esrgan-*/models/x*/model.json"))[:3]:
        # The real topology with an empty shard: the manifest check refuses it, after the topology is read.
        seeds[f"{path.parts[-4]}-{path.parts[-2]}.json"] = path.read_bytes() + SEPARATOR
    return seeds


def ncnn_seeds(model_cache):
    """A small ncnn model with every layer type and option the reader accepts and a complete
    .bin, and the real realesr-general-x4v3 .param with an empty .bin (the reader refuses it after
    reading the whole graph; its weights, megabytes, would only slow the fuzzer, as would the
    116 KB of RealESRGAN_x4plus's graph, whose layer types the small model has too)."""
    param = "\n".join([
        "7767517", "11 13",
        "Input in0 0 1 data 0=0 1=0 2=3",
        "Split split0 1 3 data d0 d1 d2",
        "Convolution conv1 1 1 d0 c1 0=12 1=1 5=1 6=36",
        "Convolution conv3 1 1 d1 c3 0=12 1=3 11=3 4=1 14=1 15=1 16=1 5=0 6=324 9=2 -23310=1,2.000000e-01",
        "PReLU prelu 1 1 c1 p1 0=1",
        "Eltwise sum 2 1 p1 c3 s 0=1 -23301=2,2.000000e-01,1.000000e+00",
        "Concat cat 1 1 s cat 0=0",
        "PixelShuffle ps 1 1 cat ps 0=2 1=1",
        "Convolution rgb 1 1 d2 rgb 0=3 1=1 5=1 6=9 9=1",
        "Interp up 1 1 rgb up 0=1 1=2.000000e+00 2=2.000000e+00",
        "BinaryOp add 2 1 ps up output 0=0",
    ]) + "\n"
    weights = struct.pack("<I", 0x0002C056) + struct.pack("<36f", *[0.01 * i for i in range(36)])  # conv1
    weights += struct.pack("<12f", *[0.1] * 12)
    weights += struct.pack("<I", 0) + struct.pack("<324f", *[0.001 * i for i in range(324)])  # conv3, no bias
    weights += struct.pack("<f", 0.25)  # prelu
    # rgb: nine float16 weights, padded to four bytes as ncnn stores them
    weights += struct.pack("<I", 0x01306B47) + struct.pack("<9e", *[0.5] * 9) + bytes(2) + struct.pack("<3f", 0, 0, 0)
    seeds = {"tiny.param": param.encode() + SEPARATOR + weights,
             "int8.param": param.encode() + SEPARATOR + struct.pack("<I", 0x000D4B38) + bytes(36)}
    general = model_cache / "realesrgan" / "realesr-general-x4v3.param"
    if general.exists():
        seeds[general.name] = general.read_bytes() + SEPARATOR
    return seeds


def main():
    out = pathlib.Path(sys.argv[1])
    data_dir = pathlib.Path(sys.argv[2]) if len(sys.argv) > 2 else pathlib.Path(__file__).resolve().parents[2] / \
        "shared" / "data"
    model_cache = pathlib.Path(sys.argv[3]) if len(sys.argv) > 3 else pathlib.Path(".cache/models")
    ply = ply_seeds(data_dir)
    corpora = {
        "fuzz_ply_header": ply, "fuzz_ply": ply, "fuzz_scene_file": scene_seeds(data_dir),
        "fuzz_sog_files": sog_files_seeds(), "fuzz_gltf_files": gltf_files_seeds(),
        "fuzz_recipe": recipe_seeds(), "fuzz_track": track_seeds(), "fuzz_colmap_text": colmap_text_seeds(data_dir),
        "fuzz_colmap_binary": colmap_binary_seeds(), "fuzz_camera_json": camera_json_seeds(data_dir),
        "fuzz_keras_model": keras_seeds(model_cache), "fuzz_ncnn_model": ncnn_seeds(model_cache),
    }
    for harness, seeds in corpora.items():
        folder = out / harness / "seeds"
        folder.mkdir(parents=True, exist_ok=True)
        for old in folder.iterdir():
            old.unlink()
        for name, data in seeds.items():
            (folder / name).write_bytes(data)
        print(f"{harness}: {len(seeds)} seeds", file=sys.stderr)


if __name__ == "__main__":
    main()
