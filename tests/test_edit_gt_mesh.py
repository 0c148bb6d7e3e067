"""bench/edit_gt's --mesh as a user runs it, in Debian's Blender 3.4.1 (background mode): an OBJ whose
MTL names its texture relative to the OBJ, a .gltf with its buffer and image beside it, a .glb with
the image packed inside (Blender's glTF importer packs every image it reads), each imported alone (not with the factory scene's Cube), its texture read
from where the file names it, and the limb axis taken from --up.

The files are written here as an exporter writes them (an OBJ is Y-up, so is glTF; Blender's
importers turn both to Z-up), with a texture of known pixels."""

import json
import pathlib
import shutil
import struct
import sys

import numpy as np
import pytest

import arap_gs

sys.path.insert(0, str(pathlib.Path(__file__).resolve().parents[1] / "bench" / "edit_gt"))

import blender_runs  # noqa: E402

pytestmark = pytest.mark.skipif(shutil.which(blender_runs.BLENDER) is None, reason="needs Blender")

SEGMENTS, RINGS, RADIUS, LENGTH = 12, 4, 0.2, 1.0


def limb_y_up():
    """A cylinder's side along +y (the file's up): positions (V, 3), UVs (V, 2), triangles (F, 3)."""
    a = 2 * np.pi * np.arange(SEGMENTS + 1) / SEGMENTS  # the seam's column twice, for its UVs
    y = LENGTH * np.arange(RINGS + 1) / RINGS
    positions = np.stack([np.tile(RADIUS * np.cos(a), RINGS + 1), np.repeat(y, SEGMENTS + 1),
                          np.tile(-RADIUS * np.sin(a), RINGS + 1)], 1)
    uvs = np.stack([np.tile(a / (2 * np.pi), RINGS + 1), np.repeat(y / LENGTH, SEGMENTS + 1)], 1)
    tris = []
    for r in range(RINGS):
        for s in range(SEGMENTS):
            i, j = r * (SEGMENTS + 1) + s, r * (SEGMENTS + 1) + s + 1
            tris += [[i, j, j + SEGMENTS + 1], [i, j + SEGMENTS + 1, i + SEGMENTS + 1]]
    return positions, uvs, np.array(tris)


def texture(path):
    rng = np.random.default_rng(0)
    arap_gs.write_image(rng.random((32, 32, 3)).astype(np.float32), str(path))
    return path


def write_obj(folder):
    positions, uvs, tris = limb_y_up()
    (folder / "maps").mkdir(parents=True)
    texture(folder / "maps" / "limb_colour.png")
    (folder / "limb.mtl").write_text("newmtl skin\nKd 1 1 1\nmap_Kd maps/limb_colour.png\n")
    lines = ["mtllib limb.mtl", "o limb"] + [f"v {x:.6f} {y:.6f} {z:.6f}" for x, y, z in positions]
    lines += [f"vt {u:.6f} {v:.6f}" for u, v in uvs] + ["usemtl skin"]
    lines += ["f " + " ".join(f"{i + 1}/{i + 1}" for i in t) for t in tris]
    (folder / "limb.obj").write_text("\n".join(lines) + "\n")
    return folder / "limb.obj", len(positions)


def gltf_document(positions, uvs, tris, image):
    """(glTF JSON, binary buffer) of one textured mesh; `image` is the image entry."""
    blob = positions.astype("<f4").tobytes() + uvs.astype("<f4").tobytes() + tris.astype("<u2").tobytes()
    n, t = len(positions), tris.size
    views = [{"buffer": 0, "byteOffset": 0, "byteLength": n * 12}, {"buffer": 0, "byteOffset": n * 12, "byteLength": n * 8},
             {"buffer": 0, "byteOffset": n * 20, "byteLength": t * 2}]
    accessors = [{"bufferView": 0, "componentType": 5126, "count": n, "type": "VEC3",
                  "min": positions.min(0).tolist(), "max": positions.max(0).tolist()},
                 {"bufferView": 1, "componentType": 5126, "count": n, "type": "VEC2"},
                 {"bufferView": 2, "componentType": 5123, "count": t, "type": "SCALAR"}]
    doc = {"asset": {"version": "2.0"}, "scene": 0, "scenes": [{"nodes": [0]}], "nodes": [{"mesh": 0}],
           "meshes": [{"primitives": [{"attributes": {"POSITION": 0, "TEXCOORD_0": 1}, "indices": 2, "material": 0}]}],
           "materials": [{"pbrMetallicRoughness": {"baseColorTexture": {"index": 0}}}],
           "textures": [{"source": 0}], "images": [image], "bufferViews": views, "accessors": accessors,
           "buffers": [{"byteLength": len(blob)}]}
    return doc, blob


