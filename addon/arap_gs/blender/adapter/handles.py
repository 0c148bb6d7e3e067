"""Handle empties of a splat object.

Handles are empties made *parented* to their splat object, so they follow it when the
object is moved and are listed under it in the Outliner; moving a splat object
therefore never deforms it. A handle stays the splat's (``arap_gs_handle.splat``) when
the artist parents it to something else: a bone of an armature, another empty, a path
(handles are found by that pointer, not by parenting), and any constraint, driver or
keyframe may move it. The parent inverse is the splat's placement when the
handle is made (as Ctrl-P > Object does), so a handle's Location, Rotation and
Scale in the sidebar read in world axes and units, not in the file's frame: a
splat imported Y-down still has its handles move up along Z. Every computation
goes through ``matrix_world``, so handles made with any parent inverse work.
Each empty remembers its rest pose in the splat's local frame
(``arap_gs_handle.rest_matrix``) and its radius is its display size (a sphere for
drags, a cube for anchors), in world units. All matrices here are numpy (4, 4)
float64, local = splat frame.
"""

import bpy
import numpy as np
from mathutils import Matrix

from ...bridge import handles as bh
from . import splat_object as so

DISPLAY = {"DRAG": "SPHERE", "ANCHOR": "CUBE"}


def handle_settings(empty):
    return empty.arap_gs_handle


def is_handle_of(empty, splat):
    s = getattr(empty, "arap_gs_handle", None)
    return s is not None and s.is_handle and s.splat == splat


def handles_of(splat):
    """The handle empties of a splat object (whatever they are parented to), by name."""
    return sorted((o for o in bpy.data.objects if o.type == "EMPTY" and is_handle_of(o, splat)),
                  key=lambda o: o.name)


def world_matrix(obj, depsgraph=None):
    """(4, 4) float64 world matrix of ``obj``: as evaluated in ``depsgraph`` (a render job's frame,
    which the original objects do not show), or the object's own."""
    if depsgraph is not None:
        obj = obj.evaluated_get(depsgraph)
    return np.array(obj.matrix_world, dtype=np.float64)


def local_matrix(splat, empty, depsgraph=None):
    """The empty's current transform in the splat's local frame (evaluated in ``depsgraph`` if given)."""
    return bh.affine_inverse(world_matrix(splat, depsgraph)) @ world_matrix(empty, depsgraph)


def rest_matrix(empty):
    return np.array(handle_settings(empty).rest_matrix, dtype=np.float64).reshape(4, 4)


def radius(empty):
    return bh.rest_radius(empty.empty_display_size, rest_matrix(empty))


def world_placement(splat_matrix, local_position):
    """The world matrix of a new handle at ``local_position`` of the splat: world-aligned, unit scale."""
    m = np.array(splat_matrix, dtype=np.float64)
    world = np.eye(4)
    world[:3, 3] = m[:3, :3] @ np.asarray(local_position, dtype=np.float64) + m[:3, 3]
    return world


def world_scale(splat_matrix):
    """The splat object's mean scale (a local radius times it is the world radius)."""
    return float(np.linalg.norm(np.array(splat_matrix, dtype=np.float64)[:3, :3], axis=0).mean())


def create_handle(splat, kind, local_position, radius_local):
    """A new handle empty at ``local_position`` (3,) in the splat frame, aligned with the world's
    axes, of radius ``radius_local`` in the splat frame."""
    if kind not in DISPLAY:
        raise ValueError(f"handle kind: expected DRAG or ANCHOR, got {kind!r}")
    if not radius_local > 0:
        raise ValueError(f"handle radius must be > 0, got {radius_local}")
    splat_matrix = np.array(splat.matrix_world, dtype=np.float64)
    name = f"{splat.name}.{kind.lower()}"
    empty = bpy.data.objects.new(name, None)
    empty.empty_display_type = DISPLAY[kind]
    empty.empty_display_size = float(radius_local) * world_scale(splat_matrix)
    empty.show_name = True
    empty.show_in_front = True
    for collection in splat.users_collection:
        collection.objects.link(empty)
    world = world_placement(splat_matrix, local_position)
    empty.parent = splat
    empty.matrix_parent_inverse = Matrix(np.linalg.inv(splat_matrix).tolist())
    empty.matrix_basis = Matrix(world.tolist())  # = matrix_world while the splat stays where it is
    s = handle_settings(empty)
    s.is_handle, s.kind, s.splat = True, kind, splat
    s.rest_matrix = (np.linalg.inv(splat_matrix) @ world).reshape(-1).tolist()
    return empty


def remove_handle(empty):
    """Deletes a handle empty (the splat keeps its Gaussians as they are)."""
    bpy.data.objects.remove(empty)


def set_rest(empty):
    """The empty's current pose becomes its rest pose (moving it there deforms nothing)."""
    splat = handle_settings(empty).splat
    handle_settings(empty).rest_matrix = local_matrix(splat, empty).reshape(-1).tolist()


def move_to_rest(empty):
    splat = handle_settings(empty).splat
    world = np.array(splat.matrix_world, dtype=np.float64) @ rest_matrix(empty)
    empty.matrix_world = Matrix(world.tolist())


def recipe_handles(splat, depsgraph=None):
    """(recipe handle dicts in the splat frame, warnings) of every handle of ``splat``, where the
    handles are now (or in ``depsgraph``'s evaluation: a frame of a render job)."""
    entries, warnings = [], []
    for empty in handles_of(splat):
        s = handle_settings(empty)
        entry, w = bh.handle_entry(s.kind.lower(), rest_matrix(empty), local_matrix(splat, empty, depsgraph),
                                   radius(empty), name=empty.name)
        entries.append(entry)
        warnings += [f"{empty.name}: {m}" for m in w]
    return entries, warnings


# --- where to put a new handle ---------------------------------------------------------------


def to_local_point(splat, world_point):
    m = np.linalg.inv(np.array(splat.matrix_world, dtype=np.float64))
    return m[:3, :3] @ np.asarray(world_point, dtype=np.float64) + m[:3, 3]


def selected_points(splat):
    """(M, 3) local positions of the Gaussians selected in edit mode (or at the last edit-mode selection)."""
    selected = so.selected(splat)
    return so.read_positions(splat)[selected].astype(np.float64)


def nearest_gaussian(splat, local_point):
    """Local position of the Gaussian centre nearest to ``local_point``."""
    positions = so.read_positions(splat)
    if len(positions) == 0:
        raise ValueError(f"{splat.name!r} has no Gaussians")
    d2 = ((positions - np.asarray(local_point, dtype=np.float32)) ** 2).sum(axis=1)
    return positions[int(np.argmin(d2))].astype(np.float64)


def splat_extent(splat):
    """Diagonal of the splat's bounding box in its local frame (for default radii)."""
    positions = so.read_positions(splat)
    if len(positions) == 0:
        return 1.0
    return float(np.linalg.norm(positions.max(axis=0) - positions.min(axis=0))) or 1.0
