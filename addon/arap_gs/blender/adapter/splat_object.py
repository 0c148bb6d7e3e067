"""Splat objects: Blender objects holding a Gaussian splat scene, in one of two storages:

    native   Blender 5.3+'s own splat point clouds (adapter.native_splats): Blender draws
             them; objects made by Blender's PLY / SPZ importers are splat objects too
    mesh     a mesh of Gaussian centres with one attribute per PLY property and a
             Geometry Nodes display (adapter.mesh_splats): below 5.3, and .blend files
             made there

New objects use the native storage where Blender has it. Everything else in the add-on
goes through the functions here, which dispatch on the object's storage.

Frames: positions and every attribute are in the data's own axes (the object's local
frame); an import axis conversion is the object's rotation.

While an edit exists, the rest state lives in a second datablock of the same kind
(``arap_gs.rest_mesh`` or ``arap_gs.rest_points``) holding the positions and every field an
edit changes (:data:`REST`: what a deformation or a refinement writes), so that Reset, and
a Deform after a Refine, start from the Gaussians as they were before the edit (files made
before the rest held colours and opacities keep theirs: a rest restores what it holds). No object uses it, so the depsgraph never copies
or evaluates it: live updates pay only for the displayed data. It is saved with the
.blend and restored by undo like any datablock.
"""

import numpy as np

from ...bridge import layout as lay
from .. import compat
from . import mesh_splats, native_splats

# The Scene fields each kind of write changes.
REFINED = ("means", "f_dc", "f_rest", "opacity", "log_scales", "rotations")
# What the rest copy holds and a full Deform writes back: a Deform solved from the rest also
# puts back the colours and opacities a Refine of an earlier edit changed.
REST = ("means", "normals", "f_dc", "f_rest", "opacity", "log_scales", "rotations")
POSITIONS = ("means",)
REST_SUFFIX = ".arapgs_rest"


def settings(obj):
    return compat.object_settings(obj, "arap_gs")


def is_native(obj):
    return obj is not None and obj.type == "POINTCLOUD" and native_splats.is_native_splat(obj.data)


def is_splat(obj):
    """A mesh splat the add-on made, or any of Blender's own splat point clouds."""
    if obj is None:
        return False
    return (obj.type == "MESH" and settings(obj).is_splat) or is_native(obj)


def storage(obj):
    """The storage module of a splat object (ValueError if it is not one)."""
    if is_native(obj):
        return native_splats
    if obj is not None and obj.type == "MESH":
        return mesh_splats
    raise ValueError("select a Gaussian splat object")


def record(obj):
    """The source-layout record of a splat object (ValueError if it is not one).

    A native splat that ARAP-GS did not import gets the standard layout of its attributes.
    """
    store = storage(obj)
    text = settings(obj).layout_json
    if not text and store is native_splats:
        return native_splats.record_from_attributes(obj.data)
    return lay.record_from_json(text)


def count(obj):
    return storage(obj).count(obj.data)


def read_positions(obj):
    """(N, 3) float32 current positions (local frame)."""
    return storage(obj).read_positions(obj.data)


def selected(obj):
    """(N,) bool: the Gaussians selected in edit mode."""
    return storage(obj).selected(obj)


# --- scene <-> object ------------------------------------------------------------------------


def check_property_names(record_):
    for name, _ in record_["properties"]:
        if name.startswith(lay.RESERVED_PREFIX):
            raise ValueError(f"PLY property {name!r} uses the prefix {lay.RESERVED_PREFIX!r} reserved by ARAP-GS")


def scene_from_object(obj, rest=False, keep_layout=True, data=None, warnings=None):
    """An arap_gs.Scene of the object's data (local frame), current or rest state.

    With ``keep_layout`` the scene carries the source file's layout, so that
    saving an unedited object reproduces its file. ``data`` reads another copy
    of the object's data (the render thread reads the depsgraph's evaluated
    copy, never the original that the interface may be changing). Warnings
    (values Blender changed since import) are appended to ``warnings``.
    """
    record_ = record(obj)
    data = obj.data if data is None else data
    rest_data = rest_of(obj) if rest else None
    scene, found = storage(obj).read_scene(data, record_, rest_data)
    if warnings is not None:
        warnings.extend(found)
    if keep_layout:
        scene.source_layout = lay.source_layout(record_)
    return scene


def write_scene(obj, scene, fields):
    """Writes the named fields of a scene (same count and layout) into the object."""
    storage(obj).write_scene(obj.data, scene, record(obj), fields)


def write_deformed_scene(obj, scene, positions_only=False):
    write_scene(obj, scene, POSITIONS if positions_only else REST)


def write_refined(obj, scene):
    write_scene(obj, scene, REFINED)


# --- rest copies -----------------------------------------------------------------------------


def _rest_property(obj):
    return "rest_points" if is_native(obj) else "rest_mesh"


def rest_of(obj):
    """The object's rest-state datablock, or None when it is not edited (or the rest does not fit)."""
    rest = getattr(settings(obj), _rest_property(obj))
    if rest is None or storage(obj).count(rest) != count(obj):
        return None
    return rest


def has_rest_copies(obj):
    return rest_of(obj) is not None


def ensure_rest_copies(obj):
    """Copies positions and the deformable fields into a rest datablock once, before the first edit."""
    if has_rest_copies(obj):
        return
    store = storage(obj)
    rest = store.new_rest(obj.data, record(obj), REST, obj.data.name + REST_SUFFIX)
    setattr(settings(obj), _rest_property(obj), rest)


def restore_rest(obj):
    """Puts the rest state back into the current data and drops the rest datablock."""
    rest = rest_of(obj)
    if rest is None:
        return False
    store = storage(obj)
    store.restore_rest(obj.data, rest, record(obj), REST)
    setattr(settings(obj), _rest_property(obj), None)
    if rest.users == 0:  # another object (a duplicate) may still use the same rest
        store.remove_data(rest)
    return True


# --- placement -------------------------------------------------------------------------------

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


# --- creation --------------------------------------------------------------------------------


def create_splat_object(scene, name, collection, source_path="", axis="NONE", quality=False):
    """A new splat object holding ``scene`` (arap_gs.Scene), linked into ``collection``.

    Native storage where Blender has it (5.3+), else a mesh with the Geometry Nodes display.
    """
    import bpy

    record_ = lay.scene_record(scene)
    check_property_names(record_)
    store = native_splats if compat.has_native_splats() else mesh_splats
    data = store.new_data(name)
    store.fill(data, scene, record_)
    obj = bpy.data.objects.new(name, data)
    collection.objects.link(obj)
    s = settings(obj)
    s.is_splat = True
    s.source_path = source_path
    s.layout_json = lay.record_to_json(record_)
    s.display_quality = quality
    s.import_axis = axis
    new_edit_token(obj)
    obj.rotation_euler = AXIS_ROTATIONS[axis]
    # The world matrix too, so that scripts can place handles before the next depsgraph update.
    from mathutils import Matrix

    obj.matrix_world = Matrix(axis_matrix(axis).tolist())
    if store is mesh_splats:
        from . import display

        display.add_display(obj, quality, s.splat_size)
    return obj
