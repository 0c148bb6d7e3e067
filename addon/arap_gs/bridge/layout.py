"""What a splat object remembers about its source file, and how its
properties are stored as Blender point attributes.

The *record* (a JSON-ready dict, kept on the object) holds the SH degree,
whether there are normals, the source file's header comment lines and its
property order and types, so that export writes the same file back::

    {"sh_degree": 3, "has_normals": true, "header_lines": ["comment ..."],
     "properties": [["x", "float"], ..., ["transform", "float"]]}

Storage: a PLY ``float`` is a FLOAT attribute; integer types are INT (or
INT8 for ``char``) attributes holding the same value (``uint`` is stored as
the int32 with the same bits); a ``double`` extra becomes FLOAT, which keeps
7 significant digits (the engine itself reads double standard properties as
float32).
"""

import json

import numpy as np

# Attribute names the add-on keeps for itself: a PLY property may not use them.
RESERVED_PREFIX = "arapgs_"

# PLY type -> (Blender attribute data_type, storage dtype for foreach_set).
_STORAGE = {
    "float": ("FLOAT", np.float32),
    "double": ("FLOAT", np.float32),
    "char": ("INT8", np.int32),
    "uchar": ("INT", np.int32),
    "short": ("INT", np.int32),
    "ushort": ("INT", np.int32),
    "int": ("INT", np.int32),
    "uint": ("INT", np.int32),
}
_NUMPY = {
    "float": "<f4", "double": "<f8", "char": "i1", "uchar": "u1", "short": "<i2",
    "ushort": "<u2", "int": "<i4", "uint": "<u4",
}
# Alternative PLY spellings, as the engine accepts them.
_ALIASES = {"float32": "float", "float64": "double", "int8": "char", "uint8": "uchar",
            "int16": "short", "uint16": "ushort", "int32": "int", "uint32": "uint"}


def canonical_type(ply_type):
    name = _ALIASES.get(ply_type, ply_type)
    if name not in _STORAGE:
        raise ValueError(f"unknown PLY property type {ply_type!r}")
    return name


def attribute_type(ply_type):
    """Blender attribute data_type that stores a property of this PLY type."""
    return _STORAGE[canonical_type(ply_type)][0]


def to_storage(values, ply_type):
    """(N,) values in the PLY dtype -> the contiguous array ``foreach_set`` takes."""
    ply_type = canonical_type(ply_type)
    values = np.asarray(values, dtype=_NUMPY[ply_type])
    if ply_type == "uint":
        return np.ascontiguousarray(values).view(np.int32)
    return np.ascontiguousarray(values, dtype=_STORAGE[ply_type][1])


def storage_buffer(count, ply_type):
    """An empty (N,) array for ``foreach_get`` of such an attribute."""
    return np.empty(count, dtype=_STORAGE[canonical_type(ply_type)][1])


def from_storage(values, ply_type):
    """Inverse of :func:`to_storage`: values back in the PLY dtype."""
    ply_type = canonical_type(ply_type)
    if ply_type == "uint":
        return np.ascontiguousarray(values, dtype=np.int32).view(np.uint32)
    return np.asarray(values).astype(_NUMPY[ply_type])


def scene_record(scene):
    """The record of a scene: its source layout, or the standard one if it has none."""
    from .columns import POSITION_NAMES, standard_column_names

    layout = scene.source_layout
    if layout is None:
        names = list(POSITION_NAMES) + standard_column_names(scene.sh_degree, scene.has_normals)
        properties = [[n, "float"] for n in names]
        properties += [[n, _dtype_ply_name(scene.extra(n).dtype)] for n in scene.extra_names]
        header_lines = []
    else:
        properties = [[n, canonical_type(t)] for n, t in layout["properties"]]
        header_lines = list(layout["header_lines"])
    return {
        "sh_degree": int(scene.sh_degree),
        "has_normals": bool(scene.has_normals),
        "header_lines": header_lines,
        "properties": properties,
    }


def _dtype_ply_name(dtype):
    for name, code in _NUMPY.items():
        if np.dtype(code) == np.dtype(dtype):
            return name
    raise ValueError(f"no PLY type for dtype {dtype}")


def source_layout(record):
    """The engine's ``Scene.source_layout`` value for a record."""
    return {"header_lines": list(record["header_lines"]),
            "properties": [tuple(p) for p in record["properties"]]}


def record_to_json(record):
    return json.dumps(record, separators=(",", ":"))


def record_from_json(text):
    """Parses a stored record; ValueError when it is missing or damaged."""
    if not text:
        raise ValueError("this object has no Gaussian splat layout (was it imported as a splat?)")
    try:
        record = json.loads(text)
        for key in ("sh_degree", "has_normals", "header_lines", "properties"):
            record[key]
    except (ValueError, KeyError, TypeError) as exc:
        raise ValueError(f"the stored splat layout is damaged: {exc}") from None
    return record


def extra_properties(record):
    """[(name, ply_type)] of the record's non-standard properties, in file order."""
    from .columns import POSITION_NAMES, column_slot

    return [(n, t) for n, t in record["properties"] if n not in POSITION_NAMES and column_slot(n) is None]
