"""Splat objects: a mesh whose vertices are the Gaussian centres and whose
point attributes are the PLY properties, under their PLY names.

Frames: vertex positions and every attribute are in the file's own axes (the
object's local frame); an axis conversion, if any, is the object's rotation.
Arrays move with ``foreach_set`` / ``foreach_get`` only (no per-point loops).

Attributes of a splat mesh:
    <ply name>                 one per PLY property except x, y, z (see bridge.layout)
    arapgs_color ...           display attributes (bridge.display)

While an edit exists, the rest state lives in a second mesh datablock (the
object's ``arap_gs.rest_mesh``: its vertices are the rest positions, its
attributes the rest values of the columns a deformation changes). No object
uses that mesh, so the depsgraph never copies or evaluates it: live updates
pay only for the displayed mesh. It is saved with the .blend and restored by
undo like any datablock.
"""

import numpy as np

from ...bridge import columns as cols
from ...bridge import display as disp
from ...bridge import layout as lay
from .. import compat

REST_MESH_SUFFIX = ".arapgs_rest"
# Reserved attribute names: a PLY property may not use them.
RESERVED_PREFIX = "arapgs_"
_VALUE_KEY = {"FLOAT": "value", "INT": "value", "INT8": "value", "FLOAT_VECTOR": "vector",
              "FLOAT_COLOR": "color"}
_WIDTH = {"FLOAT_VECTOR": 3, "FLOAT_COLOR": 4}


def settings(obj):
    return compat.object_settings(obj, "arap_gs")


def is_splat(obj):
    return obj is not None and obj.type == "MESH" and settings(obj).is_splat


def record(obj):
    """The source-layout record of a splat object (ValueError if it is not one)."""
    if obj is None or obj.type != "MESH":
        raise ValueError("select a Gaussian splat object")
    return lay.record_from_json(settings(obj).layout_json)


def count(obj):
    return len(obj.data.vertices)


# --- attribute access ------------------------------------------------------------------------


def write_attribute(mesh, name, data_type, values):
    """Creates or replaces a point attribute and fills it from a contiguous array."""
    attr = mesh.attributes.get(name)
    if attr is not None and (attr.data_type != data_type or attr.domain != "POINT"):
        mesh.attributes.remove(attr)
        attr = None
    if attr is None:
        attr = mesh.attributes.new(name, data_type, "POINT")
    attr.data.foreach_set(_VALUE_KEY[data_type], np.ascontiguousarray(values).reshape(-1))


def read_attribute(mesh, name, buffer):
    """Fills ``buffer`` (flat, the attribute's storage dtype) from a point attribute."""
    attr = mesh.attributes.get(name)
    if attr is None:
        raise ValueError(f"splat mesh {mesh.name!r} has no attribute {name!r}")
    attr.data.foreach_get(_VALUE_KEY[attr.data_type], buffer)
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
    mesh.update()


# --- scene <-> object ------------------------------------------------------------------------


def check_property_names(record_):
    for name, _ in record_["properties"]:
        if name.startswith(RESERVED_PREFIX):
            raise ValueError(f"PLY property {name!r} uses the prefix {RESERVED_PREFIX!r} reserved by ARAP-GS")


def fill_mesh(mesh, scene, record_):
    """Vertices at the Gaussian centres; one attribute per PLY property; display attributes."""
    mesh.vertices.add(scene.count)
    compat.set_vertex_positions(mesh, np.ascontiguousarray(scene.means, dtype=np.float32))
    types = dict(record_["properties"])
    for name, values in cols.scene_columns(scene).items():
        ply_type = types.get(name, "float")
        write_attribute(mesh, name, lay.attribute_type(ply_type), lay.to_storage(values, ply_type))
    write_display_attributes(mesh, scene.f_dc, scene.opacity, scene.log_scales, scene.rotations)
    mesh.update()


def write_display_attributes(mesh, f_dc, opacity, log_scales, rotations):
    derived = disp.display_attributes(f_dc, opacity, log_scales, rotations)
    for name, data_type in disp.DISPLAY_ATTRIBUTES.items():
        write_attribute(mesh, name, data_type, derived[name])


def read_columns(mesh, record_, rest_mesh=None):
    """``{ply name: (N,) array in the PLY dtype}`` of every property but x, y, z.

    Columns that ``rest_mesh`` holds are read from it instead.
    """
    n = len(mesh.vertices)
    out = {}
    for name, ply_type in record_["properties"]:
        if name in cols.POSITION_NAMES:
            continue
        source = mesh
        if rest_mesh is not None and rest_mesh.attributes.get(name) is not None:
            source = rest_mesh
        buffer = read_attribute(source, name, lay.storage_buffer(n, ply_type))
        out[name] = lay.from_storage(buffer, ply_type)
    return out


def scene_from_object(obj, rest=False, keep_layout=True, mesh=None):
    """An arap_gs.Scene of the object's data (local frame), current or rest state.

    With ``keep_layout`` the scene carries the source file's layout, so that
    saving an unedited object reproduces its file. ``mesh`` reads another copy
    of the object's mesh (the render thread reads the depsgraph's evaluated
    copy, never the original that the interface may be changing).
    """
    record_ = record(obj)
    mesh = obj.data if mesh is None else mesh
    rest_mesh = rest_mesh_of(obj) if rest else None
    positions = read_positions(rest_mesh if rest_mesh is not None else mesh)
    scene = cols.scene_from_columns(positions, read_columns(mesh, record_, rest_mesh), record_)
    if keep_layout:
        scene.source_layout = lay.source_layout(record_)
    return scene


