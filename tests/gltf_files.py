"""glTF splat files read and made by the tests, independently of the engine: a GLB / .gltf
parser that returns each accessor as a numpy array, a builder of hand-made files (nodes,
several primitives, hostile fields), and the SH colour of the 3DGS basis, for checking that
coefficients follow their axes.
"""

import base64
import json
import struct

import numpy as np

EXT = "KHR_gaussian_splatting"
COMPONENT = {5120: "<i1", 5121: "<u1", 5122: "<i2", 5123: "<u2", 5125: "<u4", 5126: "<f4"}
WIDTH = {"SCALAR": 1, "VEC3": 3, "VEC4": 4}


def sh_name(degree, coefficient):
    return f"{EXT}:SH_DEGREE_{degree}_COEF_{coefficient}"


def split_glb(data):
    magic, version, total = struct.unpack_from("<III", data, 0)
    assert magic == 0x46546C67 and version == 2 and total == len(data)
    json_length, json_type = struct.unpack_from("<II", data, 12)
    assert json_type == 0x4E4F534A
    doc = json.loads(data[20:20 + json_length])
    offset = 20 + json_length
    bin_length, bin_type = struct.unpack_from("<II", data, offset)
    assert bin_type == 0x004E4942
    return doc, data[offset + 8:offset + 8 + bin_length]


def read_file(path):
    """(document, {semantic: array of the primitive's attributes}) of a one-primitive file."""
    if path.suffix == ".glb":
        doc, binary = split_glb(path.read_bytes())
        buffers = [binary]
    else:
        doc = json.loads(path.read_text())
        buffers = [(path.parent / b["uri"]).read_bytes() for b in doc["buffers"]]
    primitive = doc["meshes"][0]["primitives"][0]
    out = {}
    for semantic, index in primitive["attributes"].items():
        acc = doc["accessors"][index]
        view = doc["bufferViews"][acc["bufferView"]]
        width = WIDTH[acc["type"]]
        dtype = np.dtype(COMPONENT[acc["componentType"]])
        start = view.get("byteOffset", 0) + acc.get("byteOffset", 0)
        raw = np.frombuffer(buffers[view["buffer"]], dtype=dtype, count=acc["count"] * width, offset=start)
        out[semantic] = raw.reshape(acc["count"], width)
    return doc, out


class Builder:
    """A glTF document and one binary buffer, built attribute by attribute."""

    def __init__(self):
        self.doc = {"asset": {"version": "2.0"}, "extensionsUsed": [EXT], "buffers": [], "bufferViews": [],
                    "accessors": [], "meshes": [], "nodes": [], "scenes": [{"nodes": []}], "scene": 0}
        self.binary = bytearray()

    def accessor(self, values, component=5126, normalized=False):
        values = np.ascontiguousarray(values)
        width = 1 if values.ndim == 1 else values.shape[1]
        raw = values.astype(COMPONENT[component]).tobytes()
        while len(self.binary) % 4:
            self.binary.append(0)
        self.doc["bufferViews"].append({"buffer": 0, "byteOffset": len(self.binary), "byteLength": len(raw)})
        self.binary += raw
        acc = {"bufferView": len(self.doc["bufferViews"]) - 1, "componentType": component, "count": len(values),
               "type": {1: "SCALAR", 3: "VEC3", 4: "VEC4"}[width]}
        if normalized:
            acc["normalized"] = True
        self.doc["accessors"].append(acc)
        return len(self.doc["accessors"]) - 1

    def splat_mesh(self, means, quats_xyzw, scales, opacity, sh0, sh_rest=()):
        """A mesh of one splat primitive; sh_rest: per degree a list of (N, 3) arrays."""
        attributes = {"POSITION": self.accessor(means), f"{EXT}:ROTATION": self.accessor(quats_xyzw),
                      f"{EXT}:SCALE": self.accessor(scales), f"{EXT}:OPACITY": self.accessor(opacity),
                      sh_name(0, 0): self.accessor(sh0)}
        for degree, coefficients in enumerate(sh_rest, start=1):
            for n, c in enumerate(coefficients):
                attributes[sh_name(degree, n)] = self.accessor(c)
        self.doc["meshes"].append({"primitives": [{"attributes": attributes, "mode": 0, "extensions": {
            EXT: {"kernel": "ellipse", "colorSpace": "srgb_rec709_display"}}}]})
        return len(self.doc["meshes"]) - 1

    def node(self, root=True, **fields):
        self.doc["nodes"].append(fields)
        if root:
            self.doc["scenes"][0]["nodes"].append(len(self.doc["nodes"]) - 1)
        return len(self.doc["nodes"]) - 1

    def glb(self, path, doc=None, binary=None):
        doc = self.doc if doc is None else doc
        binary = bytes(self.binary if binary is None else binary)
        doc.setdefault("buffers", [])
        if not doc["buffers"]:
            doc["buffers"].append({"byteLength": len(binary)})
        text = json.dumps(doc).encode()
        text += b" " * (-len(text) % 4)
        binary += b"\0" * (-len(binary) % 4)
        path.write_bytes(struct.pack("<III", 0x46546C67, 2, 12 + 8 + len(text) + 8 + len(binary))
                         + struct.pack("<II", len(text), 0x4E4F534A) + text
                         + struct.pack("<II", len(binary), 0x004E4942) + binary)
        return path

    def gltf(self, path, data_uri=False):
        doc = json.loads(json.dumps(self.doc))
        if data_uri:
            uri = "data:application/octet-stream;base64," + base64.b64encode(bytes(self.binary)).decode()
        else:
            uri = path.stem + ".bin"
            (path.parent / uri).write_bytes(bytes(self.binary))
        doc["buffers"] = [{"byteLength": len(self.binary), "uri": uri}]
        path.write_text(json.dumps(doc))
        return path


# The 3DGS (graphdeco) real SH basis, bands 1-3 (docs/conventions.md; the extension's Appendix A
# names the same functions and constants).
C1 = 0.4886025119029199
C2 = [1.0925484305920792, -1.0925484305920792, 0.31539156525252005, -1.0925484305920792, 0.5462742152960396]
C3 = [-0.5900435899266435, 2.890611442640554, -0.4570457994644658, 0.3731763325901154, -0.4570457994644658,
      1.445305721320277, -0.5900435899266435]


def sh_basis(d):
    """(len(d), 15) basis values of bands 1-3 at unit directions d."""
    x, y, z = d[:, 0], d[:, 1], d[:, 2]
    xx, yy, zz = x * x, y * y, z * z
    return np.column_stack([
        -C1 * y, C1 * z, -C1 * x,
        C2[0] * x * y, C2[1] * y * z, C2[2] * (2 * zz - xx - yy), C2[3] * x * z, C2[4] * (xx - yy),
        C3[0] * y * (3 * xx - yy), C3[1] * x * y * z, C3[2] * y * (4 * zz - xx - yy),
        C3[3] * z * (2 * zz - 3 * xx - 3 * yy), C3[4] * x * (4 * zz - xx - yy), C3[5] * z * (xx - yy),
        C3[6] * x * (xx - 3 * yy)])


def sh_colour(f_rest, degree, d):
    """View-dependent colour part (N, 3) of channel-major f_rest (N, 3M) seen along d (N, 3)."""
    m = (degree + 1) ** 2 - 1
    basis = sh_basis(d)[:, :m]
    rest = np.asarray(f_rest, np.float64).reshape(len(d), 3, m)
    return np.einsum("nck,nk->nc", rest, basis)
