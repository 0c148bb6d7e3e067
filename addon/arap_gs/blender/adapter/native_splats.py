"""Splats stored as Blender 5.3's own Gaussian splat point clouds (``PointCloud.type ==
'GAUSSIAN_SPLAT'``), which Blender draws as real Gaussians in Solid, Material Preview
and Rendered views and renders with EEVEE, Workbench and Cycles.

Point attributes (conversions in arap_gs.splat_attributes):
    position, rotation, scale, radiance:base, radiance:sh_<k>
                        Blender's built-ins: what Blender draws
    arapgs_rotation     FLOAT4        the stored quaternions (any norm)     } exact columns: the values
    arapgs_log_scale    FLOAT_VECTOR  the stored log-scales                 } the built-ins round, kept
    arapgs_opacity      FLOAT         the stored logit opacities            } by objects ARAP-GS imports
    arapgs_normal       FLOAT_VECTOR  normals, when the source has them
    <ply name>          every other PLY property, stored as bridge.layout says (as Blender's
                        own PLY importer stores them)

Objects made by Blender's own PLY or SPZ importer have only the built-ins (and extra
properties): ARAP-GS adopts them as they are, reading rotation, scale and opacity from
the built-ins, so what Blender's conversion rounded stays rounded. Attributes Blender
draws with defaults when missing are read with the same defaults.

The functions mirror adapter.mesh_splats (adapter.splat_object dispatches to one or the
other).
"""

import numpy as np

from ... import splat_attributes as sa
from ...bridge import columns as cols
from ...bridge import layout as lay
from .attributes import VALUE_KEY, read_attribute, write_attribute

BASE, EXACT_ROTATION, EXACT_LOG_SCALE, EXACT_OPACITY, NORMAL = (
    "radiance:base", "arapgs_rotation", "arapgs_log_scale", "arapgs_opacity", "arapgs_normal")
# Attribute name -> its data type.
_TYPES = {
    "position": "FLOAT_VECTOR",
    "rotation": "QUATERNION",
    "scale": "FLOAT_VECTOR",
    BASE: "FLOAT4",
    EXACT_ROTATION: "FLOAT4",
    EXACT_LOG_SCALE: "FLOAT_VECTOR",
    EXACT_OPACITY: "FLOAT",
    NORMAL: "FLOAT_VECTOR",
}
# What Blender draws for a missing built-in (draw_cache_impl_gsplat.cc).
_DEFAULTS = {"scale": (1e-3, 1e-3, 1e-3), "rotation": (0.0, 0.0, 0.0, 1.0), BASE: (0.0, 0.0, 0.0, 0.5)}
# The buffer name of arap_gs.splat_attributes for each attribute.
_BUFFER = {"position": "position", "rotation": "rotation", "scale": "scale", BASE: "base",
           EXACT_ROTATION: "exact_rotation", EXACT_LOG_SCALE: "exact_log_scale", EXACT_OPACITY: "exact_opacity"}
_BUILTIN_NAMES = ("position", "rotation", "scale", "radius", BASE)
_PLY_NAMED_TYPES = {"FLOAT": "float", "INT": "int", "INT8": "char"}


def sh_name(k):
    return f"radiance:sh_{k}"


def is_native_splat(data):
    return getattr(data, "type", None) == "GAUSSIAN_SPLAT"


def new_data(name):
    import bpy

    data = bpy.data.pointclouds.new(name)
    data.type = "GAUSSIAN_SPLAT"
    return data


def new_plain_data(name):
    """A point cloud Blender does not draw as splats (for rest copies nothing links)."""
    import bpy

    return bpy.data.pointclouds.new(name)


def remove_data(data):
    import bpy

    bpy.data.pointclouds.remove(data)


def count(data):
    return len(data.points)


def sh_coefficients(record):
    return sa.SH_PER_CHANNEL[int(record["sh_degree"])]


def attribute_names(record, fields):
    """The attributes that hold the given Scene fields."""
    names = []
    if "means" in fields:
        names.append("position")
    if "rotations" in fields:
        names += ["rotation", EXACT_ROTATION]
    if "log_scales" in fields:
        names += ["scale", EXACT_LOG_SCALE]
    if "f_dc" in fields or "opacity" in fields:
        names += [BASE, EXACT_OPACITY]
    if "f_rest" in fields:
        names += [sh_name(k) for k in range(sh_coefficients(record))]
    if "normals" in fields and record["has_normals"]:
        names.append(NORMAL)
    return names


# --- attribute access ------------------------------------------------------------------------


def read_positions(data):
    out = np.empty((count(data), 3), dtype=np.float32)
    read_attribute(data, "position", out)
    return out


def write_positions(data, positions):
    write_attribute(data, "position", "FLOAT_VECTOR", np.ascontiguousarray(positions, dtype=np.float32))


# --- the layout record of an object Blender made ---------------------------------------------


