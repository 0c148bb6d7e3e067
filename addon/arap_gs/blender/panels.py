"""The sidebar panel "ARAP-GS" (View3D > Sidebar): status, display, handles,
edit parameters and the buttons. Drawing only: every button is an operator."""

import textwrap

import bpy

from .. import native
from .adapter import splat_object as so


def draw_native_missing(layout):
    box = layout.box()
    box.alert = True
    box.label(text="Native engine not loaded", icon="ERROR")
    for line in textwrap.wrap(native.native_error() or "", 38):
        box.label(text=line)


def active_splat(context):
    """The active splat object, or the splat of the active handle."""
    obj = context.active_object
    if obj is None:
        return None
    if so.is_splat(obj):
        return obj
    handle = getattr(obj, "arap_gs_handle", None)
    if handle is not None and handle.is_handle and so.is_splat(handle.splat):
        return handle.splat
    return None


class ARAPGS_PT_main(bpy.types.Panel):
    bl_idname = "ARAPGS_PT_main"
    bl_label = "ARAP-GS"
    bl_space_type = "VIEW_3D"
    bl_region_type = "UI"
    bl_category = "ARAP-GS"

    def draw(self, context):
        layout = self.layout
        if not native.native_available():
            draw_native_missing(layout)
        layout.operator("arap_gs.import_ply", text="Import Splat", icon="IMPORT")
        obj = active_splat(context)
        if obj is None:
            layout.label(text="Select a splat object", icon="INFO")
            return
        s = so.settings(obj)
        box = layout.box()
        box.label(text=f"{obj.name}: {len(obj.data.vertices):,} Gaussians", icon="OUTLINER_OB_POINTCLOUD")
        row = box.row(align=True)
        row.prop(s, "display_quality", text="Quality", toggle=True)
        row.prop(s, "splat_size", text="Size")
        layout.operator("arap_gs.export_ply", text="Export Splat", icon="EXPORT")


CLASSES = (ARAPGS_PT_main,)
