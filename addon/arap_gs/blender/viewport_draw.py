"""Drawing the splat renderer's image in a 3D view (the engine's Rendered shading).

The image is rasterized at a fraction of the region's size (preference
``viewport_scale``) and drawn stretched over the region through Blender's
display-space shader, so colour management matches F12.
"""

import gpu
import numpy as np
from gpu_extras.presets import draw_texture_2d

from ..bridge import camera as bc
from ..bridge import display as disp
from . import view_notices
from .adapter import render_view
from .preferences import preferences


def _scale():
    prefs = preferences()
    return prefs.viewport_scale if prefs is not None else 0.5


def render_view_image(context, depsgraph, splats, scale):
    """(H*W*4 float32 scene-linear RGBA, w, h) of the splats seen from the 3D view."""
    from .. import render as rasterize

    region, view = context.region, context.region_data
    w, h = max(1, int(region.width * scale)), max(1, int(region.height * scale))
    camera = bc.viewport_camera(np.array(view.view_matrix), np.array(view.window_matrix), w, h)
    background = disp.linear_to_srgb(render_view.world_background(depsgraph.scene))
    image = rasterize(splats, camera, background=[float(c) for c in background])
    pixels = render_view.to_render_pixels(image["rgb"], image["alpha"], transparent=False)
    return pixels.reshape(-1), w, h


def draw_problem(engine, context, depsgraph, message):
    """The world colour and, over it, why the view shows no splats (never a blank view without a word)."""
    background = render_view.world_background(depsgraph.scene)  # the view's buffer is scene-linear
    gpu.state.active_framebuffer_get().clear(color=(*[float(c) for c in background], 1.0))
    view_notices.draw_problem(message, context.region)


def draw_splats(engine, context, depsgraph, splats, error=None):
    if splats is None:
        draw_problem(engine, context, depsgraph, error or "no splats gathered yet")
        return
    try:
        pixels, w, h = render_view_image(context, depsgraph, splats, _scale())
    except (ValueError, RuntimeError) as exc:
        engine.report({"WARNING"}, str(exc))
        draw_problem(engine, context, depsgraph, str(exc))
        return
    texture = gpu.types.GPUTexture((w, h), format="RGBA16F", data=gpu.types.Buffer("FLOAT", w * h * 4, pixels))
    gpu.state.blend_set("ALPHA_PREMULT")
    engine.bind_display_space_shader(depsgraph.scene)
    draw_texture_2d(texture, (0, 0), context.region.width, context.region.height)
    engine.unbind_display_space_shader()
    gpu.state.blend_set("NONE")