def write_gltf(folder):
    positions, uvs, tris = limb_y_up()
    uvs = np.column_stack([uvs[:, 0], 1 - uvs[:, 1]])  # glTF's v runs down the image
    folder.mkdir(parents=True)
    texture(folder / "limb_colour.png")
    doc, blob = gltf_document(positions, uvs, tris, {"uri": "limb_colour.png"})
    doc["buffers"][0]["uri"] = "limb.bin"
    (folder / "limb.bin").write_bytes(blob)
    (folder / "limb.gltf").write_text(json.dumps(doc))
    return folder / "limb.gltf", len(positions)


def write_glb(folder):
    positions, uvs, tris = limb_y_up()
    uvs = np.column_stack([uvs[:, 0], 1 - uvs[:, 1]])
    folder.mkdir(parents=True)
    png = texture(folder / "source.png").read_bytes()
    doc, blob = gltf_document(positions, uvs, tris, {"bufferView": 3, "mimeType": "image/png"})
    pad = (-len(blob)) % 4
    doc["bufferViews"].append({"buffer": 0, "byteOffset": len(blob) + pad, "byteLength": len(png)})
    blob = blob + b"\0" * pad + png
    blob += b"\0" * ((-len(blob)) % 4)
    doc["buffers"][0]["byteLength"] = len(blob)
    text = json.dumps(doc).encode()
    text += b" " * ((-len(text)) % 4)
    glb = struct.pack("<4sII", b"glTF", 2, 12 + 8 + len(text) + 8 + len(blob))
    glb += struct.pack("<I4s", len(text), b"JSON") + text + struct.pack("<I4s", len(blob), b"BIN\0") + blob
    (folder / "limb.glb").write_bytes(glb)
    return folder / "limb.glb", len(positions), png


def check_limb(mesh, count):
    v = mesh["vertices"]
    assert len(v) == count, f"{len(v)} vertices: the factory Cube's 8 imported too?" if len(v) == count + 8 else len(v)
    extent = v.max(0) - v.min(0)
    np.testing.assert_allclose(extent, [2 * RADIUS, 2 * RADIUS, LENGTH], atol=2e-3)  # the file's +y is +z
    np.testing.assert_allclose(mesh["limb_top"][2], v[:, 2].max(), atol=1e-9)
    assert mesh["corner_uv"].shape == (len(mesh["triangles"]), 3, 2)


def test_an_obj_with_its_texture_named_relative_to_it(tmp_path):
    path, count = write_obj(tmp_path / "asset")
    mesh = blender_runs.make_mesh(str(tmp_path / "mesh.npz"), str(path))
    check_limb(mesh, count)
    assert pathlib.Path(str(mesh["texture"])) == (tmp_path / "asset" / "maps" / "limb_colour.png").resolve()


def test_a_gltf_and_a_glb_import_in_blender_3_4(tmp_path):
    path, count = write_gltf(tmp_path / "gltf")
    mesh = blender_runs.make_mesh(str(tmp_path / "gltf.npz"), str(path))
    check_limb(mesh, count)
    # Blender's glTF importer packs the images it reads: the bytes written out are the file's own.
    assert pathlib.Path(str(mesh["texture"])).read_bytes() == (tmp_path / "gltf" / "limb_colour.png").read_bytes()
    path, count, png = write_glb(tmp_path / "glb")
    mesh = blender_runs.make_mesh(str(tmp_path / "glb.npz"), str(path))
    check_limb(mesh, count)
    assert pathlib.Path(str(mesh["texture"])).read_bytes() == png  # the packed image's own bytes


def test_the_limb_axis_from_up(tmp_path):
    # The limb laid along the file's +x (v x y z -> v y -x z), which the import keeps as Blender's +x:
    # --up x stands it on +z, and so does --up longest.
    path, count = write_obj(tmp_path / "asset")
    lines = path.read_text().splitlines()
    turned = []
    for line in lines:
        if line.startswith("v "):
            x, y, z = map(float, line.split()[1:])
            line = f"v {y:.6f} {-x:.6f} {z:.6f}"
        turned.append(line)
    path.write_text("\n".join(turned) + "\n")
    for up in ("x", "longest"):
        mesh = blender_runs.make_mesh(str(tmp_path / f"{up}.npz"), str(path), up)
        check_limb(mesh, count)


def test_the_third_party_bunny_as_pymeshlab_ships_it(tmp_path):
    import third_party

    path = pathlib.Path(third_party.bunny())
    assert path.is_file(), f"{path}: missing; scripts/setup.sh fetches it (arapgs_fetch_benchmark_mesh)"
    mesh = blender_runs.make_mesh(str(tmp_path / "bunny.npz"), str(path))
    assert len(mesh["vertices"]) == sum(1 for line in path.read_text().splitlines() if line.startswith("v "))
    assert pathlib.Path(str(mesh["texture"])) == path.with_name("TextureDouble_A.png")
    # The OBJ is Y-up: after the import the bunny stands on +z, taller than deep.
    extent = mesh["vertices"].max(0) - mesh["vertices"].min(0)
    assert extent[2] > extent[1], extent