def extra_attributes(data):
    """[(name, PLY type)] of the point attributes that are neither Blender's nor ARAP-GS's."""
    found = []
    for attr in data.attributes:
        name = attr.name
        if (attr.domain != "POINT" or name.startswith((".", "radiance:", lay.RESERVED_PREFIX)) or name in _BUILTIN_NAMES
                or attr.data_type not in _PLY_NAMED_TYPES or not name.isidentifier()):
            continue
        found.append((name, _PLY_NAMED_TYPES[attr.data_type]))
    return found


def coefficient_count(data):
    m = 0
    while data.attributes.get(sh_name(m)) is not None:
        m += 1
    return m


def record_from_attributes(data):
    """The layout record of a splat point cloud that ARAP-GS did not import (standard order)."""
    degree = sa.sh_degree_of(coefficient_count(data))
    has_normals = data.attributes.get(NORMAL) is not None
    names = list(cols.POSITION_NAMES) + cols.standard_column_names(degree, has_normals)
    return {"sh_degree": degree, "has_normals": has_normals, "header_lines": [],
            "properties": [[n, "float"] for n in names] + [list(p) for p in extra_attributes(data)]}


# --- scenes ----------------------------------------------------------------------------------


def fill(data, scene, record):
    """Every attribute of ``scene`` into an empty splat point cloud, exact columns included."""
    if scene.count:
        data.resize(scene.count)
    write_scene(data, scene, record, ("means", "rotations", "log_scales", "f_dc", "opacity", "f_rest", "normals"),
                exact=True)
    types = dict(record["properties"])
    for name in scene.extra_names:
        ply_type = types.get(name, "float")
        write_attribute(data, name, lay.attribute_type(ply_type), lay.to_storage(scene.extra(name), ply_type))


def keeps_exact(data):
    return data.attributes.get(EXACT_OPACITY) is not None


def write_scene(data, scene, record, fields, exact=None):
    """Writes the named Scene fields into the built-ins (and the exact columns the object keeps).

    One attribute (or a group of SH planes) at a time through one reused buffer: the conversion
    never holds a second scene's worth of arrays.
    """
    if scene.count != count(data):
        raise ValueError(f"scene has {scene.count} Gaussians, {data.name!r} has {count(data)}")
    exact = keeps_exact(data) if exact is None else exact
    names = [n for n in attribute_names(record, fields) if exact or n not in (EXACT_ROTATION, EXACT_LOG_SCALE,
                                                                               EXACT_OPACITY)]
    if names == ["position"]:  # a live step: no conversion needed
        write_positions(data, scene.means)
        data.update_tag()
        return
    n, m = scene.count, sh_coefficients(record)
    stream = _StreamBuffer(n, m)
    planes = [int(name[len("radiance:sh_"):]) for name in names if name.startswith("radiance:sh_")]
    converted = [name for name in names if name in _BUFFER and name != "position"]
    buffers = stream.views({_BUFFER[name]: sa.buffer_shapes(n, m)[_BUFFER[name]] for name in converted})
    if buffers:
        sa.to_splat_attributes(scene, buffers)  # one pass for them all
    for name in names:
        if name == "position":
            write_positions(data, scene.means)
        elif name == NORMAL:
            write_attribute(data, NORMAL, _TYPES[NORMAL], scene.normals)
        elif name in converted:
            write_attribute(data, name, _TYPES[name], buffers[_BUFFER[name]])
    for first, group in stream.plane_groups(planes):
        sa.to_splat_attributes(scene, {"sh": group}, sh_first=first)
        for i in range(group.shape[0]):
            write_attribute(data, sh_name(first + i), "FLOAT_VECTOR", group[i])
    data.update_tag()


# Floats per Gaussian of the built-ins and exact columns but position (rotation 4 + 4, scale 3 + 3,
# base 4 + opacity 1): converted together in one pass.
_PER_GAUSSIAN_BUILTINS = 19


class _StreamBuffer:
    """One float32 buffer that the attributes of a conversion pass through in turns (the built-ins
    together, then groups of SH planes), allocated once per read or write: fresh pages are slow to
    touch, and a full set of attribute arrays would be a second copy of the scene."""

    def __init__(self, n, m):
        self.n = n
        self.group = _planes_per_group(m)
        self.flat = np.empty(max(_PER_GAUSSIAN_BUILTINS, 3 * self.group) * n, dtype=np.float32)

    def views(self, shapes):
        """{name: array of its shape}, side by side in the buffer."""
        out, offset = {}, 0
        for name, shape in shapes.items():
            size = int(np.prod(shape))
            out[name] = self.flat[offset:offset + size].reshape(shape)
            offset += size
        return out

    def view(self, shape):
        return self.views({"": shape})[""]

    def plane_groups(self, planes):
        """(first plane, (g, N, 3) view) for runs of consecutive planes, at most ``group`` each."""
        runs = []
        for k in sorted(planes):
            if runs and runs[-1][1] == k and runs[-1][1] - runs[-1][0] < self.group:
                runs[-1][1] = k + 1
            else:
                runs.append([k, k + 1])
        return [(first, self.view((end - first, self.n, 3))) for first, end in runs]


