"""A minimal PNG encoder and decoder (zlib + struct) to check the image I/O
against files made and read without OpenImageIO."""

import struct
import zlib

import numpy as np

COLOUR_TYPES = {1: 0, 2: 4, 3: 2, 4: 6}  # channels -> PNG colour type


def _chunk(kind, data):
    return struct.pack(">I", len(data)) + kind + data + struct.pack(">I", zlib.crc32(kind + data) & 0xFFFFFFFF)


def encode_png(levels, bits):
    """(H, W, C) integer levels (C = 1..4) -> PNG bytes, filter 0 on every row."""
    levels = np.asarray(levels)
    h, w, c = levels.shape
    dtype = ">u2" if bits == 16 else "u1"
    rows = levels.astype(dtype).reshape(h, w * c)
    raw = b"".join(b"\0" + row.tobytes() for row in rows)
    header = struct.pack(">IIBBBBB", w, h, bits, COLOUR_TYPES[c], 0, 0, 0)
    return b"\x89PNG\r\n\x1a\n" + _chunk(b"IHDR", header) + _chunk(b"IDAT", zlib.compress(raw)) + _chunk(b"IEND", b"")


def _paeth(a, b, c):
    p = a + b - c
    pa, pb, pc = abs(p - a), abs(p - b), abs(p - c)
    return a if pa <= pb and pa <= pc else (b if pb <= pc else c)


def _unfilter(data, h, stride, bpp):
    out = bytearray(h * stride)
    pos = 0
    for y in range(h):
        kind = data[pos]
        line = bytearray(data[pos + 1:pos + 1 + stride])
        pos += 1 + stride
        prev = out[(y - 1) * stride:y * stride] if y else bytearray(stride)
        for i in range(stride):
            a = line[i - bpp] if i >= bpp else 0
            b = prev[i]
            c = prev[i - bpp] if i >= bpp else 0
            line[i] = (line[i] + (0, a, b, (a + b) // 2, _paeth(a, b, c))[kind]) & 0xFF
        out[y * stride:(y + 1) * stride] = line
    return bytes(out)


def decode_png(data):
    """PNG bytes (non-interlaced, grey/RGB/GA/RGBA, 8 or 16 bit) -> ((H, W, C) levels, bits)."""
    assert data[:8] == b"\x89PNG\r\n\x1a\n", "not a PNG"
    pos, idat = 8, b""
    while pos < len(data):
        (length,) = struct.unpack(">I", data[pos:pos + 4])
        kind, body = data[pos + 4:pos + 8], data[pos + 8:pos + 8 + length]
        pos += 12 + length
        if kind == b"IHDR":
            w, h, bits, colour, _, _, interlace = struct.unpack(">IIBBBBB", body)
            assert interlace == 0
        elif kind == b"IDAT":
            idat += body
    channels = {0: 1, 4: 2, 2: 3, 6: 4}[colour]
    bpp = channels * bits // 8
    raw = _unfilter(zlib.decompress(idat), h, w * bpp, bpp)
    levels = np.frombuffer(raw, dtype=">u2" if bits == 16 else "u1").reshape(h, w, channels)
    return levels.astype(np.int64), bits
