"""Plain numpy views of the splat files the format tests compare, independent of the engine.

- ``read_plain_ply``: the float PLY splat-transform writes when it decodes a file, read
  with numpy so that values the engine's PLY reader refuses (splat-transform decodes the
  compressed PLY's opacity bytes 0 and 255 to -inf and +inf) reach the comparison.
- ``read_compressed_ply`` / ``compressed_ply_bytes``: the elements of a compressed PLY as
  numpy record arrays, and such a file built from parts (for the hostile-input tests).
- ``morton_order``: splat-transform's writer order (data-table/morton-order.ts), written
  again in numpy from its description, to line a written file up with its source.
"""

import numpy as np

_PLY_TYPES = {"char": "i1", "uchar": "u1", "short": "<i2", "ushort": "<u2", "int": "<i4", "uint": "<u4",
              "float": "<f4", "double": "<f8"}


def _parse_header(data):
    end = data.index(b"end_header\n") + len(b"end_header\n")
    elements = []
    for line in data[:end].decode("ascii").splitlines():
        words = line.split()
        if words[0] == "element":
            elements.append((words[1], int(words[2]), []))
        elif words[0] == "property":
            elements[-1][2].append((words[2], _PLY_TYPES[words[1]]))
    return elements, end


def read_elements(path):
    """{element name: structured array} of a binary little-endian PLY without list properties."""
    data = open(path, "rb").read()
    elements, offset = _parse_header(data)
    out = {}
    for name, count, props in elements:
        dtype = np.dtype(props)
        out[name] = np.frombuffer(data, dtype, count, offset)
        offset += count * dtype.itemsize
    assert offset == len(data), f"{path}: {len(data) - offset} bytes after the last element"
    return out


class PlainScene:
    """The attributes scene_compare.differences reads, from a float PLY, as float32 arrays."""

    def __init__(self, vertex):
        names = vertex.dtype.names
        column = lambda *cols: np.stack([vertex[c] for c in cols], axis=1).astype(np.float32)  # noqa: E731
        self.means = column("x", "y", "z")
        self.f_dc = column("f_dc_0", "f_dc_1", "f_dc_2")
        self.opacity = vertex["opacity"].astype(np.float32)
        self.log_scales = column("scale_0", "scale_1", "scale_2")
        self.rotations = column("rot_0", "rot_1", "rot_2", "rot_3")
        rest = sorted((n for n in names if n.startswith("f_rest_")), key=lambda n: int(n[7:]))
        self.sh_degree = {0: 0, 9: 1, 24: 2, 45: 3}[len(rest)]
        self.f_rest = column(*rest) if rest else np.zeros((len(vertex), 0), np.float32)

    def __len__(self):
        return len(self.means)


def read_plain_ply(path):
    return PlainScene(read_elements(path)["vertex"])


def read_compressed_ply(path):
    """(chunk, vertex, sh or None) record arrays of a compressed PLY."""
    e = read_elements(path)
    return e["chunk"], e["vertex"], e.get("sh")


def header_lines(path):
    data = open(path, "rb").read()
    return data[:data.index(b"end_header\n")].decode("ascii").splitlines()


def body_bytes(path):
    data = open(path, "rb").read()
    return data[data.index(b"end_header\n") + len(b"end_header\n"):]


CHUNK_PROPS = ["min_x", "min_y", "min_z", "max_x", "max_y", "max_z",
               "min_scale_x", "min_scale_y", "min_scale_z", "max_scale_x", "max_scale_y", "max_scale_z",
               "min_r", "min_g", "min_b", "max_r", "max_g", "max_b"]
VERTEX_PROPS = ["packed_position", "packed_rotation", "packed_scale", "packed_color"]


def compressed_ply_bytes(elements, body, fmt="binary_little_endian"):
    """A compressed-PLY-like file: ``elements`` is [(name, count, [(type, property), ...])]."""
    head = f"ply\nformat {fmt} 1.0\n"
    for name, count, props in elements:
        head += f"element {name} {count}\n" + "".join(f"property {t} {p}\n" for t, p in props)
    return (head + "end_header\n").encode() + body


def standard_elements(chunks, splats, sh_columns=0):
    """The element declarations splat-transform writes."""
    out = [("chunk", chunks, [("float", p) for p in CHUNK_PROPS]),
           ("vertex", splats, [("uint", p) for p in VERTEX_PROPS])]
    if sh_columns:
        out.append(("sh", splats, [("uchar", f"f_rest_{k}") for k in range(sh_columns)]))
    return out


