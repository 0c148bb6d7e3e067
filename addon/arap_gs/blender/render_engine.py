"""The render engine "Gaussian Splat": F12 and ``blender -b file.blend -f 1``
render the visible splat objects with the native rasterizer (real 3DGS
images with view-dependent SH colour, not the viewport approximation) from the
scene camera, over the world colour (or transparent with Film > Transparent).
The 3D view's Rendered shading draws the same renderer from the view (at the
preferences' viewport resolution); the Gaussians are gathered again only
when a splat's data change, a view change only re-rasterizes.

Only splat objects are drawn; other objects are ignored. Pixels are written
scene-linear, so with the Standard view transform the saved image equals the
3DGS render.
"""

import time

import bpy

from .. import native
from .adapter import render_view

# Seconds per step of the last F12 (camera, gather, rasterize, pixels, write): what
# bench/blender_render.py reports, and where a slow render's time went.
LAST_RENDER_STEPS = {}


class ARAPGS_RenderEngine(bpy.types.RenderEngine):
    bl_idname = "ARAPGS_SPLAT"
    bl_label = "Gaussian Splat"
    bl_use_preview = False
    bl_use_postprocess = True

    def render(self, depsgraph):
        steps = {}
        # Blender keeps this instance from frame to frame only with Persistent Data
        # (scene.render.use_persistent_data; Cycles' Performance panel shows it, this engine has
        # none): then the rasterizer's workspace is reused, which saves allocating and
        # first-touching it per frame (about 0.1 s at 1M Gaussians, 1920 x 1080). The Gaussians
        # are gathered again every frame.
        if getattr(self, "_renderer", None) is None:
            from .. import Renderer

            self._renderer = Renderer()
        try:
            pixels, width, height = render_depsgraph(depsgraph, self.update_stats, steps, self._renderer)
        except (ValueError, RuntimeError, ImportError) as exc:
            self.report({"ERROR"}, native.native_error() if not native.native_available() else str(exc))
            return
        t0 = time.perf_counter()
        result = self.begin_result(0, 0, width, height)
        write_pass(result.layers[0].passes["Combined"], pixels)
        self.end_result(result)
        steps["write"] = time.perf_counter() - t0
        LAST_RENDER_STEPS.clear()
        LAST_RENDER_STEPS.update(steps)

    # --- viewport (Rendered shading) ---

    def view_update(self, context, depsgraph):
        # Gathered again when a splat's data or placement changed, or when the set of visible
        # splats did (hiding one sends no geometry update).
        visible = [obj.name for obj, _ in render_view.visible_splats(depsgraph)]
        if (getattr(self, "_splats", None) is None and getattr(self, "_error", None) is None
                or visible != getattr(self, "_visible", None)
                or any(u.is_updated_geometry or u.is_updated_transform for u in depsgraph.updates)):
            self._visible = visible
            try:
                self._splats = render_view.scene_for_render(depsgraph)
                self._error = None
            except (ValueError, RuntimeError, ImportError) as exc:
                self._splats, self._error = None, str(exc)

    def view_draw(self, context, depsgraph):
        from .viewport_draw import draw_splats

        draw_splats(self, context, depsgraph, getattr(self, "_splats", None), getattr(self, "_error", None))


def write_pass(render_pass, pixels):
    """Writes (H*W, 4) float32 pixels into a render pass.

    ``foreach_set`` copies the buffer in one call (milliseconds at 1920 x 1080); assigning
    ``rect`` converts every value through Python's sequence protocol (about a second there).
    """
    rect = render_pass.rect
    if not hasattr(rect, "foreach_set"):
        render_pass.rect = pixels
        return
    try:
        rect.foreach_set(pixels.reshape(-1))  # 4.2 on: the flat buffer
    except TypeError:  # 3.4 counts the outer dimension only: (H*W, 4)
        rect.foreach_set(pixels)


def render_depsgraph(depsgraph, status=None, steps=None, renderer=None):
    """(pixels (H*W, 4), width, height) of the depsgraph's scene seen by its camera.

    ``steps`` (a dict), when given, receives the seconds each step took; ``renderer``
    (arap_gs.Renderer) is the rasterizer to use (its workspace reused), a fresh one by default.
    """
    from .. import Renderer
    from ..bridge import camera as bc
    from ..bridge import display as disp

    steps = {} if steps is None else steps
    clock = time.perf_counter()

    def lap(name):
        nonlocal clock
        now = time.perf_counter()
        steps[name] = now - clock
        clock = now

    scene = depsgraph.scene
    camera = bc.opencv_camera(render_view.blender_camera(scene, scene.camera), name=scene.camera.name)
    transparent = scene.render.film_transparent
    background = [0.0, 0.0, 0.0] if transparent else disp.linear_to_srgb(render_view.world_background(scene))
    lap("camera")
    if status:
        status("", "Gathering splats")
    splats = render_view.scene_for_render(depsgraph)
    lap("gather")
    if status:
        status("", f"Rasterizing {splats.count:,} Gaussians")
    renderer = Renderer() if renderer is None else renderer
    image = renderer.render(splats, camera, background=[float(c) for c in background])
    lap("rasterize")
    pixels = render_view.to_render_pixels(image["rgb"], image["alpha"], transparent)
    lap("pixels")
    return pixels, camera.width, camera.height


def _compatible_panels():
    """Blender's own panels that make sense for this engine (output, dimensions, camera, world colour)."""
    wanted = {"RENDER_PT_format", "RENDER_PT_frame_range", "RENDER_PT_output", "RENDER_PT_color_management",
              "RENDER_PT_film", "DATA_PT_lens", "DATA_PT_camera", "DATA_PT_context_camera", "WORLD_PT_context_world",
              "EEVEE_WORLD_PT_surface", "WORLD_PT_world"}
    return [getattr(bpy.types, name) for name in wanted if hasattr(bpy.types, name)]


CLASSES = (ARAPGS_RenderEngine,)


def add_to_panels():
    for panel in _compatible_panels():
        if hasattr(panel, "COMPAT_ENGINES"):
            panel.COMPAT_ENGINES.add(ARAPGS_RenderEngine.bl_idname)


def remove_from_panels():
    for panel in _compatible_panels():
        if hasattr(panel, "COMPAT_ENGINES"):
            panel.COMPAT_ENGINES.discard(ARAPGS_RenderEngine.bl_idname)
