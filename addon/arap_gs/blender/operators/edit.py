"""Handles and the edit: add/remove handles, deform, reset, write the recipe."""

import bpy
from bpy.props import BoolProperty, EnumProperty, FloatProperty, StringProperty
from bpy_extras.io_utils import ExportHelper

from .. import api
from ..adapter import handles as ah
from ..selection import active_splat
from ..ui_state import refusal_while_refining
from .common import USER_ERRORS, file_filter, report_failure, select_only


def _object_mode(context):
    """Leaves edit mode so that the mesh data the engine reads and writes is current."""
    if context.object is not None and context.object.mode != "OBJECT":
        bpy.ops.object.mode_set(mode="OBJECT")


class SplatOperator:
    """Polls for an active splat object (or one of its handles)."""

    @classmethod
    def poll(cls, context):
        return active_splat(context) is not None


class SplatEditOperator(SplatOperator):
    """Polls for an active splat object that no Refine is running on (the refinement writes its
    result back when it ends, over whatever was done to the splat meanwhile)."""

    @classmethod
    def poll(cls, context):
        splat = active_splat(context)
        if splat is None:
            return False
        refusal = refusal_while_refining(splat.name)
        if refusal is not None:
            cls.poll_message_set(refusal)
            return False
        return True


class ARAPGS_OT_add_handle(SplatOperator, bpy.types.Operator):
    """Add a drag handle or an anchor to the active splat object"""

    bl_idname = "arap_gs.add_handle"
    bl_label = "Add Handle"
    bl_options = {"REGISTER", "UNDO"}

    kind: EnumProperty(name="Kind", description="What the handle does",
                       items=[("DRAG", "Drag", "Moving, rotating or scaling the empty drags the Gaussians near it"),
                              ("ANCHOR", "Anchor", "The Gaussians near it stay in place")], default="DRAG")
    at: EnumProperty(name="Place At", description="Where the new handle goes",
                     items=[("CURSOR", "3D Cursor", "At the 3D cursor"),
                            ("SELECTED", "Selected Points", "At the centre of the points selected in Edit Mode, "
                             "with a radius that covers them"),
                            ("NEAREST", "Nearest Gaussian", "At the Gaussian nearest to the 3D cursor")],
                     default="CURSOR")
    radius: FloatProperty(name="Radius", description="Radius in the splat's own units (0: automatic)",
                          default=0.0, min=0.0, soft_max=10.0)

    def execute(self, context):
        splat = active_splat(context)
        try:
            empty = api.add_handle(splat, self.kind, self.at, self.radius or None)
        except USER_ERRORS as exc:
            return report_failure(self, exc)
        if context.mode == "OBJECT":
            select_only(context, empty)
        self.report({"INFO"}, f"Added {empty.name} (radius {empty.empty_display_size:.3g})")
        return {"FINISHED"}


class HandleOperator:
    """An operator on one handle empty: the one named ``handle_name``, else the active object."""

    # Not "name": that is Operator.name, which a property of the same name would hide.
    handle_name: StringProperty(name="Handle", description="Name of the handle empty (empty: the active object)")

    def target_handle(self, context):
        """The handle, or None after reporting that there is none."""
        empty = bpy.data.objects.get(self.handle_name) if self.handle_name else context.active_object
        if empty is not None and empty.arap_gs_handle.is_handle:
            return empty
        self.report({"ERROR"}, f"no handle named {self.handle_name!r}" if self.handle_name
                    else "select a handle empty")
        return None


class ARAPGS_OT_remove_handle(HandleOperator, bpy.types.Operator):
    """Remove a handle (the active one, or the one named)"""

    bl_idname = "arap_gs.remove_handle"
    bl_label = "Remove Handle"
    bl_options = {"REGISTER", "UNDO"}

    def execute(self, context):
        empty = self.target_handle(context)
        if empty is None:
            return {"CANCELLED"}
        ah.remove_handle(empty)
        return {"FINISHED"}


