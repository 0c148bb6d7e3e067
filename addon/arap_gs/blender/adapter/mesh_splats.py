"""Splats stored in a mesh (every Blender version; the only storage below 5.3): the
vertices are the Gaussian centres and every PLY property is a point attribute under
its PLY name (bridge.layout says how each type is stored). A Geometry Nodes modifier
draws them (adapter.display) from derived display attributes ``arapgs_*``
(bridge.display).

The functions here are one of the two splat storages that adapter.splat_object
dispatches to (the other is adapter.native_splats); both take and return the same
things: datablocks, layout records, arap_gs.Scene objects and field names
(splat_object.FIELDS). Arrays move with ``foreach_set`` / ``foreach_get`` only.
"""

import numpy as np

from ...bridge import columns as cols
from ...bridge import display as disp
from ...bridge import layout as lay
from .. import compat
from . import attributes
from .attributes import write_attribute

# Scene fields whose change the display attributes follow.
_DISPLAYED = {"f_dc", "opacity", "log_scales", "rotations"}


def new_data(name):
    import bpy

    return bpy.data.meshes.new(name)


def remove_data(data):
    import bpy

    bpy.data.meshes.remove(data)


def count(data):
    return len(data.vertices)


# --- attribute access ------------------------------------------------------------------------


def read_attribute(mesh, name, buffer):
    """Fills ``buffer`` (flat, the attribute's storage dtype) from a point attribute; ValueError if missing."""
    if not attributes.read_attribute(mesh, name, buffer):
        raise ValueError(f"splat mesh {mesh.name!r} has no attribute {name!r}")
    return buffer


def read_float_column(mesh, name, n):
    return read_attribute(mesh, name, np.empty(n, dtype=np.float32))


def read_positions(mesh):
    """(N, 3) float32 vertex positions."""
    n = len(mesh.vertices)
    flat = np.empty(3 * n, dtype=np.float32)
    compat.get_vertex_positions(mesh, flat)
    return flat.reshape(n, 3)


def write_positions(mesh, positions):
    compat.set_vertex_positions(mesh, np.ascontiguousarray(positions, dtype=np.float32))


# --- scenes ----------------------------------------------------------------------------------


def fill(mesh, scene, record):
    """Vertices at the Gaussian centres; one attribute per PLY property; display attributes."""
    mesh.vertices.add(scene.count)
    write_positions(mesh, scene.means)
    types = dict(record["properties"])
    for name, values in cols.scene_columns(scene).items():
        ply_type = types.get(name, "float")
        write_attribute(mesh, name, lay.attribute_type(ply_type), lay.to_storage(values, ply_type))
    write_display_attributes(mesh, scene.f_dc, scene.opacity, scene.log_scales, scene.rotations)
    mesh.update()


def write_display_attributes(mesh, f_dc, opacity, log_scales, rotations):
    derived = disp.display_attributes(f_dc, opacity, log_scales, rotations)
    for name, data_type in disp.DISPLAY_ATTRIBUTES.items():
        write_attribute(mesh, name, data_type, derived[name])


def read_columns(mesh, record, rest=None):
    """``{ply name: (N,) array in the PLY dtype}`` of every property but x, y, z.

    Columns that ``rest`` holds are read from it instead.
    """
    n = len(mesh.vertices)
    out = {}
    for name, ply_type in record["properties"]:
        if name in cols.POSITION_NAMES:
            continue
        source = rest if rest is not None and rest.attributes.get(name) is not None else mesh
        buffer = read_attribute(source, name, lay.storage_buffer(n, ply_type))
        out[name] = lay.from_storage(buffer, ply_type)
    return out


def read_scene(mesh, record, rest=None):
    """(Scene, warnings): positions and the rest's columns from ``rest`` when given."""
    positions = read_positions(rest if rest is not None else mesh)
    return cols.scene_from_columns(positions, read_columns(mesh, record, rest), record), []


def columns_of_fields(record, fields):
    """The record's PLY columns that hold the given Scene fields."""
    names = []
    for name, _ in record["properties"]:
        slot = cols.column_slot(name)
        if slot is not None and slot[0] in fields:
            names.append(name)
    return names


def write_scene(mesh, scene, record, fields):
    """Writes the named Scene fields (same count and layout) into the mesh."""
    if scene.count != len(mesh.vertices):
        raise ValueError(f"scene has {scene.count} Gaussians, {mesh.name!r} has {len(mesh.vertices)}")
    if "means" in fields:
        write_positions(mesh, scene.means)
    names = columns_of_fields(record, fields)
    if names:
        columns = cols.scene_columns(scene)
        for name in names:
            write_attribute(mesh, name, "FLOAT", columns[name])
    if _DISPLAYED & set(fields):
        write_display_attributes(mesh, scene.f_dc, scene.opacity, scene.log_scales, scene.rotations)
    mesh.update()


def refresh_display(mesh):
    """Recomputes the display attributes from the mesh's PLY columns."""
    n = len(mesh.vertices)
    get = lambda names: np.stack([read_float_column(mesh, k, n) for k in names], axis=1)  # noqa: E731
    write_display_attributes(mesh, get(["f_dc_0", "f_dc_1", "f_dc_2"]), read_float_column(mesh, "opacity", n),
                             get(["scale_0", "scale_1", "scale_2"]), get(["rot_0", "rot_1", "rot_2", "rot_3"]))


# --- rest copies -----------------------------------------------------------------------------


def new_rest(mesh, record, fields, name):
    """A new mesh holding the positions and the named fields' columns of ``mesh``."""
    n = len(mesh.vertices)
    rest = new_data(name)
    rest.vertices.add(n)
    write_positions(rest, read_positions(mesh))
    for column in columns_of_fields(record, fields):
        write_attribute(rest, column, "FLOAT", read_float_column(mesh, column, n))
    return rest


def restore_rest(mesh, rest, record, fields):
    """Copies what :func:`new_rest` kept back into ``mesh`` (the named fields' columns that ``rest``
    holds: a rest made by an older version holds fewer)."""
    n = len(mesh.vertices)
    write_positions(mesh, read_positions(rest))
    for column in columns_of_fields(record, fields):
        if rest.attributes.get(column) is not None:
            write_attribute(mesh, column, "FLOAT", read_float_column(rest, column, n))
    refresh_display(mesh)
    mesh.update()


# --- selection -------------------------------------------------------------------------------


def selected(obj):
    """(N,) bool: the vertices selected in edit mode (or at the last edit-mode selection)."""
    if obj.mode == "EDIT":
        obj.update_from_editmode()
    mesh = obj.data
    flags = np.zeros(len(mesh.vertices), dtype=bool)
    mesh.vertices.foreach_get("select", flags)
    return flags
