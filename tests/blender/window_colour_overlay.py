"""The splats' colours in Solid and Material Preview shading, beside F12, in a real Blender window
(run under Xvfb by tests/test_blender.py):

    xvfb-run -a -s "-screen 0 1280x800x24" blender --factory-startup --enable-event-simulate \
        SAMPLE.blend --python tests/blender/window_colour_overlay.py -- --out DIR [--count N]

The sample (Figure and Bar, the Standard view transform) seen through its camera, overlays off
(no grid or handles over the splats): a screenshot in Solid shading with the Points display, with
the Quality display (the colour overlay draws both), in Material Preview with the sample's engine
(Gaussian Splat: its rasterizer draws Material Preview), then with EEVEE as the scene's engine, as
in any scene not rendered by Gaussian Splat: Material Preview with the Points display (EEVEE below
4.2 draws no point cloud: the colour overlay draws it) and with the Quality display (EEVEE draws the
shards' emission material), Rendered shading with EEVEE and the Points display (the overlay again:
it once showed nothing but the selection outline), and F12 (Gaussian Splat again) at the view's
camera-frame size.
Then a cube put between the camera and the Figure's head: Solid shading again (the cube must hide
the colours behind it). Redraw times (``wm.redraw_timer``, a full 3D-view redraw) with the colour
overlay and without it, in Solid shading with the Points display. ``--count N`` replaces the sample's
splats with one N-Gaussian figure for the timings (no screenshots but the Solid ones). Records the
camera frame's rectangle in window pixels. Writes DIR/results.json.
"""

import os
import sys
import time

import bpy

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
from window_steps import enable_addon, run_steps, screenshot, view3d  # noqa: E402

ARGS = sys.argv[sys.argv.index("--") + 1:] if "--" in sys.argv else []
OUT = ARGS[ARGS.index("--out") + 1]
COUNT = int(ARGS[ARGS.index("--count") + 1]) if "--count" in ARGS else 0
RESULTS = {"steps": [], "shots": {}, "count": COUNT}
REDRAWS = 8


def space():
    return view3d()[1].spaces.active


def splats():
    from arap_gs.blender.adapter import splat_object as so

    return [o for o in bpy.data.objects if so.is_splat(o)]


def set_display(quality):
    for obj in splats():
        obj.arap_gs.display_quality = quality


def camera_frame():
    """[x0, y0, x1, y1]: the camera frame in window pixels (origin bottom left)."""
    from bpy_extras.view3d_utils import location_3d_to_region_2d

    window, area, regions = view3d()
    region = regions["WINDOW"]
    camera = bpy.context.scene.camera
    corners = [camera.matrix_world @ c for c in camera.data.view_frame(scene=bpy.context.scene)]
    points = [location_3d_to_region_2d(region, area.spaces.active.region_3d, c) for c in corners]
    xs, ys = [p.x + region.x for p in points], [p.y + region.y for p in points]
    return [min(xs), min(ys), max(xs), max(ys)]


def prepare():
    enable_addon()
    if COUNT:
        from arap_gs import samples
        from arap_gs.blender import api

        for obj in splats():
            bpy.data.objects.remove(obj)
        api.new_splat_object(samples.head_on_neck(COUNT), "Figure", axis="Y_UP")
    for obj in bpy.context.view_layer.objects:
        obj.select_set(False)
    window, area, regions = view3d()
    s = area.spaces.active
    s.overlay.show_overlays = False
    s.shading.type = "SOLID"
    s.region_3d.view_perspective = "CAMERA"
    with bpy.context.temp_override(window=window, area=area, region=regions["WINDOW"]):
        bpy.ops.view3d.view_center_camera()  # the camera frame fills the view
    set_display(False)


def shot(name):
    def take():
        from arap_gs.blender import colour_overlay

        RESULTS["shots"][name] = {"path": screenshot(os.path.join(OUT, name + ".png")), "frame": camera_frame(),
                                  "shading": space().shading.type, "drawn": colour_overlay.STATS["drawn_objects"]}
    take.__name__ = "shot_" + name
    return take


