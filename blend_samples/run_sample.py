"""Runs the sample edit headless: renders before, moves the drag handles to their demo
targets, deforms, renders after, writes the edited PLYs, the recipes and a summary.

    blender -b blend_samples/figure_and_bar.blend --python blend_samples/run_sample.py -- --out OUT_DIR

Outputs in OUT_DIR: before.png, after.png, <object>.ply (as loaded), <object>_edited.ply,
<object>_recipe.json,
summary.json (deformation summaries, timings, files). Uses the add-on from the
user's Blender (or, if it is not installed, from this source tree).
"""

import argparse
import json
import os
import sys
import time

import bpy
import numpy as np
from mathutils import Matrix

HERE = os.path.dirname(os.path.abspath(__file__))
sys.path.insert(0, HERE)
import sample_addon  # noqa: E402


def enable_addon():
    sample_addon.enable_addon("run_sample.py")
    import arap_gs

    if not arap_gs.native_available():
        sys.exit(f"run_sample.py: {arap_gs.native_error()}")


def render(path):
    scene = bpy.context.scene
    scene.render.filepath = path
    scene.render.image_settings.file_format = "PNG"
    t0 = time.perf_counter()
    bpy.ops.render.render(write_still=True)
    return time.perf_counter() - t0


def move_to_demo_targets(splat):
    from arap_gs.blender import api

    moved = []
    for empty in api.handles(splat):
        if "arapgs_demo_target" in empty:
            local = np.array(empty["arapgs_demo_target"], dtype=np.float64).reshape(4, 4)
            empty.matrix_world = splat.matrix_world @ Matrix(local.tolist())
            moved.append(empty.name)
    bpy.context.view_layer.update()
    return moved


def main():
    argv = sys.argv[sys.argv.index("--") + 1:] if "--" in sys.argv else []
    parser = argparse.ArgumentParser(prog="run_sample.py")
    parser.add_argument("--out", required=True, help="folder for the renders, PLYs and summary")
    args = parser.parse_args(argv)
    enable_addon()
    from arap_gs.blender import api
    from arap_gs.blender.adapter import splat_object as so

    os.makedirs(args.out, exist_ok=True)
    summary = {"blend": bpy.data.filepath, "objects": {}}
    summary["render_before_s"] = render(os.path.join(args.out, "before.png"))
    for splat in [o for o in bpy.data.objects if so.is_splat(o)]:
        entry = {"gaussians": len(splat.data.vertices),
                 "input": api.export_ply(splat, os.path.join(args.out, f"{splat.name}.ply")),
                 "moved_handles": move_to_demo_targets(splat)}
        entry["deform"] = api.deform(splat)
        entry["recipe"] = api.write_recipe(splat, os.path.join(args.out, f"{splat.name}_recipe.json"))
        entry["ply"] = api.export_ply(splat, os.path.join(args.out, f"{splat.name}_edited.ply"))
        summary["objects"][splat.name] = entry
    summary["render_after_s"] = render(os.path.join(args.out, "after.png"))
    summary["renders"] = [os.path.join(args.out, "before.png"), os.path.join(args.out, "after.png")]
    with open(os.path.join(args.out, "summary.json"), "w") as f:
        json.dump(summary, f, indent=2)
    print(json.dumps(summary, indent=2))


main()