def deformed_columns(record_):
    """The PLY columns a deformation may change: normals, SH bands 1-3, scales, rotations."""
    names = []
    for name, _ in record_["properties"]:
        slot = cols.column_slot(name)
        if slot is not None and slot[0] in ("normals", "f_rest", "log_scales", "rotations"):
            names.append(name)
    return names


def write_deformed_scene(obj, scene, positions_only=False):
    """Writes a deformed scene (same count and layout) into the current attributes."""
    mesh = obj.data
    if scene.count != len(mesh.vertices):
        raise ValueError(f"deformed scene has {scene.count} Gaussians, {obj.name!r} has {len(mesh.vertices)}")
    compat.set_vertex_positions(mesh, np.ascontiguousarray(scene.means, dtype=np.float32))
    if not positions_only:
        record_ = record(obj)
        columns = cols.scene_columns(scene)
        for name in deformed_columns(record_):
            write_attribute(mesh, name, "FLOAT", columns[name])
        write_display_attributes(mesh, scene.f_dc, scene.opacity, scene.log_scales, scene.rotations)
    mesh.update()


# --- rest copies -----------------------------------------------------------------------------


def rest_mesh_of(obj):
    """The object's rest-state mesh, or None when it is not edited (or the rest does not fit)."""
    rest = settings(obj).rest_mesh
    if rest is None or len(rest.vertices) != len(obj.data.vertices):
        return None
    return rest


def has_rest_copies(obj):
    return rest_mesh_of(obj) is not None


def ensure_rest_copies(obj):
    """Copies positions and the deformable columns into a rest mesh once, before the first edit."""
    import bpy

    if has_rest_copies(obj):
        return
    mesh = obj.data
    n = len(mesh.vertices)
    rest = bpy.data.meshes.new(mesh.name + REST_MESH_SUFFIX)
    rest.vertices.add(n)
    compat.set_vertex_positions(rest, read_positions(mesh))
    for name in deformed_columns(record(obj)):
        write_attribute(rest, name, "FLOAT", read_float_column(mesh, name, n))
    settings(obj).rest_mesh = rest


def restore_rest(obj):
    """Puts the rest state back into the current attributes and drops the rest mesh."""
    import bpy

    rest = rest_mesh_of(obj)
    if rest is None:
        return False
    mesh = obj.data
    n = len(mesh.vertices)
    compat.set_vertex_positions(mesh, read_positions(rest))
    for name in deformed_columns(record(obj)):
        write_attribute(mesh, name, "FLOAT", read_float_column(rest, name, n))
    settings(obj).rest_mesh = None
    if rest.users == 0:  # another object (a duplicate) may still use the same rest
        bpy.data.meshes.remove(rest)
    refresh_display(obj)
    mesh.update()
    return True


def refresh_display(obj):
    """Recomputes the display attributes from the current PLY columns."""
    mesh = obj.data
    n = len(mesh.vertices)
    get = lambda names: np.stack([read_float_column(mesh, k, n) for k in names], axis=1)  # noqa: E731
    write_display_attributes(mesh, get(["f_dc_0", "f_dc_1", "f_dc_2"]), read_float_column(mesh, "opacity", n),
                             get(["scale_0", "scale_1", "scale_2"]), get(["rot_0", "rot_1", "rot_2", "rot_3"]))


# --- creation --------------------------------------------------------------------------------

# Object rotations that bring a file's up axis to Blender's +Z (the data stay in the file's axes).
AXIS_ROTATIONS = {
    "NONE": (0.0, 0.0, 0.0),
    "Y_DOWN": (-np.pi / 2, 0.0, 0.0),  # COLMAP / 3DGS captures: -Y is up
    "Y_UP": (np.pi / 2, 0.0, 0.0),     # Y-up tools (glTF-like frames)
}


def axis_matrix(axis):
    """(4, 4) object matrix of an import axis conversion."""
    rx = AXIS_ROTATIONS[axis][0]
    c, s = np.cos(rx), np.sin(rx)
    m = np.eye(4)
    m[1:3, 1:3] = [[c, -s], [s, c]]
    return m


def data_transform(obj):
    """(4, 4) transform taking the object's data to the file's axes as placed in the scene.

    That is the object's world matrix with the import axis conversion taken
    out: identity for an object left where it was imported, so export then
    writes the data unchanged.
    """
    world = np.array(obj.matrix_world, dtype=np.float64)
    m = np.linalg.inv(axis_matrix(settings(obj).import_axis)) @ world
    m[np.abs(m) < 1e-12] = 0.0
    return m


def new_edit_token(obj):
    import uuid

    settings(obj).edit_token = uuid.uuid4().hex


def create_splat_object(scene, name, collection, source_path="", axis="NONE", quality=False):
    """A new splat object holding ``scene`` (arap_gs.Scene), linked into ``collection``."""
    import bpy

    from . import display

    record_ = lay.scene_record(scene)
    check_property_names(record_)
    mesh = compat.new_splat_container(name)
    fill_mesh(mesh, scene, record_)
    obj = bpy.data.objects.new(name, mesh)
    collection.objects.link(obj)
    s = settings(obj)
    s.is_splat = True
    s.source_path = source_path
    s.layout_json = lay.record_to_json(record_)
    s.display_quality = quality
    s.import_axis = axis
    new_edit_token(obj)
    obj.rotation_euler = AXIS_ROTATIONS[axis]
    display.add_display(obj, quality, s.splat_size)
    return obj
