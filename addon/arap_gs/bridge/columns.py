"""A scene as named per-Gaussian columns: one (N,) array per PLY property.

Blender stores a splat as one point attribute per PLY property, under the
property's own name, so this module converts between a :class:`arap_gs.Scene`
(grouped arrays) and a dict ``{ply_name: (N,) array}`` — in the PLY's own frame
and units (before activation), nothing interpreted.

The positions ``x, y, z`` are not columns: they are the mesh's vertex
positions, read and written as one (N, 3) array.
"""

import numpy as np

# Standard property -> (Scene attribute, component).
_FIXED = {
    "nx": ("normals", 0), "ny": ("normals", 1), "nz": ("normals", 2),
    "f_dc_0": ("f_dc", 0), "f_dc_1": ("f_dc", 1), "f_dc_2": ("f_dc", 2),
    "opacity": ("opacity", None),
    "scale_0": ("log_scales", 0), "scale_1": ("log_scales", 1), "scale_2": ("log_scales", 2),
    "rot_0": ("rotations", 0), "rot_1": ("rotations", 1), "rot_2": ("rotations", 2),
    "rot_3": ("rotations", 3),
}
POSITION_NAMES = ("x", "y", "z")
REST_COUNT_FOR_DEGREE = (0, 9, 24, 45)


def standard_column_names(sh_degree, has_normals):
    """Standard property names except x, y, z, in the reference writer's order."""
    names = ["nx", "ny", "nz"] if has_normals else []
    names += ["f_dc_0", "f_dc_1", "f_dc_2"]
    names += [f"f_rest_{i}" for i in range(REST_COUNT_FOR_DEGREE[sh_degree])]
    names += ["opacity", "scale_0", "scale_1", "scale_2", "rot_0", "rot_1", "rot_2", "rot_3"]
    return names


def column_slot(name):
    """(Scene attribute, component) of a standard property, None for an extra one.

    ``f_rest_<k>`` counts only with a canonical decimal suffix, as in the engine.
    """
    if name in _FIXED:
        return _FIXED[name]
    suffix = name[len("f_rest_"):] if name.startswith("f_rest_") else ""
    if suffix.isdigit() and (suffix == "0" or not suffix.startswith("0")):
        return ("f_rest", int(suffix))
    return None


def scene_columns(scene, skip=()):
    """``{name: (N,) array}`` of every property but x, y, z (standard then extras) not in ``skip``.

    Arrays are C-contiguous (ready for ``foreach_set``); extras keep their dtype.
    Each grouped attribute is transposed once, so a column is a contiguous row
    of that copy (a strided column copy per property is many times slower).
    """
    columns = {}
    rows = {}
    for name in standard_column_names(scene.sh_degree, scene.has_normals):
        if name in skip:
            continue
        field, component = column_slot(name)
        if component is None:
            columns[name] = np.ascontiguousarray(getattr(scene, field), dtype=np.float32)
            continue
        if field not in rows:
            rows[field] = np.ascontiguousarray(getattr(scene, field).T, dtype=np.float32)
        columns[name] = rows[field][component]
    for name in scene.extra_names:
        if name not in skip:
            columns[name] = np.ascontiguousarray(scene.extra(name))
    return columns


def stack_field(columns, names, count):
    """(N, len(names)) float32 array of the named columns side by side."""
    out = np.empty((count, len(names)), dtype=np.float32)
    for j, name in enumerate(names):
        out[:, j] = columns[name]
    return out


def scene_from_columns(positions, columns, record):
    """Builds a Scene from positions (N, 3) and columns, laid out as ``record`` says.

    ``record`` is a :mod:`arap_gs.bridge.layout` record (SH degree, normals, the
    source file's property order and types); missing standard columns are an
    error naming the property.
    """
    from ..scene import scene_from_arrays

    positions = np.asarray(positions, dtype=np.float32)
    count = positions.shape[0]
    degree = int(record["sh_degree"])
    wanted = standard_column_names(degree, bool(record["has_normals"]))
    missing = [n for n in wanted if n not in columns]
    if missing:
        raise ValueError(f"splat attributes missing: {', '.join(missing[:5])}")
    rest_names = [f"f_rest_{i}" for i in range(REST_COUNT_FOR_DEGREE[degree])]
    scene = scene_from_arrays(
        positions,
        f_dc=stack_field(columns, ["f_dc_0", "f_dc_1", "f_dc_2"], count),
        opacity=columns["opacity"],
        log_scales=stack_field(columns, ["scale_0", "scale_1", "scale_2"], count),
        rotations=stack_field(columns, ["rot_0", "rot_1", "rot_2", "rot_3"], count),
        f_rest=stack_field(columns, rest_names, count) if rest_names else None,
        normals=stack_field(columns, ["nx", "ny", "nz"], count) if record["has_normals"] else None,
    )
    for name, ply_type in record["properties"]:
        if column_slot(name) is None and name not in POSITION_NAMES:
            scene.set_extra(name, np.ascontiguousarray(columns[name]))
    return scene
