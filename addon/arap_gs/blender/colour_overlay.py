"""The splats' colours in Solid shading (and EEVEE's Material Preview and Rendered views of Points)
below Blender 5.3.

Solid shading draws a mesh splat's Geometry Nodes display grey, and EEVEE below 4.2 draws no
point cloud, so its Material Preview and Rendered views of the Points display are empty
(Quality's shards EEVEE draws in their colours; with Gaussian Splat as the scene's engine its
rasterizer draws Material Preview and Rendered shading).
A draw handler of every 3D view (POST_VIEW, depth-tested against the scene) draws each visible
mesh splat's Gaussians where bridge.colour_overlay.draws_overlay says (Solid shading, and those
EEVEE views) as round discs in their colours, one batch per object, cached until the mesh's
geometry changes (a live step writes positions and the depsgraph reports it), and drawn through
the object's world matrix, so moving the object costs nothing. The rules (where, what colour,
how big, when stale): bridge/colour_overlay.py. Native splats (5.3+) are drawn by Blender and left
alone; in background mode there is no 3D view and nothing here runs.
"""

import time

import bpy
import gpu
import numpy as np
from bpy.app.handlers import persistent

from ..bridge import colour_overlay as rules
from ..bridge import display as disp
from .adapter import splat_object as so

_cache = rules.BatchCache()
_handle = None
_shader = None
enabled = True  # off: the views show the display alone (benchmarks compare the two)
# Seconds of the last draw of every splat in one view, and of the last batch build (tests, benchmarks).
STATS = {"draw_s": None, "build_s": None, "builds": 0, "draws": 0, "drawn_objects": 0}

_VERTEX = """
void main()
{
  vec4 clip = modelViewProjection * vec4(pos, 1.0);
  float r = radius * params.x;
  /* Depth as if the disc were r nearer the eye (view z + r: the projection's column 2, whose z and w
     are projectionTerms.y and .z), so that the display's own geometry around the centre does not
     hide it; x, y and w stay those of the centre. */
  float front_z = clip.z + projectionTerms.y * r;
  float front_w = clip.w + projectionTerms.z * r;
  float depth = front_w > 0.0 ? front_z / front_w * clip.w : clip.z;
  gl_Position = vec4(clip.xy, max(depth, -0.99999 * clip.w), clip.w);
  gl_PointSize = clamp(r * projectionTerms.x * projectionTerms.w / clip.w, 1.0, params.y);
  if (colour.a < params.z || !(r > 0.0)) {
    gl_Position = vec4(2.0, 2.0, 2.0, 1.0); /* outside the view: not drawn */
  }
  vColour = colour.rgb;
}
"""

_FRAGMENT = """
void main()
{
  vec2 d = gl_PointCoord * 2.0 - 1.0;
  if (dot(d, d) > 1.0) {
    discard;
  }
  vec3 c = max(vColour, vec3(0.0));
  /* The colour is scene-linear: an sRGB framebuffer (the 3D view's) encodes it itself. */
  if (!srgbTarget) {
    c = mix(c * 12.92, 1.055 * pow(c, vec3(1.0 / 2.4)) - 0.055, step(vec3(0.0031308), c));
  }
  fragColor = vec4(c, 1.0);
}
"""


def shader():
    """The overlay's shader, made on first use (never in background mode)."""
    global _shader
    if _shader is None:
        interface = gpu.types.GPUStageInterfaceInfo("arapgs_colour_overlay")
        interface.smooth("VEC3", "vColour")
        info = gpu.types.GPUShaderCreateInfo()
        info.push_constant("MAT4", "modelViewProjection")
        # The projection's [1][1], [2][2] and [3][2] entries and the view's height in pixels.
        info.push_constant("VEC4", "projectionTerms")
        # Splat Size times the object's scale, the largest disc in pixels, the least opacity drawn.
        info.push_constant("VEC4", "params")
        info.push_constant("BOOL", "srgbTarget")  # set by Blender on bind, as for its own shaders
        info.vertex_in(0, "VEC3", "pos")
        info.vertex_in(1, "VEC4", "colour")
        info.vertex_in(2, "FLOAT", "radius")
        info.vertex_out(interface)
        info.fragment_out(0, "VEC4", "fragColor")
        info.vertex_source(_VERTEX)
        info.fragment_source(_FRAGMENT)
        _shader = gpu.shader.create_from_info(info)
    return _shader


def _read(attr, key, n, width):
    out = np.empty(n * width, dtype=np.float32)
    attr.data.foreach_get(key, out)
    return out.reshape(n, width) if width > 1 else out


def build_batch(mesh, quality):
    """The object's batch: centres, colours (scene-linear RGB, alpha) and disc radii."""
    n = len(mesh.vertices)
    positions = np.empty(3 * n, dtype=np.float32)
    mesh.vertices.foreach_get("co", positions)
    attributes = mesh.attributes
    colours = _read(attributes[disp.COLOR], "color", n, 4)
    if quality:
        radii = rules.disc_radii(scale=_read(attributes[disp.SCALE], "vector", n, 3), quality=True)
    else:
        radii = rules.disc_radii(radius=_read(attributes[disp.RADIUS], "value", n, 1))
    fmt = gpu.types.GPUVertFormat()
    fmt.attr_add(id="pos", comp_type="F32", len=3, fetch_mode="FLOAT")
    fmt.attr_add(id="colour", comp_type="F32", len=4, fetch_mode="FLOAT")
    fmt.attr_add(id="radius", comp_type="F32", len=1, fetch_mode="FLOAT")
    vbo = gpu.types.GPUVertBuf(fmt, n)
    vbo.attr_fill("pos", positions.reshape(n, 3))
    vbo.attr_fill("colour", colours)
    vbo.attr_fill("radius", radii)
    return gpu.types.GPUBatch(type="POINTS", buf=vbo)


