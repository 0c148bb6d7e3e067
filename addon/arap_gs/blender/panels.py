"""The sidebar panel "ARAP-GS" (View3D > Sidebar): status, display, handles,
edit parameters and the buttons. Drawing only: every button is an operator."""

import json

import bpy

from .. import capabilities, native
from . import refine_progress
from .adapter import handles as ah
from .adapter import splat_object as so
from .selection import active_splat
from .text_fit import draw_label
from .ui_state import REFINE_STATES
from .view_notices import live_status_text


def draw_native_missing(layout, context):
    box = layout.box()
    box.alert = True
    box.label(text="Native engine not loaded", icon="ERROR")
    draw_label(box, context, native.native_error() or "")


class SidebarPanel:
    """Where the panels live: View3D > Sidebar > ARAP-GS."""

    bl_space_type = "VIEW_3D"
    bl_region_type = "UI"
    bl_category = "ARAP-GS"


class SplatSubpanel(SidebarPanel):
    """A subpanel of the main one, shown for an active splat object, which ``draw_splat`` draws."""

    bl_parent_id = "ARAPGS_PT_main"

    @classmethod
    def poll(cls, context):
        return active_splat(context) is not None

    def draw(self, context):
        self.draw_splat(self.layout, context, active_splat(context))


class ARAPGS_PT_main(SidebarPanel, bpy.types.Panel):
    bl_idname = "ARAPGS_PT_main"
    bl_label = "ARAP-GS"

    def draw(self, context):
        layout = self.layout
        if not native.native_available():
            draw_native_missing(layout, context)
        row = layout.row(align=True)
        row.operator("arap_gs.import_ply", text="Import", icon="IMPORT")
        row.operator("arap_gs.export_ply", text="Export", icon="EXPORT")
        obj = active_splat(context)
        if obj is None:
            layout.label(text="Select a splat object", icon="INFO")
            return
        s = so.settings(obj)
        box = layout.box()
        draw_label(box, context, obj.name, icon="OUTLINER_OB_POINTCLOUD")
        draw_label(box, context, f"{so.count(obj):,} Gaussians", icon="BLANK1")
        if so.is_native(obj):
            draw_label(box, context, "Drawn by Blender (native splats)", icon="SHADING_RENDERED")
        else:
            row = box.row(align=True)
            row.prop(s, "display_quality", text="Quality", toggle=True)
            row.prop(s, "splat_size", text="Size")


class ARAPGS_PT_handles(SplatSubpanel, bpy.types.Panel):
    bl_idname = "ARAPGS_PT_handles"
    bl_label = "Handles"

    def draw_splat(self, layout, context, splat):
        row = layout.row(align=True)
        op = row.operator("arap_gs.add_handle", text="Drag", icon="ADD")
        op.kind, op.at = "DRAG", "SELECTED" if context.mode == "EDIT_MESH" else "CURSOR"
        op = row.operator("arap_gs.add_handle", text="Anchor", icon="PINNED")
        op.kind, op.at = "ANCHOR", "SELECTED" if context.mode == "EDIT_MESH" else "CURSOR"
        op = row.operator("arap_gs.add_handle", text="", icon="SNAP_VERTEX")
        op.kind, op.at = "DRAG", "NEAREST"
        handles = ah.handles_of(splat)
        if not handles:
            draw_label(layout, context, "No handles yet: place the 3D cursor and add one", icon="INFO")
            return
        column = layout.column(align=True)
        for empty in handles:
            row = column.row(align=True)
            icon = "PINNED" if empty.arap_gs_handle.kind == "ANCHOR" else "EMPTY_ARROWS"
            active = context.active_object == empty
            label = empty.name[len(splat.name) + 1:] if empty.name.startswith(splat.name + ".") else empty.name
            row.operator("arap_gs.select_handle", text=label, icon=icon, depress=active).handle_name = empty.name
            row.prop(empty, "empty_display_size", text="r")
            row.operator("arap_gs.remove_handle", text="", icon="X").handle_name = empty.name
        row = layout.row(align=True)
        row.operator("arap_gs.handles_to_rest", text="To Rest", icon="LOOP_BACK")
        row.operator("arap_gs.set_handle_rest", text="Set Rest", icon="CHECKMARK")


