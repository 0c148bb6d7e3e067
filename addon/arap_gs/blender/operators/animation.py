"""Bake Animation and Free Bake: the splat's animated edit solved frame by frame into its bake cache.

invoke() reads the handles of every frame on the main thread (api.bake_session), then a BakeJob
solves the frames in a worker thread; modal() polls it from a window timer (progress bar, frames
done and time left in the status bar), Esc cancels (the frames finished stay; baking again
resumes). execute() (scripts, background mode) bakes to the end.
"""

import bpy

from ...bridge.timeline import format_bytes
from .. import api, ui_state
from ..selection import active_splat
from .common import USER_ERRORS, report_failure


class ARAPGS_OT_bake(bpy.types.Operator):
    """Solve every frame of the scene's range into the bake cache: playback and export then read the frames
    instead of solving them (Esc cancels; finished frames stay)"""

    bl_idname = "arap_gs.bake"
    bl_label = "Bake Animation"

    _job = None
    _timer = None

    @classmethod
    def poll(cls, context):
        splat = active_splat(context)
        if splat is None:
            return False
        if ui_state.BAKE_STATES.get(splat.name, {}).get("state") == "running":
            cls.poll_message_set(f"{splat.name!r} is being baked (Esc cancels it)")
            return False
        return True

    def execute(self, context):
        splat = active_splat(context)
        try:
            summary = api.bake(splat)
        except USER_ERRORS as exc:
            return report_failure(self, exc)
        self.report({"INFO"}, f"Baked {summary['baked']} frames of {splat.name} in {summary['seconds']:.1f} s "
                              f"({format_bytes(summary['bytes'])} in {summary['folder']})")
        return {"FINISHED"}

    def invoke(self, context, event):
        from ...bridge.bake_job import BakeJob

        splat = active_splat(context)
        self._name = splat.name
        try:
            self._job = BakeJob(api.bake_session(splat)).start()
        except USER_ERRORS as exc:
            return report_failure(self, exc)
        wm = context.window_manager
        self._timer = wm.event_timer_add(0.25, window=context.window)
        wm.progress_begin(0, 1000)
        wm.modal_handler_add(self)
        self._show(context)
        return {"RUNNING_MODAL"}

    def modal(self, context, event):
        if event.type == "ESC":
            self._job.cancel()
            self._job.wait()
            self._finish(context)
            self.report({"WARNING"}, f"Bake cancelled: {self._job.done} frames baked, bake again to go on")
            return {"CANCELLED"}
        if event.type != "TIMER":
            return {"PASS_THROUGH"}
        state = self._job.poll()
        if state == "running":
            context.window_manager.progress_update(int(1000 * self._job.fraction()))
            self._show(context)
            return {"RUNNING_MODAL"}
        self._finish(context)
        if state == "failed":
            return report_failure(self, self._job.error)
        splat = bpy.data.objects.get(self._name)
        if splat is not None:
            api._show_current_frame(splat)
        self.report({"INFO"}, self._job.summary(self._name))
        return {"FINISHED"}

    def cancel(self, context):
        """Blender ends the operator (a file is opened, the window closes): the job stops after its frame."""
        self._job.cancel()
        self._job.wait()
        self._finish(context)

    def _show(self, context):
        ui_state.BAKE_STATES[self._name] = {"state": self._job.poll(), "done": self._job.done,
                                           "total": len(self._job.frames), "status": self._job.status()}
        context.workspace.status_text_set(self._job.status())
        for area in (context.screen.areas if context.screen is not None else ()):
            if area.type == "VIEW_3D":
                area.tag_redraw()

    def _finish(self, context):
        wm = context.window_manager
        wm.event_timer_remove(self._timer)
        wm.progress_end()
        context.workspace.status_text_set(None)
        ui_state.BAKE_STATES[self._name] = {"state": self._job.poll(), "done": self._job.done,
                                           "total": len(self._job.frames), "status": ""}


class ARAPGS_OT_free_bake(bpy.types.Operator):
    """Remove the splat's bake cache (frames are solved again when shown)"""

    bl_idname = "arap_gs.free_bake"
    bl_label = "Free Bake"

    @classmethod
    def poll(cls, context):
        return active_splat(context) is not None

    def execute(self, context):
        splat = active_splat(context)
        try:
            freed = api.free_bake(splat)
        except USER_ERRORS as exc:
            return report_failure(self, exc)
        self.report({"INFO"}, f"Freed the bake of {splat.name} ({format_bytes(freed)})")
        return {"FINISHED"}


CLASSES = (ARAPGS_OT_bake, ARAPGS_OT_free_bake)
