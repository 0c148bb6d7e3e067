"""Reads a splat object's data straight from Blender, without the add-on's adapters, for
the checks to compare against independent references.

Mesh splats: vertex positions and one attribute per PLY property. Native splats
(Blender 5.3+): the built-in attributes, converted here with plain numpy (the
inverse of Blender's documented conventions), or the add-on's exact columns where
the object keeps them (``exact=True``, the default).
"""

import numpy as np

NATIVE_BUILTINS = {"position": 3, "rotation": 4, "scale": 3, "radiance:base": 4}
EXACT = {"arapgs_rotation": 4, "arapgs_log_scale": 3, "arapgs_opacity": 1}


def is_native(obj):
    return obj.type == "POINTCLOUD" and getattr(obj.data, "type", None) == "GAUSSIAN_SPLAT"


def count(obj):
    return len(obj.data.points) if obj.type == "POINTCLOUD" else len(obj.data.vertices)


def attribute(obj, name, width=None):
    """(N, width) float32 array of a point attribute (None when it is missing)."""
    attr = obj.data.attributes.get(name)
    if attr is None:
        return None
    key = {"FLOAT": "value", "INT": "value", "QUATERNION": "value"}.get(attr.data_type, "vector")
    if attr.data_type == "FLOAT_COLOR":
        key = "color"
    width = width or {"FLOAT": 1, "INT": 1, "FLOAT_VECTOR": 3, "FLOAT4": 4, "QUATERNION": 4,
                      "FLOAT_COLOR": 4}[attr.data_type]
    dtype = np.int32 if attr.data_type == "INT" else np.float32
    values = np.empty(width * len(attr.data), dtype=dtype)
    attr.data.foreach_get(key, values)
    return values.reshape(-1, width)


def positions(obj):
    if is_native(obj):
        return attribute(obj, "position", 3)
    n = len(obj.data.vertices)
    co = np.empty(3 * n, dtype=np.float32)
    obj.data.vertices.foreach_get("co", co)
    return co.reshape(n, 3)


def sh_count(obj):
    m = 0
    while obj.data.attributes.get(f"radiance:sh_{m}") is not None:
        m += 1
    return m


def logit(alpha):
    a = np.clip(alpha.astype(np.float64), 1e-7, 1 - 1e-7)
    return np.log(a / (1 - a)).astype(np.float32)


def column(obj, name, exact=True):
    """(N,) float32 values of a PLY property as the object holds it."""
    if not is_native(obj):
        return attribute(obj, name, 1)[:, 0]
    if name.startswith("rot_"):
        stored = attribute(obj, "arapgs_rotation", 4) if exact else None
        return (stored if stored is not None else attribute(obj, "rotation", 4))[:, int(name[4:])]
    if name.startswith("scale_"):
        stored = attribute(obj, "arapgs_log_scale", 3) if exact else None
        i = int(name[6:])
        return stored[:, i] if stored is not None else np.log(attribute(obj, "scale", 3)[:, i].astype(np.float64)).astype(np.float32)
    if name == "opacity":
        stored = attribute(obj, "arapgs_opacity", 1) if exact else None
        return stored[:, 0] if stored is not None else logit(attribute(obj, "radiance:base", 4)[:, 3])
    if name.startswith("f_dc_"):
        return attribute(obj, "radiance:base", 4)[:, int(name[5:])]
    if name.startswith("f_rest_"):
        m = sh_count(obj)
        k = int(name[7:])
        return attribute(obj, f"radiance:sh_{k % m}", 3)[:, k // m]
    if name in ("nx", "ny", "nz"):
        return attribute(obj, "arapgs_normal", 3)[:, "xyz".index(name[1])]
    return attribute(obj, name, 1)[:, 0]


def builtins_agree_with_exact(obj, atol=2e-6):
    """For a native splat keeping exact columns: its built-ins are the conversions of them."""
    q = attribute(obj, "arapgs_rotation", 4).astype(np.float64)
    q /= np.linalg.norm(q, axis=1, keepdims=True)
    np.testing.assert_allclose(attribute(obj, "rotation", 4), q, atol=atol, err_msg="rotation")
    s = np.exp(attribute(obj, "arapgs_log_scale", 3).astype(np.float64))
    np.testing.assert_allclose(attribute(obj, "scale", 3), s, rtol=atol, err_msg="scale")
    a = 1 / (1 + np.exp(-attribute(obj, "arapgs_opacity", 1)[:, 0].astype(np.float64)))
    np.testing.assert_allclose(attribute(obj, "radiance:base", 4)[:, 3], a, atol=atol, err_msg="alpha")


def select_points(obj, flags):
    """Sets the edit-mode selection: vertex ``select`` of a mesh, ``.selection`` of a point cloud."""
    flags = np.ascontiguousarray(flags, dtype=bool)
    if obj.type == "POINTCLOUD":
        attr = obj.data.attributes.get(".selection") or obj.data.attributes.new(".selection", "BOOLEAN", "POINT")
        attr.data.foreach_set("value", flags)
    else:
        obj.data.vertices.foreach_set("select", flags)
