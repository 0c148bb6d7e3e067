"""The selection where a view shows a splat's colours: Blender's outline off, bounding boxes on.

Blender outlines a selected object along every edge of its display geometry; a splat's display
is thousands of separate shards or points, so in Rendered shading (any engine) and Material
Preview the outline covers the splat with orange. A draw handler of every 3D view switches the
view's "Outline Selected" off while it shows a selected mesh splat in those shadings and back on
when it no longer does (the rules: bridge/outline_keeper.py), and draws each selected splat's
bounding box in the theme's selection colours instead, so what is selected stays visible.
Blender 5.3's own splats are Blender's to outline.
"""

import bpy
import gpu
from bpy.app.handlers import persistent
from bpy_extras.view3d_utils import location_3d_to_region_2d
from gpu_extras.batch import batch_for_shader
from mathutils import Vector

from ..bridge.outline_keeper import OutlineKeeper, hides_outline
from .adapter import splat_object as so
# The edges of Object.bound_box, whose corners 0-3 loop around the face at the lowest x and 4-7
# around the face at the highest, corner i + 4 opposite corner i.
BOX_EDGES = ((0, 1), (1, 2), (2, 3), (3, 0), (4, 5), (5, 6), (6, 7), (7, 4), (0, 4), (1, 5), (2, 6), (3, 7))

_keeper = OutlineKeeper()
_handle = None


def outlined_splats(context, space):
    """The selected mesh splats this view shows (the ones Blender's outline would speckle)."""
    if context.view_layer is None:
        return []
    return [o for o in context.selected_objects if so.is_splat(o) and not so.is_native(o)
            and o.visible_get(view_layer=context.view_layer, viewport=space)]


def _shader():
    try:
        return gpu.shader.from_builtin("UNIFORM_COLOR")
    except ValueError:  # Blender 3.4 names it by dimension
        return gpu.shader.from_builtin("2D_UNIFORM_COLOR")


def box_corners(obj):
    """The 8 corners of the box around the splat's Gaussian centres, in the object's frame, in
    Object.bound_box's order. (Its own bound_box is empty when the display is instances, as the
    Quality display is in Blender 3.x and 4.x.)"""
    p = so.read_positions(obj)
    if len(p) == 0:
        return []
    lo, hi = p.min(axis=0).astype(float), p.max(axis=0).astype(float)
    return [Vector((x, y, z)) for x, y, z in
            ((lo[0], lo[1], lo[2]), (lo[0], lo[1], hi[2]), (lo[0], hi[1], hi[2]), (lo[0], hi[1], lo[2]),
             (hi[0], lo[1], lo[2]), (hi[0], lo[1], hi[2]), (hi[0], hi[1], hi[2]), (hi[0], hi[1], lo[2]))]


def box_lines(obj, region, view):
    """The bounding box's edges in region pixels, leaving out those with an end behind the view."""
    corners = [location_3d_to_region_2d(region, view, obj.matrix_world @ c) for c in box_corners(obj)]
    if not corners:
        return []
    return [tuple(corners[i]) for a, b in BOX_EDGES if corners[a] is not None and corners[b] is not None
            for i in (a, b)]


def draw_boxes(context):
    """The bounding box of every selected mesh splat the view shows, in the theme's selection colours.
    Drawn in region pixels, after the engine's image and Blender's overlays (a 3D pass here lies
    under the image the engine draws over the whole view)."""
    theme = context.preferences.themes[0].view_3d
    active = context.view_layer.objects.active
    shader = _shader()
    gpu.state.line_width_set(2.0)
    for obj in outlined_splats(context, context.space_data):
        lines = box_lines(obj, context.region, context.region_data)
        if not lines:
            continue
        colour = theme.object_active if obj == active else theme.object_selected
        shader.bind()
        shader.uniform_float("color", (*colour, 1.0))
        batch_for_shader(shader, "LINES", {"pos": lines}).draw(shader)
    gpu.state.line_width_set(1.0)


def _draw():
    context = bpy.context
    space = context.space_data
    if space is None or space.type != "VIEW_3D":
        return
    hide = hides_outline(space.shading.type, bool(outlined_splats(context, space)))
    change = _keeper.decide(space.as_pointer(), hide, space.overlay.show_outline_selected)
    if change is not None:
        space.overlay.show_outline_selected = change
    if hide and space.overlay.show_overlays and not space.overlay.show_outline_selected:
        draw_boxes(context)


@persistent
def on_load_post(*_args):
    _keeper.forget()


def register():
    global _handle
    if _handle is None:
        _handle = bpy.types.SpaceView3D.draw_handler_add(_draw, (), "WINDOW", "POST_PIXEL")
    if on_load_post not in bpy.app.handlers.load_post:
        bpy.app.handlers.load_post.append(on_load_post)


def unregister():
    global _handle
    if _handle is not None:
        bpy.types.SpaceView3D.draw_handler_remove(_handle, "WINDOW")
        _handle = None
    if on_load_post in bpy.app.handlers.load_post:
        bpy.app.handlers.load_post.remove(on_load_post)