def _part_1_by_2(x):
    x = x.astype(np.uint64) & 0x3FF
    x = (x ^ (x << 16)) & 0xFF0000FF
    x = (x ^ (x << 8)) & 0x0300F00F
    x = (x ^ (x << 4)) & 0x030C30C3
    x = (x ^ (x << 2)) & 0x09249249
    return x


def _sort_span(points, idx):
    p = points[idx].astype(np.float64)
    lo, hi = p.min(axis=0), p.max(axis=0)
    length = hi - lo
    if not np.all(np.isfinite(length)) or np.all(length == 0):
        return idx
    scale = np.where(length == 0, 0.0, 1024.0 / np.where(length == 0, 1.0, length))
    cells = np.minimum(1023.0, (p - lo) * scale).astype(np.uint64)
    codes = (_part_1_by_2(cells[:, 2]) << 2) + (_part_1_by_2(cells[:, 1]) << 1) + _part_1_by_2(cells[:, 0])
    order = np.argsort(codes, kind="stable")
    idx, codes = idx[order], codes[order]
    starts = np.flatnonzero(np.r_[True, codes[1:] != codes[:-1]])
    ends = np.r_[starts[1:], len(codes)]
    for s, e in zip(starts, ends):
        if e - s > 256:
            idx[s:e] = _sort_span(points, idx[s:e].copy())
    return idx


def morton_order(points):
    """Indices of points (N, 3) in splat-transform's compressed-PLY writer order."""
    points = np.asarray(points, np.float32)
    return _sort_span(points, np.arange(len(points))) if len(points) else np.arange(0)


class _BitWriter:
    """Bits packed least significant first, as the WebP lossless (VP8L) bitstream packs them."""

    def __init__(self):
        self.value, self.count = 0, 0

    def put(self, value, bits):
        self.value |= (value & ((1 << bits) - 1)) << self.count
        self.count += bits

    def bytes(self):
        return self.value.to_bytes((self.count + 7) // 8, "little")


def constant_webp(width, height, rgba):
    """A lossless WebP of ``width`` x ``height`` texels all ``rgba`` (4 ints), of about 30 bytes whatever
    the size: every prefix code holds one symbol, so each texel takes no bits (VP8L: one "simple" code of
    one symbol per channel, no transform, no colour cache, no meta codes). The decompression bomb of the
    WebP format, written from the VP8L specification (RFC 9649)."""
    r, g, b, a = rgba
    bits = _BitWriter()
    bits.put(0x2F, 8)  # signature
    bits.put(width - 1, 14)
    bits.put(height - 1, 14)
    bits.put(1, 1)  # alpha is used
    bits.put(0, 3)  # version
    bits.put(0, 1)  # no transform
    bits.put(0, 1)  # no colour cache
    bits.put(0, 1)  # no meta prefix codes
    for symbol in (g, r, b, a, 0):  # green (+ lengths), red, blue, alpha, distance
        bits.put(1, 1)  # simple code
        bits.put(0, 1)  # one symbol
        bits.put(1, 1)  # of 8 bits
        bits.put(symbol, 8)
    payload = bits.bytes()
    if len(payload) % 2:
        payload += b"\0"
    chunk = b"VP8L" + len(bits.bytes()).to_bytes(4, "little") + payload
    return b"RIFF" + (4 + len(chunk)).to_bytes(4, "little") + b"WEBP" + chunk


def sog_meta(count, files=None, sh_bands=0, palette=0):
    """A SOG v2 meta.json dict for ``count`` Gaussians naming the standard image files."""
    codebook = [i / 64.0 - 2.0 for i in range(256)]
    meta = {"version": 2, "count": count,
            "means": {"mins": [-1, -1, -1], "maxs": [1, 1, 1], "files": ["means_l.webp", "means_u.webp"]},
            "scales": {"codebook": codebook, "files": ["scales.webp"]},
            "quats": {"files": ["quats.webp"]},
            "sh0": {"codebook": codebook, "files": ["sh0.webp"]}}
    if sh_bands:
        meta["shN"] = {"count": palette, "bands": sh_bands, "codebook": codebook,
                       "files": ["shN_centroids.webp", "shN_labels.webp"]}
    return meta


def constant_sog_images(width, height):
    """{name: bytes} of the five images of a SOG scene, each constant (quats tagged 252: w largest)."""
    return {"means_l.webp": constant_webp(width, height, (0, 0, 0, 255)),
            "means_u.webp": constant_webp(width, height, (128, 128, 128, 255)),
            "scales.webp": constant_webp(width, height, (100, 100, 100, 255)),
            "quats.webp": constant_webp(width, height, (128, 128, 128, 252)),
            "sh0.webp": constant_webp(width, height, (128, 128, 128, 200))}