def mode(shading, quality):
    """The view in ``shading`` with the given display."""
    def switch():
        set_display(quality)
        space().shading.type = shading
    switch.__name__ = f"to_{shading.lower()}_{'quality' if quality else 'points'}"
    return switch


def engine(name):
    """The scene's render engine: Material Preview is drawn by EEVEE unless it is Gaussian Splat."""
    def switch():
        bpy.context.scene.render.engine = name
    switch.__name__ = "engine_" + name.lower()
    return switch


def f12():
    scene = bpy.context.scene
    x0, y0, x1, y1 = camera_frame()
    scene.render.resolution_percentage = 100
    scene.render.resolution_x, scene.render.resolution_y = round(x1 - x0), round(y1 - y0)
    bpy.ops.render.render()
    path = os.path.join(OUT, "f12.png")
    bpy.data.images["Render Result"].save_render(filepath=path)
    RESULTS["f12"] = path


def add_occluder():
    """A cube between the camera and the Figure's head, in Solid shading with the Points display."""
    from mathutils import Vector

    camera = bpy.context.scene.camera
    head = bpy.data.objects["Figure"].matrix_world @ Vector((0, 0.9, 0)) if COUNT else None
    if head is None:
        head = Vector(bpy.data.objects["Figure.drag"].matrix_world.translation)
    where = camera.matrix_world.translation.lerp(head, 0.6)
    mesh = bpy.data.meshes.new("Occluder")
    import bmesh

    bm = bmesh.new()
    bmesh.ops.create_cube(bm, size=0.3)
    bm.to_mesh(mesh)
    cube = bpy.data.objects.new("Occluder", mesh)
    cube.location = where
    bpy.context.scene.collection.objects.link(cube)
    space().shading.type = "SOLID"
    set_display(False)
    from bpy_extras.view3d_utils import location_3d_to_region_2d

    window, area, regions = view3d()
    region = regions["WINDOW"]
    p = location_3d_to_region_2d(region, area.spaces.active.region_3d, where)
    RESULTS["occluder_centre"] = [p.x + region.x, p.y + region.y]


def redraw_seconds():
    window, area, regions = view3d()
    with bpy.context.temp_override(window=window, area=area, region=regions["WINDOW"]):
        bpy.ops.wm.redraw_timer(type="DRAW", iterations=1)  # warm: batches built, shaders compiled
        t0 = time.perf_counter()
        bpy.ops.wm.redraw_timer(type="DRAW", iterations=REDRAWS)
    return (time.perf_counter() - t0) / REDRAWS


def timings():
    """Solid shading with the Points display, then Quality: redraws with and without the overlay,
    alternated (two rounds each) so that load on the shared cores hits both alike."""
    from arap_gs.blender import colour_overlay

    space().shading.type = "SOLID"
    figures = {}
    for quality in (False, True):
        set_display(quality)
        bpy.context.view_layer.update()
        runs = {True: [], False: []}
        for _ in range(2):
            for enabled in (True, False):
                colour_overlay.enabled = enabled
                runs[enabled].append(redraw_seconds())
        colour_overlay.enabled = True
        figures["quality" if quality else "points"] = {
            "with_overlay_s": min(runs[True]), "without_overlay_s": min(runs[False]),
            "overlay_draw_s": colour_overlay.STATS["draw_s"]}
    figures["batch_build_s"] = colour_overlay.STATS["build_s"]
    RESULTS["redraw"] = figures
    set_display(False)


STEPS = [(0.5, prepare), (1.5, shot("solid_points")), (0.1, mode("SOLID", True)), (1.5, shot("solid_quality"))]
if not COUNT:
    STEPS += [(0.1, mode("MATERIAL", False)), (5.0, shot("material_engine")), (0.1, engine("BLENDER_EEVEE")),
              (0.1, mode("MATERIAL", False)), (6.0, shot("eevee_points")), (0.1, mode("MATERIAL", True)),
              (6.0, shot("eevee_quality")), (0.1, mode("RENDERED", False)), (3.0, shot("eevee_rendered_points")),
              (0.1, engine("ARAPGS_SPLAT")), (0.1, f12), (0.1, add_occluder),
              (1.5, shot("solid_occluded"))]
STEPS += [(0.5, timings)]
run_steps(STEPS, RESULTS, OUT)
