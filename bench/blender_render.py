"""Benchmark: F12 with the "Gaussian Splat" render engine against the engine's own render of the same
view, in the same Blender process.

    blender -b --factory-startup --python bench/blender_render.py -- \
        [--counts 150000 1000000] [--size 1920 1080] [--repeats 3] [--out bench/results/blender_render.json]
    python bench/blender_render.py -- ...          (the same with the bpy module, e.g. Blender 5.3)

A synthetic splat (bench/sheet_scene.py, SH degree 3) is seen by a scene camera at ``size``. Each F12 is
``bpy.ops.render.render()`` (what F12 and ``blender -b -f`` run); its per-step seconds come from the
engine (render_engine.LAST_RENDER_STEPS: camera, gather = reading the splat's attributes into one
world-space scene, rasterize, pixels = conversion to Blender's scene-linear bottom-up RGBA, write = the
render result's pass written and handed back). The peer, timed in the same process, each call right
after an F12: ``arap_gs.render`` of the same Gaussians (already in memory) from the same camera. F12 is timed again with Persistent Data
(scene.render.use_persistent_data: the engine, and its rasterizer workspace, kept between renders).
Reported per size: medians, F12 / engine, and the largest difference between F12's pixels (read back
from the Render Result) and the engine's.
The gather step's floor in Blender's API is measured too: every float attribute of the splat read with
``foreach_get`` into preallocated buffers. ``--write-by-assignment`` writes the pass as the add-on did before (``rect = pixels``) for the
before/after breakdown.
"""

import argparse
import json
import os
import statistics
import sys
import time

import bpy  # first: with the bpy module, importing bpy puts addon_utils on sys.path
import addon_utils
import numpy as np

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
from json_out import write_json  # noqa: E402
from sheet_scene import sheet  # noqa: E402


def parse():
    argv = sys.argv[sys.argv.index("--") + 1:] if "--" in sys.argv else []
    p = argparse.ArgumentParser(prog="blender_render.py")
    p.add_argument("--counts", type=int, nargs="+", default=[150_000, 1_000_000])
    p.add_argument("--size", type=int, nargs=2, default=[1920, 1080])
    p.add_argument("--repeats", type=int, default=3)
    p.add_argument("--write-by-assignment", action="store_true")
    p.add_argument("--out", default=None)
    return p.parse_args(argv)


def make_camera(scene, size):
    from mathutils import Vector

    cam = bpy.data.objects.new("Camera", bpy.data.cameras.new("Camera"))
    scene.collection.objects.link(cam)
    cam.location = (0.0, -2.6, 1.6)
    cam.rotation_euler = (Vector((0.0, 0.0, 0.0)) - cam.location).to_track_quat("-Z", "Y").to_euler()
    scene.camera = cam
    scene.render.resolution_x, scene.render.resolution_y = size
    scene.render.resolution_percentage = 100
    bpy.context.view_layer.update()
    return cam


def assign_rect(render_pass, pixels):
    render_pass.rect = pixels  # the add-on's write before foreach_set


def render_result_pixels(width, height):
    """The Render Result's Combined pass (H*W, 4) as the viewer node sees it."""
    image = bpy.data.images["Render Result"]
    # Render Result's pixels are not readable through image.pixels; save it and read it back.
    path = os.path.join(bpy.app.tempdir or "/tmp", "blender_render_bench.exr")
    image.save_render(path)
    saved = bpy.data.images.load(path)
    pixels = np.empty(width * height * 4, np.float32)
    saved.pixels.foreach_get(pixels)
    bpy.data.images.remove(saved)
    os.remove(path)
    return pixels.reshape(height, width, 4)


ATTRIBUTE_PROPERTY = {"FLOAT": ("value", 1), "FLOAT_VECTOR": ("vector", 3), "FLOAT_COLOR": ("color", 4),
                      "QUATERNION": ("value", 4)}


def attribute_read_floor(obj):
    """(seconds, floats): Blender's own API floor of the gather step: every float attribute of the
    splat's data read with foreach_get into preallocated float32 buffers, nothing else."""
    attributes = [a for a in obj.data.attributes if a.data_type in ATTRIBUTE_PROPERTY]
    buffers = [np.empty(len(a.data) * ATTRIBUTE_PROPERTY[a.data_type][1], np.float32) for a in attributes]
    t0 = time.perf_counter()
    for a, buffer in zip(attributes, buffers):
        a.data.foreach_get(ATTRIBUTE_PROPERTY[a.data_type][0], buffer)
    return time.perf_counter() - t0, sum(b.size for b in buffers)