def _planes_per_group(m):
    """SH planes converted together: about five (a group's pass over f_rest serves them all) in
    groups of equal size."""
    if m == 0:
        return 0
    groups = -(-m // 5)
    return -(-m // groups)


def _source(data, rest, name):
    """Where an attribute is read from: the rest copy when it holds it, else the object's data."""
    return rest if rest is not None and rest.attributes.get(name) is not None else data


def _read_into_scene(data, record, rest, scene):
    """Fills the scene from the built-ins and exact columns (each from ``rest`` when it holds it),
    one attribute at a time through one buffer; returns the counts of exact values ignored."""
    n, m = count(data), sh_coefficients(record)
    shapes = sa.buffer_shapes(n, m)
    stream = _StreamBuffer(n, m)
    if not read_attribute(_source(data, rest, "position"), "position", scene.means):
        raise ValueError(f"splat object data {data.name!r} has no 'position' attribute")
    pairs = (("rotation", EXACT_ROTATION), ("scale", EXACT_LOG_SCALE), (BASE, EXACT_OPACITY))
    sources = {name: _source(data, rest, name) for name, _ in pairs}
    # An exact column is read with its built-in's source, or not at all.
    kept = [exact for name, exact in pairs if sources[name].attributes.get(exact) is not None]
    wanted = [name for name, _ in pairs] + kept
    buffers = stream.views({_BUFFER[name]: shapes[_BUFFER[name]] for name in wanted})
    for name, exact in pairs:
        if not read_attribute(sources[name], name, buffers[_BUFFER[name]]):
            buffers[_BUFFER[name]][:] = _DEFAULTS[name]
        if exact in kept:
            read_attribute(sources[name], exact, buffers[_BUFFER[exact]])
    ignored = sa.fill_scene_from_splat_attributes(scene, buffers)  # one pass for them all
    for first, group in stream.plane_groups(range(m)):
        for i in range(group.shape[0]):
            name = sh_name(first + i)
            if not read_attribute(_source(data, rest, name), name, group[i]):
                raise ValueError(f"splat object data {data.name!r} has no {name!r} attribute")
        sa.fill_scene_from_splat_attributes(scene, {"sh": group}, sh_first=first)
    return ignored


def read_scene(data, record, rest=None):
    """(Scene, warnings): the object's Gaussians; positions and deformed fields from ``rest``."""
    n, m = count(data), sh_coefficients(record)
    scene = sa.new_scene(n, sa.sh_degree_of(m), record["has_normals"])
    ignored = _read_into_scene(data, record, rest, scene)
    if record["has_normals"]:
        if not read_attribute(_source(data, rest, NORMAL), NORMAL, scene.normals):
            scene.normals[:] = 0.0
    for name, ply_type in lay.extra_properties(record):
        attr = data.attributes.get(name)
        if attr is None:
            raise ValueError(f"splat object data {data.name!r} has no attribute {name!r} (a property of its source)")
        buffer = lay.storage_buffer(scene.count, ply_type)
        attr.data.foreach_get(VALUE_KEY[attr.data_type], buffer)
        scene.set_extra(name, lay.from_storage(buffer, ply_type))
    warnings = [f"{count_:,} Gaussians' {what} changed in Blender since import: read from Blender's values"
                for what, count_ in (("rotations", ignored["rotation"]), ("scales", ignored["log_scale"]),
                                     ("opacities", ignored["opacity"])) if count_]
    return scene, warnings


# --- rest copies -----------------------------------------------------------------------------


def _copy_attribute(source, target, name, buffer):
    """Copies a point attribute through ``buffer`` (float32, at least four values per point)."""
    attr = source.attributes.get(name)
    if attr is None:
        return
    data_type = attr.data_type
    width = 4 if data_type in ("FLOAT4", "QUATERNION") else 3 if data_type == "FLOAT_VECTOR" else 1
    values = buffer[:width * len(attr.data)]
    attr.data.foreach_get(VALUE_KEY[data_type], values)
    write_attribute(target, name, data_type, values)


def _copy_buffer(data):
    return np.empty(4 * count(data), dtype=np.float32)


def new_rest(data, record, fields, name):
    """A point cloud (not drawn as splats) holding copies of the named fields' attributes."""
    rest = new_plain_data(name)
    if count(data):
        rest.resize(count(data))
    buffer = _copy_buffer(data)
    for attribute in attribute_names(record, fields):
        _copy_attribute(data, rest, attribute, buffer)
    return rest


def restore_rest(data, rest, record, fields):
    buffer = _copy_buffer(data)
    for attribute in attribute_names(record, fields):
        _copy_attribute(rest, data, attribute, buffer)
    data.update_tag()


# --- selection -------------------------------------------------------------------------------


def selected(obj):
    """(N,) bool: the points selected in edit mode (Blender's ``.selection`` attribute)."""
    data = obj.data
    flags = np.zeros(count(data), dtype=bool)
    attr = data.attributes.get(".selection")
    if attr is not None:
        attr.data.foreach_get("value", flags)
    return flags
