"""Figure: a real capture deformed as Blender 5.3's own splat object, rendered by Blender.

    python bench/blender_native_figure.py -- SCENE.ply --out docs/images/native_splat_before_after.png \
        [--engine BLENDER_EEVEE] [--work DIR]

(the bpy module of Blender 5.3+, with the add-on on PYTHONPATH or installed). Imports the
scene with File > Import > Gaussian Splat (a native splat object), puts an anchor at one
end of its longer horizontal extent and a drag at the other, lifts and tilts the drag
(a bend across the object), deforms, renders before and
after with Blender's own engine, writes the two renders side by side, exports the edited
splat and checks it against the engine's CLI on the same recipe (same bytes). Prints a
JSON summary.
"""

import argparse
import json
import math
import os
import subprocess
import sys
import time

import bpy  # first: with the bpy module, importing bpy puts addon_utils on sys.path
import addon_utils
import numpy as np
from mathutils import Vector


def parse():
    argv = sys.argv[sys.argv.index("--") + 1:] if "--" in sys.argv else []
    p = argparse.ArgumentParser(prog="blender_native_figure.py")
    p.add_argument("scene")
    p.add_argument("--out", required=True)
    p.add_argument("--engine", default="BLENDER_EEVEE")
    p.add_argument("--work", default="/tmp/arapgs_native_figure")
    p.add_argument("--size", type=int, nargs=2, default=(480, 360))
    p.add_argument("--axis", default="Y_DOWN", help="the file's up axis, as File > Import > Gaussian Splat")
    return p.parse_args(argv)


def frame_camera(obj, points, size):
    """A camera looking at the splat from the front, a little above, framing its bounding sphere."""
    world = np.array(obj.matrix_world)
    p = points @ world[:3, :3].T + world[:3, 3]
    center = np.median(p, axis=0)  # robust to floaters far from the object
    radius = float(np.percentile(np.linalg.norm(p - center, axis=1), 99))
    cam = bpy.data.objects.new("Camera", bpy.data.cameras.new("Camera"))
    bpy.context.scene.collection.objects.link(cam)
    cam.data.lens = 50.0
    direction = Vector((0.0, -1.0, 0.55)).normalized()
    cam.location = Vector(center.tolist()) + direction * (5.0 * radius)
    cam.rotation_euler = (Vector(center.tolist()) - cam.location).to_track_quat("-Z", "Y").to_euler()
    scene = bpy.context.scene
    scene.camera = cam
    scene.render.resolution_x, scene.render.resolution_y = size
    scene.render.resolution_percentage = 100
    return center, radius


def render(path, engine):
    scene = bpy.context.scene
    scene.render.engine = engine
    scene.render.image_settings.file_format = "PNG"
    scene.render.filepath = path
    t0 = time.perf_counter()
    assert bpy.ops.render.render(write_still=True) == {"FINISHED"}
    return time.perf_counter() - t0


def read_png(path):
    image = bpy.data.images.load(path)
    w, h = image.size
    pixels = np.array(image.pixels[:], dtype=np.float32).reshape(h, w, 4)
    bpy.data.images.remove(image)
    return pixels


def write_side_by_side(paths, out, gap=8):
    images = [read_png(p) for p in paths]
    h, w = images[0].shape[:2]
    canvas = np.ones((h, len(images) * w + (len(images) - 1) * gap, 4), dtype=np.float32)
    for i, image in enumerate(images):
        canvas[:, i * (w + gap):i * (w + gap) + w] = image
    result = bpy.data.images.new("side_by_side", canvas.shape[1], h, alpha=False)
    result.pixels = canvas.reshape(-1)
    result.filepath_raw = out
    result.file_format = "PNG"
    result.save()


def main():
    args = parse()
    if addon_utils.enable("arap_gs", default_set=True) is None:
        sys.exit("blender_native_figure.py: the arap_gs add-on is not installed (or run with PYTHONPATH=addon)")
    from arap_gs.blender import api
    from arap_gs.blender.adapter import splat_object as so

    os.makedirs(args.work, exist_ok=True)
    bpy.ops.wm.read_homefile(use_empty=True)
    obj = api.import_ply(args.scene, axis=args.axis)
    assert so.is_native(obj), "this figure needs Blender 5.3+ (native splat objects)"
    obj.arap_gs.nodes = 4096
    points = so.read_positions(obj).astype(np.float64)
    center, radius = frame_camera(obj, points, args.size)
    world_points = points @ np.array(obj.matrix_world)[:3, :3].T + np.array(obj.matrix_world)[:3, 3]
    across = int(np.argmax(np.ptp(world_points[:, :2], axis=0)))  # the longer horizontal extent
    to_world = lambda q: tuple(obj.matrix_world @ Vector([float(v) for v in q]))  # noqa: E731
    low, high = points[np.argmin(world_points[:, across])], points[np.argmax(world_points[:, across])]
    api.add_handle(obj, "ANCHOR", at="NEAREST", location=to_world(low), radius=0.5 * radius)
    drag = api.add_handle(obj, "DRAG", at="NEAREST", location=to_world(high), radius=0.5 * radius)
    before = os.path.join(args.work, "before.png")
    seconds = {"render_before": render(before, args.engine)}
    # Lift the far side of the object and tilt it up: a bend across the object.
    drag.location.z += 0.6 * radius
    drag.rotation_euler[1 - across] = math.radians(-35 if across == 0 else 35)
    bpy.context.view_layer.update()
    t0 = time.perf_counter()
    summary = api.deform(obj)
    seconds["deform"] = time.perf_counter() - t0
    after = os.path.join(args.work, "after.png")
    seconds["render_after"] = render(after, args.engine)
    write_side_by_side([before, after], os.path.abspath(args.out))

    recipe = api.write_recipe(obj, os.path.join(args.work, "edit.json"))
    exported = api.export_ply(obj, os.path.join(args.work, "edited.ply"))
    cli_out = os.path.join(args.work, "cli.ply")
    package_parent = os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(api.__file__))))
    subprocess.run([sys.executable, "-m", "arap_gs", "deform", args.scene, "--recipe", recipe, "-o", cli_out],
                   check=True, env=dict(os.environ, PYTHONPATH=package_parent))
    same = open(exported, "rb").read() == open(cli_out, "rb").read()
    result = {"blender": bpy.app.version_string, "engine": args.engine, "scene": args.scene,
              "gaussians": so.count(obj), "moved": summary.get("moved_gaussians"), "seconds": seconds,
              "export_equals_cli": same, "figure": os.path.abspath(args.out)}
    print(json.dumps(result, indent=2))
    if not same:
        sys.exit("blender_native_figure.py: the export differs from the CLI's result")


main()