class ARAPGS_PT_edit(SplatSubpanel, bpy.types.Panel):
    bl_idname = "ARAPGS_PT_edit"
    bl_label = "Deform"

    def draw_splat(self, layout, context, splat):
        s = so.settings(splat)
        row = layout.row(align=True)
        row.scale_y = 1.4
        row.operator("arap_gs.deform", icon="MOD_SIMPLEDEFORM")
        row = layout.row(align=True)  # the tooltips say which is which (ARAPGS_OT_reset.description)
        row.operator("arap_gs.reset", text="Reset Splat", icon="FILE_REFRESH").handles = False
        row.operator("arap_gs.reset", text="Reset All", icon="LOOP_BACK").handles = True
        layout.prop(s, "live", icon="PLAY", toggle=True)
        if s.live:
            text = live_status_text(splat.name)
            draw_label(layout, context, text[:1].upper() + text[1:], icon="REC")
        missing = capabilities.short_problem("refinement")
        row = layout.row(align=True)
        row.enabled = so.has_rest_copies(splat) and missing is None
        running = REFINE_STATES.get(splat.name) == "running"
        row.operator("arap_gs.refine", text="Refining... (Esc)" if running else "Refine",
                     icon="SHADERFX").cameras = "ORBIT"
        row.operator("arap_gs.refine", text="", icon="CAMERA_DATA").cameras = "SCENE"
        if running:
            refine_progress.draw_bar(layout, splat)
        if missing is not None:
            draw_label(layout.box(), context, missing, icon="INFO")
        column = layout.column(align=True)
        for name in ("nodes", "k", "k_interp", "iterations", "seed"):
            column.prop(s, name)
        for name, label in (("weights", "Edge Weights"), ("interpolation", "Interpolation")):
            column = layout.column(align=True)  # the label above its menu: no label is cut short
            column.label(text=label)
            column.prop(s, name, text="")
        layout.prop(s, "use_region")
        if s.use_region:
            layout.prop(s, "region_min")
            layout.prop(s, "region_max")
        layout.operator("arap_gs.write_recipe", icon="TEXT")
        draw_report(layout, context, s.last_report, so.has_rest_copies(splat))


class ARAPGS_PT_animation(SplatSubpanel, bpy.types.Panel):
    bl_idname = "ARAPGS_PT_animation"
    bl_label = "Animation"
    bl_options = {"DEFAULT_CLOSED"}

    def draw_splat(self, layout, context, splat):
        from ..bridge.timeline import format_bytes
        from . import timeline
        from .ui_state import BAKE_STATES, FRAME_SHOWN

        s = so.settings(splat)
        layout.prop(s, "animate", icon="PLAY", toggle=True)
        shown = FRAME_SHOWN.get(splat.name)
        if s.animate and shown is not None:
            frame, source, seconds = shown
            draw_label(layout, context, f"Frame {frame}: {source.lower()}, {1000 * seconds:.0f} ms", icon="TIME")
        scene = context.scene
        row = layout.row(align=True)
        bake = BAKE_STATES.get(splat.name, {})
        running = bake.get("state") == "running"
        row.operator("arap_gs.bake", text="Baking... (Esc)" if running else "Bake Animation", icon="REC")
        row.operator("arap_gs.free_bake", text="", icon="TRASH")
        row = layout.row(align=True)
        row.label(text=f"Frames {scene.frame_start}-{scene.frame_end}")
        row.prop(s, "bake_step")
        layout.prop(s, "bake_folder", text="")
        if running:
            draw_label(layout, context, bake.get("status", ""), icon="SORTTIME")
        summary = timeline.bake_summary(splat)
        if summary is None:
            folder = timeline.bake_folder(splat)
            draw_label(layout, context, "Not baked" if folder else "Not baked: save the .blend or pick a folder",
                       icon="INFO")
            return
        box = layout.box()
        draw_label(box, context, f"{summary['frames']} frames baked, {format_bytes(summary['bytes'])}",
                   icon="FILE_CACHE")
        draw_label(box, context, summary["folder"], icon="FILE_FOLDER")
        for reason in summary["stale"]:
            draw_label(box, context, f"Stale: {reason} (Bake again)", icon="ERROR")


def draw_report(layout, context, text, edited):
    if not text:
        layout.label(text="Edited" if edited else "Not edited", icon="INFO")
        return
    summary = json.loads(text)
    box = layout.box()
    draw_label(box, context, f"{summary.get('moved_gaussians', 0):,} Gaussians moved")
    draw_label(box, context, f"{summary.get('nodes', 0):,} nodes, {summary.get('seconds', 0):.2f} s")
    for warning in summary.get("warnings", [])[:4]:
        draw_label(box, context, warning, icon="ERROR")


CLASSES = (ARAPGS_PT_main, ARAPGS_PT_handles, ARAPGS_PT_edit, ARAPGS_PT_animation)