class ARAPGS_OT_select_handle(HandleOperator, bpy.types.Operator):
    """Select this handle and make it active (then move, rotate or scale it)"""

    bl_idname = "arap_gs.select_handle"
    bl_label = "Select Handle"
    bl_options = {"REGISTER", "UNDO"}

    def execute(self, context):
        empty = self.target_handle(context)
        if empty is None:
            return {"CANCELLED"}
        _object_mode(context)
        select_only(context, empty)
        return {"FINISHED"}


class ARAPGS_OT_handles_to_rest(SplatOperator, bpy.types.Operator):
    """Move every handle of the splat back to where it was placed"""

    bl_idname = "arap_gs.handles_to_rest"
    bl_label = "Handles to Rest"
    bl_options = {"REGISTER", "UNDO"}

    def execute(self, context):
        api.handles_to_rest(active_splat(context))
        return {"FINISHED"}


class ARAPGS_OT_set_handle_rest(bpy.types.Operator):
    """Make the selected handles' current poses their rest poses (re-place them without dragging)"""

    bl_idname = "arap_gs.set_handle_rest"
    bl_label = "Set Rest Pose"
    bl_options = {"REGISTER", "UNDO"}

    @classmethod
    def poll(cls, context):
        return any(o.arap_gs_handle.is_handle for o in context.selected_objects)

    def execute(self, context):
        for empty in context.selected_objects:
            if empty.arap_gs_handle.is_handle:
                ah.set_rest(empty)
        return {"FINISHED"}


class ARAPGS_OT_deform(SplatEditOperator, bpy.types.Operator):
    """Deform the splat from its rest state by its handles, as rigidly as possible"""

    bl_idname = "arap_gs.deform"
    bl_label = "Deform"
    bl_options = {"REGISTER", "UNDO"}

    def execute(self, context):
        splat = active_splat(context)
        _object_mode(context)
        wm = context.window_manager
        wm.progress_begin(0, 100)
        try:
            summary = api.deform(splat, progress=lambda stage, fraction: wm.progress_update(int(100 * fraction)))
        except USER_ERRORS as exc:
            return report_failure(self, exc)
        finally:
            wm.progress_end()
        for warning in summary["warnings"]:
            self.report({"WARNING"}, warning)
        self.report({"INFO"}, f"Deformed {splat.name}: {summary.get('moved_gaussians', 0):,} Gaussians moved "
                              f"in {summary['seconds']:.2f} s")
        return {"FINISHED"}


class ARAPGS_OT_reset(SplatEditOperator, bpy.types.Operator):
    """Restore the splat's original Gaussians (the handles stay where they are)"""

    bl_idname = "arap_gs.reset"
    bl_label = "Reset"
    bl_options = {"REGISTER", "UNDO"}

    handles: BoolProperty(name="Handles Too", description="Also move every handle back to its rest pose",
                          default=False)

    @classmethod
    def description(cls, context, properties):
        if properties.handles:
            return ("Restore the splat's original Gaussians and move every handle back to where it was placed: "
                    "the edit is undone completely")
        return ("Restore the splat's original Gaussians; the handles stay where they were moved, so Deform "
                "applies the same edit again")

    def execute(self, context):
        splat = active_splat(context)
        _object_mode(context)
        edited = api.reset(splat, handles=self.handles)
        if not edited and not self.handles:
            self.report({"INFO"}, f"{splat.name} is not edited")
        return {"FINISHED"}


class ARAPGS_OT_write_recipe(SplatOperator, bpy.types.Operator, ExportHelper):
    """Write the edit as the engine's JSON recipe (for python3 -m arap_gs deform)"""

    bl_idname = "arap_gs.write_recipe"
    bl_label = "Write Recipe"
    bl_options = {"REGISTER"}

    filename_ext = ".json"
    filter_glob: file_filter("*.json")

    def execute(self, context):
        try:
            api.write_recipe(active_splat(context), self.filepath)
        except USER_ERRORS as exc:
            return report_failure(self, exc)
        self.report({"INFO"}, f"Wrote {self.filepath}")
        return {"FINISHED"}


CLASSES = (ARAPGS_OT_add_handle, ARAPGS_OT_remove_handle, ARAPGS_OT_select_handle, ARAPGS_OT_handles_to_rest,
           ARAPGS_OT_set_handle_rest, ARAPGS_OT_deform, ARAPGS_OT_reset, ARAPGS_OT_write_recipe)
