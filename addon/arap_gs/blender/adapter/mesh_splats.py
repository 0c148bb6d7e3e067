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
    from ...native import core

    mesh.vertices.add(scene.count)
    write_positions(mesh, scene.means)
    in_blocks = _field_columns(record, float_only=True)
    _write_blocks(mesh, scene, in_blocks, core())
    blocked = {name for entries in in_blocks.values() for _, name, _ in entries}
    types = dict(record["properties"])
    for name, values in cols.scene_columns(scene, skip=blocked).items():
        ply_type = types.get(name, "float")
        write_attribute(mesh, name, lay.attribute_type(ply_type), lay.to_storage(values, ply_type))
    write_display_attributes(mesh, scene.f_dc, scene.opacity, scene.log_scales, scene.rotations)
    mesh.update()


def _write_blocks(mesh, scene, field_columns, core):
    """Writes the given float columns of the scene's fields, a block of rows at a time."""
    if not field_columns:
        return
    block = np.empty((_ROWS_PER_BLOCK, scene.count), dtype=np.float32)
    for field, entries in field_columns.items():
        for first, run in _blocks(entries, _ROWS_PER_BLOCK):
            rows = block[:len(run)]
            core.scene_columns_to_rows(scene, field, first, rows)
            for row, (_, name, _) in zip(rows, run):
                write_attribute(mesh, name, "FLOAT", row)


def write_display_attributes(mesh, f_dc, opacity, log_scales, rotations):
    derived = disp.display_attributes(f_dc, opacity, log_scales, rotations)
    for name, data_type in disp.DISPLAY_ATTRIBUTES.items():
        write_attribute(mesh, name, data_type, derived[name])


# Columns copied between the mesh and a scene field at a time: one block of this many rows of N
# floats is the only buffer a read or write holds beside the scene.
_ROWS_PER_BLOCK = 15


def _field_widths(record):
    """Components per Gaussian of each Scene field a record's scene has."""
    widths = {"f_dc": 3, "f_rest": cols.REST_COUNT_FOR_DEGREE[int(record["sh_degree"])], "opacity": 1,
              "log_scales": 3, "rotations": 4}
    if record["has_normals"]:
        widths["normals"] = 3
    return widths


def _field_columns(record, float_only=False):
    """{Scene field: [(component, PLY name, PLY type)] in component order} of the record's standard
    properties but x, y, z that its scene holds (``float_only``: those stored as floats)."""
    widths = _field_widths(record)
    fields = {}
    for name, ply_type in record["properties"]:
        slot = cols.column_slot(name)
        if slot is None or name in cols.POSITION_NAMES:
            continue
        field, component = slot
        component = component or 0
        if component >= widths.get(field, 0) or (float_only and lay.canonical_type(ply_type) != "float"):
            continue
        fields.setdefault(field, []).append((component, name, ply_type))
    return {field: sorted(entries) for field, entries in fields.items()}


def _blocks(entries, rows):
    """Runs of at most ``rows`` entries with consecutive components: (first component, entries)."""
    runs = []
    for entry in entries:
        if runs and runs[-1][1][-1][0] + 1 == entry[0] and len(runs[-1][1]) < rows:
            runs[-1][1].append(entry)
        else:
            runs.append((entry[0], [entry]))
    return runs


def _check_complete(record):
    """The record has every standard column its SH degree and normals need (as scene_from_columns)."""
    wanted = cols.standard_column_names(int(record["sh_degree"]), bool(record["has_normals"]))
    present = {name for name, _ in record["properties"]}
    missing = [n for n in wanted if n not in present]
    if missing:
        raise ValueError(f"splat attributes missing: {', '.join(missing[:5])}")


def read_scene(mesh, record, rest=None):
    """(Scene, warnings): positions and the rest's columns from ``rest`` when given.

    The columns pass into the scene a block of rows at a time (no per-column arrays, no
    second copy of the scene).
    """
    from ...native import core

    _check_complete(record)
    n = len(mesh.vertices)
    scene = core().Scene(n, int(record["sh_degree"]), bool(record["has_normals"]))
    compat.get_vertex_positions(rest if rest is not None else mesh, scene.means.reshape(-1))
    block = np.empty((_ROWS_PER_BLOCK, n), dtype=np.float32)
    for field, entries in _field_columns(record).items():
        for first, run in _blocks(entries, _ROWS_PER_BLOCK):
            rows = block[:len(run)]
            for row, (_, name, ply_type) in zip(rows, run):
                source = rest if rest is not None and rest.attributes.get(name) is not None else mesh
                if lay.canonical_type(ply_type) == "float":
                    read_attribute(source, name, row)
                else:
                    row[:] = lay.from_storage(read_attribute(source, name, lay.storage_buffer(n, ply_type)), ply_type)
            core().rows_to_scene_columns(scene, field, first, rows)
    for name, ply_type in record["properties"]:
        if cols.column_slot(name) is None and name not in cols.POSITION_NAMES:
            source = rest if rest is not None and rest.attributes.get(name) is not None else mesh
            values = lay.from_storage(read_attribute(source, name, lay.storage_buffer(n, ply_type)), ply_type)
            scene.set_extra(name, np.ascontiguousarray(values))
    return scene, []


def columns_of_fields(record, fields):
    """The record's PLY columns that hold the given Scene fields."""
    names = []
    for name, _ in record["properties"]:
        slot = cols.column_slot(name)
        if slot is not None and slot[0] in fields:
            names.append(name)
    return names


def write_scene(mesh, scene, record, fields):
    """Writes the named Scene fields (same count and layout) into the mesh, a block of columns at a time."""
    from ...native import core

    if scene.count != len(mesh.vertices):
        raise ValueError(f"scene has {scene.count} Gaussians, {mesh.name!r} has {len(mesh.vertices)}")
    if "means" in fields:
        write_positions(mesh, scene.means)
    _write_blocks(mesh, scene, {field: entries for field, entries in _field_columns(record).items()
                                if field in fields}, core())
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
    buffer = np.empty(n, dtype=np.float32)  # one buffer for every column: fresh pages are slow to touch
    for column in columns_of_fields(record, fields):
        write_attribute(rest, column, "FLOAT", read_attribute(mesh, column, buffer))
    return rest


def restore_rest(mesh, rest, record, fields):
    """Copies what :func:`new_rest` kept back into ``mesh`` (the named fields' columns that ``rest``
    holds: a rest made by an older version holds fewer)."""
    n = len(mesh.vertices)
    write_positions(mesh, read_positions(rest))
    buffer = np.empty(n, dtype=np.float32)
    for column in columns_of_fields(record, fields):
        if rest.attributes.get(column) is not None:
            write_attribute(mesh, column, "FLOAT", read_attribute(rest, column, buffer))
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
