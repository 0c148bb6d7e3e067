"""Refine: the appearance fine-tuning after a deformation, in a worker thread.

invoke() prepares the inputs on the main thread and starts a RefineJob; modal()
polls it from a window timer (a progress bar and the job's status line in the
status bar and the sidebar: refine_progress.py), Esc cancels (the object is left
as it was), and on success the refined Gaussians are written back as one undo
step, reported with the wall time it took. execute() (scripts, background mode)
runs it to the end.
"""

import bpy
from bpy.props import EnumProperty, StringProperty

from .. import api, refine_progress
from ..selection import active_splat
from ..ui_state import REFINE_STATES, refining
from .common import USER_ERRORS, report_failure

SOURCES = [("ORBIT", "Automatic Orbit", "Cameras on rings around the edited region, supervised by the original"),
           ("SCENE", "Scene Cameras", "Every camera object of the scene, supervised by renders of the original"),
           ("DATASET", "Dataset", "The cameras and photos of a dataset (COLMAP, transforms.json, cameras.json)")]


class ARAPGS_OT_refine(bpy.types.Operator):
    """Fine-tune the moved Gaussians' appearance after a deformation (Esc cancels)"""

    bl_idname = "arap_gs.refine"
    bl_label = "Refine"
    bl_options = {"REGISTER", "UNDO"}

    cameras: EnumProperty(name="Cameras", description="Where the supervision views come from", items=SOURCES,
                          default="ORBIT")
    dataset: StringProperty(name="Dataset", description="Camera file or COLMAP model folder (for Dataset)",
                            subtype="FILE_PATH")
    images: StringProperty(name="Images", description="Folder of the dataset's photos (for Dataset)",
                           subtype="DIR_PATH")

    _job = None
    _timer = None

    @classmethod
    def poll(cls, context):
        splat = active_splat(context)
        if splat is None:
            return False
        if refining(splat.name):
            cls.poll_message_set(f"{splat.name!r} is being refined already (Esc cancels it)")
            return False
        return True

    def _start(self, context):
        from ...bridge.refine_job import RefineJob

        self._splat_name = active_splat(context).name
        args, options = api.refine_settings(active_splat(context), self.cameras, dataset=self.dataset or None,
                                            images=self.images or None)
        return RefineJob(*args, **options).start()

    def execute(self, context):
        try:
            report = api.refine(active_splat(context), self.cameras, dataset=self.dataset or None,
                                images=self.images or None)
        except USER_ERRORS as exc:
            return report_failure(self, exc)
        self.report({"INFO"}, f"Refined {report.get('trainable', report.get('moved', '?'))} Gaussians")
        return {"FINISHED"}

    def invoke(self, context, event):
        try:
            self._job = self._start(context)
        except USER_ERRORS as exc:
            return report_failure(self, exc)
        wm = context.window_manager
        self._timer = wm.event_timer_add(0.25, window=context.window)
        wm.progress_begin(0, 1000)
        wm.modal_handler_add(self)
        REFINE_STATES[self._splat_name] = "running"
        refine_progress.show(context, self._splat_name, 0.0, self._job.status())
        return {"RUNNING_MODAL"}

    def modal(self, context, event):
        if event.type == "ESC":
            self._job.cancel()
            self._job.wait()
            self._finish(context)
            REFINE_STATES[self._splat_name] = "cancelled"
            self.report({"WARNING"}, "Refinement cancelled; the splat is unchanged")
            return {"CANCELLED"}
        if event.type != "TIMER":
            return {"PASS_THROUGH"}
        state = self._job.poll()
        if state == "running":
            context.window_manager.progress_update(int(1000 * self._job.fraction()))
            refine_progress.show(context, self._splat_name, self._job.fraction(), self._job.status())
            self._redraw_sidebars(context)
            return {"RUNNING_MODAL"}
        self._finish(context)
        REFINE_STATES[self._splat_name] = state
        return self._conclude(context, state)

    def cancel(self, context):
        """Blender ends the operator without an event (a file is opened, the window closes): the job
        stops and nothing is written back, so the .blend holds no half-refined splat."""
        self._job.cancel()
        self._job.wait()
        self._finish(context)
        REFINE_STATES[self._splat_name] = "cancelled"

    def _conclude(self, context, state):
        from ..adapter import splat_object as so

        if state == "failed":
            return report_failure(self, self._job.error)
        if state == "cancelled":
            return {"CANCELLED"}
        splat = bpy.data.objects.get(self._splat_name)
        if splat is None:
            self.report({"ERROR"}, f"{self._splat_name!r} was deleted during the refinement")
            return {"CANCELLED"}
        so.write_refined(splat, self._job.result)
        self.report({"INFO"}, self._job.summary(splat.name))
        return {"FINISHED"}

    @staticmethod
    def _redraw_sidebars(context):
        """The sidebar's bar follows the job (a panel redraws only when something asks it to)."""
        screen = context.screen
        for area in (screen.areas if screen is not None else ()):
            if area.type == "VIEW_3D":
                for region in area.regions:
                    if region.type == "UI":
                        region.tag_redraw()

    def _finish(self, context):
        wm = context.window_manager
        wm.event_timer_remove(self._timer)
        wm.progress_end()
        refine_progress.hide(context, self._splat_name)


CLASSES = (ARAPGS_OT_refine,)