def measure(arap_gs, api, engine_module, n, size, repeats):
    from arap_gs.blender.adapter import render_view
    from arap_gs.bridge import camera as bc

    bpy.ops.wm.read_homefile(use_empty=True)
    scene = bpy.context.scene
    splat = sheet(arap_gs, n)
    obj = api.new_splat_object(splat, "Sheet")
    scene.render.engine = "ARAPGS_SPLAT"
    scene.render.film_transparent = True  # black background, alpha kept: both sides render over black
    scene.render.image_settings.file_format = "OPEN_EXR"
    scene.render.image_settings.color_depth = "32"  # full float: the comparison below is exact
    cam = make_camera(scene, size)
    camera = bc.opencv_camera(render_view.blender_camera(scene, cam))
    def f12_then_engine(times, step_list, engine_times):
        # F12 and the engine's render alternate, so that both see the same load on a shared machine.
        t0 = time.perf_counter()
        assert bpy.ops.render.render() == {"FINISHED"}
        times.append(time.perf_counter() - t0)
        step_list.append(dict(engine_module.LAST_RENDER_STEPS))
        t0 = time.perf_counter()
        image = arap_gs.render(splat, camera)
        engine_times.append(time.perf_counter() - t0)
        return image

    f12, steps, engine = [], [], []
    for _ in range(repeats):
        image = f12_then_engine(f12, steps, engine)
    # Persistent Data (scene.render.use_persistent_data): Blender keeps the engine between renders
    # (and frames), and with it the rasterizer's workspace.
    scene.render.use_persistent_data = True
    assert bpy.ops.render.render() == {"FINISHED"}  # allocates the workspace that the others reuse
    persistent, persistent_steps, persistent_engine = [], [], []
    for _ in range(repeats):
        image = f12_then_engine(persistent, persistent_steps, persistent_engine)
    scene.render.use_persistent_data = False
    # F12's pixels against the engine's (transparent film: linear premultiplied RGBA).
    expected = render_view.to_render_pixels(image["rgb"], image["alpha"], True).reshape(size[1], size[0], 4)
    got = render_result_pixels(*size)
    diff = float(np.abs(got - expected).max())
    floors = [attribute_read_floor(obj) for _ in range(repeats)]
    median_steps = {k: statistics.median(s[k] for s in steps) for k in steps[0]}
    f12_s, engine_s = statistics.median(f12), statistics.median(engine)
    return {"gaussians": n, "size": size, "storage": "native" if api_is_native() else "mesh",
            "f12_median_s": f12_s, "f12_all_s": f12, "engine_median_s": engine_s, "engine_all_s": engine,
            "f12_over_engine": f12_s / engine_s, "steps_median_s": median_steps,
            "persistent_data_f12_median_s": statistics.median(persistent),
            "persistent_data_engine_median_s": statistics.median(persistent_engine),
            "persistent_data_f12_over_engine": statistics.median(persistent) / statistics.median(persistent_engine),
            "persistent_data_steps_median_s": {k: statistics.median(s[k] for s in persistent_steps)
                                               for k in persistent_steps[0]},
            "outside_steps_median_s": f12_s - sum(median_steps.values()),
            "gather_floor_foreach_get_median_s": statistics.median(f for f, _ in floors),
            "gather_floor_floats": floors[0][1],
            "max_abs_pixel_difference_f12_vs_engine": diff}


def api_is_native():
    from arap_gs.blender import compat

    return compat.has_native_splats()


def main():
    args = parse()
    if os.environ.get("ARAPGS_ADDON_PATH"):  # a source tree's addon/ folder (bench/blender_render_lanes.py)
        sys.path.insert(0, os.environ["ARAPGS_ADDON_PATH"])
    if addon_utils.enable("arap_gs", default_set=True) is None:
        sys.exit("blender_render.py: the arap_gs add-on is not installed (or run with PYTHONPATH=addon)")
    import arap_gs
    from arap_gs.blender import api, render_engine

    if args.write_by_assignment:
        render_engine.write_pass = assign_rect
    load = os.getloadavg()[0]
    rows = [measure(arap_gs, api, render_engine, n, args.size, args.repeats) for n in args.counts]
    result = {"benchmark": "blender_render", "blender": bpy.app.version_string, "cpu_count": os.cpu_count(),
              "load_average_1min": [load, os.getloadavg()[0]],
              "pass_write": "rect assignment (before)" if args.write_by_assignment else "foreach_set",
              "peer": "arap_gs.render of the same Gaussians from the same camera, same process", "sizes": rows}
    print(json.dumps(result, indent=2))
    if args.out:
        write_json(args.out, result)


main()
