"""File > Import / Export > Gaussian Splat (.ply)."""

import bpy
from bpy.props import BoolProperty, EnumProperty
from bpy_extras.io_utils import ExportHelper, ImportHelper

from ...bridge.settings import ExportSettings, ImportSettings
from .. import api
from ..adapter import splat_object as so
from ..selection import active_splat
from .common import USER_ERRORS, file_filter, report_failure

AXIS_ITEMS = [
    ("Y_DOWN", "Y Down (COLMAP / 3DGS)", "-Y is up in the file: the object is rotated -90 degrees about X"),
    ("Y_UP", "Y Up", "+Y is up in the file: the object is rotated +90 degrees about X"),
    ("NONE", "Z Up (none)", "The file's axes are used as they are"),
]


class ARAPGS_OT_import_ply(bpy.types.Operator, ImportHelper):
    """Import a 3D Gaussian Splatting scene (.ply) as a splat object"""

    bl_idname = "arap_gs.import_ply"
    bl_label = "Import Gaussian Splat"
    bl_options = {"REGISTER", "UNDO", "PRESET"}

    filename_ext = ".ply"
    filter_glob: file_filter("*.ply")
    axis: EnumProperty(name="Up Axis", description="Which way is up in the file (set as the object's rotation; "
                       "the data keep the file's axes)", items=AXIS_ITEMS, default="Y_DOWN")
    quality: BoolProperty(name="Quality Display", description="Start in the ellipsoid display mode",
                          default=False)
    drop_nonfinite: BoolProperty(name="Drop Invalid Gaussians",
                                 description="Skip Gaussians with NaN or infinite values instead of failing",
                                 default=False)
    standard_view: BoolProperty(
        name="Standard View Transform",
        description="Set the scene's view transform to Standard so that colours show as the splat was trained",
        default=True)

    def invoke(self, context, event):
        from ..preferences import preferences

        prefs = preferences(context)
        if prefs is not None:
            self.quality = prefs.default_quality
        return ImportHelper.invoke(self, context, event)

    def execute(self, context):
        settings = ImportSettings(filepath=self.filepath, axis=self.axis, quality=self.quality,
                                  drop_nonfinite=self.drop_nonfinite, standard_view=self.standard_view)
        try:
            obj = api.import_ply(settings.filepath, settings)
        except USER_ERRORS as exc:
            return report_failure(self, exc)
        self.report({"INFO"}, f"Imported {so.count(obj):,} Gaussians as {obj.name!r}")
        return {"FINISHED"}


class ARAPGS_OT_export_ply(bpy.types.Operator, ExportHelper):
    """Export the active splat object as a standard 3D Gaussian Splatting .ply"""

    bl_idname = "arap_gs.export_ply"
    bl_label = "Export Gaussian Splat"
    bl_options = {"REGISTER"}

    filename_ext = ".ply"
    filter_glob: file_filter("*.ply")
    apply_transform: BoolProperty(
        name="Apply Transform",
        description="Bake the object's placement since import (location, rotation, uniform scale) into "
                    "positions, orientations, scales and SH", default=True)
    layout: EnumProperty(
        name="Layout", description="Property order of the written file",
        items=[("SOURCE", "Source", "The source file's properties, order and comments (same bytes if unedited)"),
               ("STANDARD", "Standard", "The reference 3DGS order, then any extra properties")],
        default="SOURCE")
    ascii: BoolProperty(name="ASCII", description="Write text instead of binary (large files)", default=False)
    overwrite_source: BoolProperty(
        name="Overwrite Source",
        description="Allow replacing the file this splat was imported from", default=False)

    @classmethod
    def poll(cls, context):
        return active_splat(context) is not None

    def invoke(self, context, event):
        obj = active_splat(context)
        if not self.filepath and obj is not None:
            self.filepath = bpy.path.ensure_ext(f"{obj.name}_edited", ".ply")
        return ExportHelper.invoke(self, context, event)

    def execute(self, context):
        try:
            settings = ExportSettings(filepath=self.filepath, apply_transform=self.apply_transform,
                                      layout=self.layout, ascii=self.ascii, overwrite_source=self.overwrite_source)
            api.export_ply(active_splat(context), settings.filepath, settings)
        except USER_ERRORS as exc:
            return report_failure(self, exc)
        self.report({"INFO"}, f"Wrote {settings.filepath}")
        return {"FINISHED"}


def menu_import(self, context):
    self.layout.operator(ARAPGS_OT_import_ply.bl_idname, text="Gaussian Splat (.ply)")


def menu_export(self, context):
    self.layout.operator(ARAPGS_OT_export_ply.bl_idname, text="Gaussian Splat (.ply)")


CLASSES = (ARAPGS_OT_import_ply, ARAPGS_OT_export_ply)
MENUS = ((bpy.types.TOPBAR_MT_file_import, menu_import), (bpy.types.TOPBAR_MT_file_export, menu_export))