def drawable(obj, space, view_layer):
    """A mesh splat with its display attributes, visible in this view and not in Edit Mode."""
    if obj.type != "MESH" or not so.is_splat(obj) or obj.mode == "EDIT":
        return False
    if not obj.visible_get(view_layer=view_layer, viewport=space):
        return False
    attributes = obj.data.attributes
    return all(attributes.get(name) is not None for name in (disp.COLOR, disp.RADIUS, disp.SCALE))


def batch_of(obj):
    mesh = obj.data
    quality = bool(so.settings(obj).display_quality)
    signature = (mesh.as_pointer(), len(mesh.vertices), quality)
    batch = _cache.get(obj.name, signature)
    if batch is None:
        t0 = time.perf_counter()
        batch = build_batch(mesh, quality)
        STATS["build_s"] = time.perf_counter() - t0
        STATS["builds"] += 1
        _cache.put(obj.name, signature, mesh.name, batch)
    return batch


def object_scale(obj):
    """The object's mean axis scale: disc radii are in its units."""
    return float(np.cbrt(abs(np.linalg.det(np.array(obj.matrix_world)[:3, :3])))) or 1.0


def overlaid(obj, shading_type, eevee_view, eevee_points):
    return rules.draws_overlay(shading_type, bool(so.settings(obj).display_quality), eevee_view, eevee_points)


def draw_splats(context, space):
    from .render_engine import ARAPGS_RenderEngine

    region, view = context.region, context.region_data
    eevee_view = rules.eevee_draws(space.shading.type, context.scene.render.engine, ARAPGS_RenderEngine.bl_idname)
    eevee_points = rules.eevee_draws_point_clouds(bpy.app.version)
    objects = [o for o in context.view_layer.objects if drawable(o, space, context.view_layer)
               and overlaid(o, space.shading.type, eevee_view, eevee_points)]
    STATS["drawn_objects"] = len(objects)
    if not objects:
        return
    sh = shader()
    gpu.state.depth_test_set("LESS_EQUAL")
    gpu.state.depth_mask_set(True)
    gpu.state.program_point_size_set(True)
    projection = view.window_matrix
    sh.bind()
    sh.uniform_float("projectionTerms", (projection[1][1], projection[2][2], projection[3][2], float(region.height)))
    for obj in objects:
        batch = batch_of(obj)
        sh.uniform_float("modelViewProjection", view.perspective_matrix @ obj.matrix_world)
        sh.uniform_float("params", (float(so.settings(obj).splat_size) * object_scale(obj), rules.DISC_LIMIT_PX,
                                    rules.MIN_ALPHA, 0.0))
        batch.draw(sh)
    gpu.state.program_point_size_set(False)
    gpu.state.depth_mask_set(False)
    gpu.state.depth_test_set("NONE")


def _draw():
    context = bpy.context
    space = context.space_data
    if space is None or space.type != "VIEW_3D":
        return
    if not enabled or space.shading.type not in ("SOLID", "MATERIAL", "RENDERED"):
        STATS["drawn_objects"] = 0
        return
    t0 = time.perf_counter()
    try:
        draw_splats(context, space)
    except Exception as exc:  # a draw callback that raises is called again on every redraw
        print(f"ARAP-GS colour overlay: {exc}")
    STATS["draw_s"] = time.perf_counter() - t0
    STATS["draws"] += 1


@persistent
def on_depsgraph_update(scene, depsgraph):
    names = [u.id.original.name for u in depsgraph.updates
             if u.is_updated_geometry and isinstance(u.id, (bpy.types.Object, bpy.types.Mesh))]
    if names:
        _cache.geometry_changed(names)
    if any(isinstance(u.id, bpy.types.Scene) for u in depsgraph.updates):  # objects added or deleted
        _cache.keep_only(o.name for o in bpy.data.objects)


@persistent
def on_undo_redo(*_args):
    _cache.all_changed()


@persistent
def on_load_post(*_args):
    _cache.forget()


_HANDLERS = (("depsgraph_update_post", on_depsgraph_update), ("undo_post", on_undo_redo),
             ("redo_post", on_undo_redo), ("load_post", on_load_post))


def register():
    global _handle
    if _handle is None:
        _handle = bpy.types.SpaceView3D.draw_handler_add(_draw, (), "WINDOW", "POST_VIEW")
    for name, handler in _HANDLERS:
        handlers = getattr(bpy.app.handlers, name)
        if handler not in handlers:
            handlers.append(handler)


def unregister():
    global _handle, _shader
    if _handle is not None:
        bpy.types.SpaceView3D.draw_handler_remove(_handle, "WINDOW")
        _handle = None
    for name, handler in _HANDLERS:
        handlers = getattr(bpy.app.handlers, name)
        if handler in handlers:
            handlers.remove(handler)
    _cache.forget()
    _shader = None
