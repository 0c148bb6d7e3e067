"""The add-on preferences (Edit > Preferences > Add-ons > ARAP-GS) and their accessor."""

import bpy
from bpy.props import BoolProperty, EnumProperty, FloatProperty, IntProperty, StringProperty

ADDON_PACKAGE = __package__[: __package__.rindex(".blender")]


class ARAPGS_Preferences(bpy.types.AddonPreferences):
    bl_idname = ADDON_PACKAGE

    default_quality: BoolProperty(name="Quality Display by Default",
                                  description="Imported splats start in the ellipsoid display mode",
                                  default=False)
    handle_radius: FloatProperty(name="Default Handle Radius",
                                 description="Radius of new handles, as a fraction of the splat's size",
                                 default=0.15, min=0.001, max=10.0)
    live_interval: FloatProperty(name="Live Update Interval",
                                 description="Seconds between live re-solves while a handle moves",
                                 default=0.05, min=0.01, max=1.0, subtype="TIME", unit="TIME")
    live_nodes: IntProperty(
        name="Live Nodes", description="At most this many nodes in the live preview while a handle moves; "
        "as many as the edit's own (16384 by default) make the preview's nodes the release's, so that the "
        "release changes little; fewer are faster", default=16384, min=16, soft_max=65536)
    live_iterations: IntProperty(
        name="Live Iterations", description="ARAP iterations per live preview step (the release uses the edit's)",
        default=4, min=1, max=100)
    viewport_scale: FloatProperty(
        name="Viewport Resolution",
        description="Resolution of the Rendered viewport shading relative to the 3D view (lower is faster)",
        default=0.5, min=0.1, max=1.0, subtype="FACTOR")
    settle_delay: FloatProperty(
        name="Release Delay",
        description="Seconds without handle movement after which the full update (all attributes) runs",
        default=0.3, min=0.05, max=5.0, subtype="TIME", unit="TIME")

    prior: EnumProperty(
        name="Image Prior", description="What enhances the renders that supervise the refinement",
        items=[("esrgan", "ESRGAN (slim)", "UpscalerJS ESRGAN x2, slim model: carried in the add-on, works as installed"),
               ("esrgan:medium", "ESRGAN (medium)", "UpscalerJS ESRGAN x2, medium model (its files: see Model Cache)"),
               ("esrgan:thick", "ESRGAN (thick)", "UpscalerJS ESRGAN x2, thick model (its files: see Model Cache)"),
               ("realesrgan:general", "Real-ESRGAN (general x4v3)",
                "Real-ESRGAN x4, realesr-general-x4v3: compact, fast (its files: see Model Cache)"),
               ("realesrgan:x4plus", "Real-ESRGAN (x4plus)",
                "Real-ESRGAN x4, RealESRGAN_x4plus: 23 RRDB blocks, about 14x slower than general (its files: see "
                "Model Cache)"),
               ("none", "None", "No enhancement: supervise with the renders themselves (the paper's ablation)"),
               ("CUSTOM", "Custom",
                "A prior spec: esrgan:PATH, realesrgan:PATH.param, torchscript:PATH or command:TEMPLATE")],
        default="esrgan")
    prior_custom: StringProperty(name="Custom Prior", description="Prior spec used when Image Prior is Custom")
    model_cache: StringProperty(
        name="Model Cache", description="Folder holding prior models the add-on does not carry (esrgan-medium/, "
        "esrgan-thick/, realesrgan/); looked in first, then $ARAPGS_MODEL_CACHE, the add-on's own models "
        "(ESRGAN slim) and a source tree's .cache/models", subtype="DIR_PATH")
    refine_iterations: IntProperty(name="Refine Iterations",
                                   description="Optimisation steps (0: by scene size, as in the paper)",
                                   default=0, min=0, max=100000)
    refine_size: IntProperty(name="Refine Image Size", description="Longest side of the supervision images",
                             default=256, min=32, max=4096)
    refine_orbit: IntProperty(name="Orbit Cameras", description="Cameras of the automatic orbit around the edit",
                              default=24, min=1, max=512)

    def prior_spec(self):
        return self.prior_custom if self.prior == "CUSTOM" else self.prior

    def draw(self, context):
        from .. import native

        layout = self.layout
        from .. import capabilities

        if not native.native_available():
            box = layout.box()
            box.alert = True
            for line in _wrap(native.native_error(), 90):
                box.label(text=line)
        for problem in capabilities.problems().values():
            box = layout.box()
            for line in _wrap(problem, 90):
                box.label(text=line)
        layout.prop(self, "default_quality")
        layout.prop(self, "handle_radius")
        layout.prop(self, "live_interval")
        layout.prop(self, "settle_delay")
        row = layout.row()
        row.prop(self, "live_nodes")
        row.prop(self, "live_iterations")
        layout.prop(self, "viewport_scale")
        box = layout.box()
        box.label(text="Refinement")
        box.prop(self, "prior")
        if self.prior == "CUSTOM":
            box.prop(self, "prior_custom")
        box.prop(self, "model_cache")
        row = box.row()
        row.prop(self, "refine_iterations")
        row.prop(self, "refine_size")
        row.prop(self, "refine_orbit")


def _wrap(text, width):
    import textwrap

    return textwrap.wrap(text or "", width) or [""]


def preferences(context=None):
    """The add-on preferences, or None when the add-on is loaded without being enabled."""
    context = context or bpy.context
    addon = context.preferences.addons.get(ADDON_PACKAGE)
    return addon.preferences if addon is not None else None


CLASSES = (ARAPGS_Preferences,)
