"""Scripting API of the Blender add-on, for ``blender -b --python script.py``.

Every operator of the add-on calls one of these functions, so a script does
exactly what the buttons do (see docs/blender.md for a complete example)::

    from arap_gs.blender import api        # bl_ext.user_default.arap_gs.blender on 4.2+ extensions
    obj = api.import_ply("scene.ply", axis="Y_DOWN")
    api.export_ply(obj, "out.ply")

Lengths and positions given to these functions are in Blender world space
unless a name says otherwise; handles and recipes are converted to the splat
object's local frame (the file's axes), where the engine works.
Errors are ValueError (bad input, with what to do) or OSError (files).
"""

import os

import numpy as np

from ..bridge.settings import ExportSettings, ImportSettings
from .adapter import splat_object as so

IDENTITY_TOLERANCE = 1e-6


def _context():
    import bpy

    return bpy.context


# --- import / export -------------------------------------------------------------------------


def import_ply(filepath, settings=None, collection=None, **options):
    """Imports a 3DGS PLY as a splat object, links it and makes it active.

    ``options`` are :class:`arap_gs.bridge.settings.ImportSettings` fields
    (axis, quality, drop_nonfinite, standard_view). Returns the object.
    """
    from ..scene import load_ply

    settings = settings or ImportSettings(filepath=os.fspath(filepath), **options)
    context = _context()
    scene = load_ply(settings.filepath, drop_nonfinite=settings.drop_nonfinite)
    name = os.path.splitext(os.path.basename(settings.filepath))[0] or "Splat"
    collection = collection or context.collection or context.scene.collection
    obj = so.create_splat_object(scene, name, collection, source_path=os.path.abspath(settings.filepath),
                                 axis=settings.axis, quality=settings.quality)
    if settings.standard_view:
        context.scene.view_settings.view_transform = "Standard"
    _make_active(context, obj)
    return obj


def _make_active(context, obj):
    for other in context.view_layer.objects:
        other.select_set(False)
    obj.select_set(True)
    context.view_layer.objects.active = obj


def export_scene(obj, apply_transform=True, keep_layout=True):
    """The arap_gs.Scene that export writes: current state, transform baked when asked."""
    scene = so.scene_from_object(obj, rest=False, keep_layout=keep_layout)
    if not apply_transform:
        return scene
    matrix = so.data_transform(obj)
    if np.allclose(matrix, np.eye(4), atol=IDENTITY_TOLERANCE):
        return scene
    from .. import transform_scene

    return transform_scene(scene, matrix)


def export_ply(obj, filepath, settings=None, **options):
    """Writes a splat object as a 3DGS PLY (temporary file renamed into place).

    ``options`` are :class:`arap_gs.bridge.settings.ExportSettings` fields.
    Refuses to write over the object's own source file unless
    ``overwrite_source``. Returns the path written.
    """
    from ..scene import save_ply

    settings = settings or ExportSettings(filepath=os.fspath(filepath), **options)
    so.record(obj)  # a clear error for objects that are not splats
    check_not_source(obj, settings)
    scene = export_scene(obj, settings.apply_transform, keep_layout=settings.layout == "SOURCE")
    save_ply(scene, settings.filepath, ascii=settings.ascii, keep_source_layout=settings.layout == "SOURCE")
    return settings.filepath


def check_not_source(obj, settings):
    source = so.settings(obj).source_path
    if settings.overwrite_source or not source or not os.path.exists(settings.filepath):
        return
    if os.path.samefile(settings.filepath, source):
        raise ValueError(f"{settings.filepath} is the file {obj.name!r} was imported from; choose another "
                         "name or enable 'Overwrite Source' to replace it")
