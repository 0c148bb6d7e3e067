"""Drawing the splat renderer's image in a 3D view (the engine's Rendered shading).

The image is rasterized at a fraction of the region's size (preference
``viewport_scale``) and drawn stretched over the region through Blender's
display-space shader, so colour management matches F12. Its depth goes into the
view's depth buffer too (bridge/view_depth.py), so that the overlays Blender draws
afterwards (the floor grid, the axes) are hidden where the splat is in front of them.
"""

import gpu
import numpy as np
from gpu_extras.presets import draw_texture_2d

from ..bridge import camera as bc
from ..bridge import display as disp
from ..bridge.view_depth import eye_offset, window_depth
from . import compat, view_notices
from .adapter import render_view
from .preferences import preferences


def _scale():
    prefs = preferences()
    return prefs.viewport_scale if prefs is not None else 0.5


def render_view_image(context, depsgraph, splats, scale):
    """(H*W*4 float32 scene-linear RGBA, H*W float32 depth-buffer values, w, h) of the splats seen
    from the 3D view."""
    from .. import render as rasterize

    region, view = context.region, context.region_data
    w, h = max(1, int(region.width * scale)), max(1, int(region.height * scale))
    window_matrix = np.array(view.window_matrix)
    camera = bc.viewport_camera(np.array(view.view_matrix), window_matrix, w, h)
    background = disp.linear_to_srgb(render_view.world_background(depsgraph.scene))
    image = rasterize(splats, camera, background=[float(c) for c in background], depth=True)
    pixels = render_view.to_render_pixels(image["rgb"], image["alpha"], transparent=False)
    depth = window_depth(image["depth"], image["alpha"], window_matrix, eye_offset(window_matrix, bc.NEAR_Z))
    return pixels.reshape(-1), depth[::-1].reshape(-1), w, h  # rows bottom-up, as the colour's


_DEPTH_VERTEX = """
void main()
{
  uv = pos;
  gl_Position = vec4(2.0 * pos - 1.0, 0.0, 1.0);
}
"""

_DEPTH_FRAGMENT = """
void main()
{
  gl_FragDepth = texture(depthImage, uv).r;
  fragColor = vec4(0.0);
}
"""

_depth_shader = None


def depth_shader():
    """A full-view quad writing the depth texture's values into the depth buffer (colour writes off)."""
    global _depth_shader
    if _depth_shader is None:
        interface = gpu.types.GPUStageInterfaceInfo("arapgs_view_depth")
        interface.smooth("VEC2", "uv")
        info = gpu.types.GPUShaderCreateInfo()
        info.sampler(0, "FLOAT_2D", "depthImage")
        info.vertex_in(0, "VEC2", "pos")
        info.vertex_out(interface)
        info.fragment_out(0, "VEC4", "fragColor")
        info.vertex_source(_DEPTH_VERTEX)
        info.fragment_source(_DEPTH_FRAGMENT)
        compat.declare_depth_write(info)
        _depth_shader = gpu.shader.create_from_info(info)
    return _depth_shader


def write_depth(depth, w, h):
    """The view's depth buffer becomes the splat's depth (region-wide, stretched as the colour is)."""
    from gpu_extras.batch import batch_for_shader

    texture = gpu.types.GPUTexture((w, h), format="R32F", data=gpu.types.Buffer("FLOAT", w * h, depth))
    shader = depth_shader()
    batch = batch_for_shader(shader, "TRI_FAN", {"pos": ((0, 0), (1, 0), (1, 1), (0, 1))})
    gpu.state.color_mask_set(False, False, False, False)
    gpu.state.depth_test_set("ALWAYS")
    gpu.state.depth_mask_set(True)
    shader.bind()
    shader.uniform_sampler("depthImage", texture)
    batch.draw(shader)
    gpu.state.depth_mask_set(False)
    gpu.state.depth_test_set("NONE")
    gpu.state.color_mask_set(True, True, True, True)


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
        pixels, depth, w, h = render_view_image(context, depsgraph, splats, _scale())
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
    write_depth(depth, w, h)
