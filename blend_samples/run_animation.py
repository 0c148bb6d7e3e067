"""Runs the animated sample headless: the Figure's head nods on its armature; renders a few frames,
writes the frames as numbered PLYs with the track beside them, and a summary.

    blender -b blend_samples/figure_nod.blend --python blend_samples/run_animation.py -- --out OUT_DIR

Outputs in OUT_DIR: frame_0001.png ... (the rendered frames), Figure_rest.ply (the rest scene),
Figure_####.ply and Figure.track.json (the exported sequence in the splat's own frame, and the track
that ``python3 -m arap_gs animate Figure_rest.ply --track Figure.track.json -o cli_####.ply`` turns
into the same files), summary.json. Uses the add-on from the user's Blender (or this source tree).
"""

import argparse
import json
import os
import sys
import time

import bpy

HERE = os.path.dirname(os.path.abspath(__file__))
sys.path.insert(0, HERE)
import sample_addon  # noqa: E402

FRAMES = (1, 7, 13, 19)


def main():
    argv = sys.argv[sys.argv.index("--") + 1:] if "--" in sys.argv else []
    parser = argparse.ArgumentParser(prog="run_animation.py")
    parser.add_argument("--out", required=True, help="folder for the renders, frames, track and summary")
    parser.add_argument("--frames", type=int, nargs="+", default=list(FRAMES))
    args = parser.parse_args(argv)
    sample_addon.enable_addon("run_animation.py")
    import arap_gs
    from arap_gs.blender import api
    from arap_gs.blender.adapter import edit
    from arap_gs.blender.ui_state import FRAME_SHOWN

    if not arap_gs.native_available():
        sys.exit(f"run_animation.py: {arap_gs.native_error()}")
    os.makedirs(args.out, exist_ok=True)
    scene = bpy.context.scene
    figure = bpy.data.objects["Figure"]
    summary = {"blend": bpy.data.filepath, "frames": {}, "renders": []}
    arap_gs.save_ply(edit.rest_scene(figure), os.path.join(args.out, "Figure_rest.ply"))
    for frame in args.frames:
        t0 = time.perf_counter()
        scene.frame_set(frame)
        shown = time.perf_counter() - t0
        scene.render.filepath = os.path.join(args.out, f"frame_{frame:04d}.png")
        scene.render.image_settings.file_format = "PNG"
        t0 = time.perf_counter()
        bpy.ops.render.render(write_still=True)
        summary["frames"][frame] = {"shown_s": shown, "source": FRAME_SHOWN["Figure"][1],
                                    "render_s": time.perf_counter() - t0}
        summary["renders"].append(scene.render.filepath)
    t0 = time.perf_counter()
    summary["sequence"] = api.export_sequence(figure, os.path.join(args.out, "Figure_####.ply"), frames=args.frames,
                                              apply_transform=False)
    summary["sequence_s"] = time.perf_counter() - t0
    summary["track"] = os.path.join(args.out, "Figure.track.json")
    with open(os.path.join(args.out, "summary.json"), "w") as f:
        json.dump(summary, f, indent=2)
    print(json.dumps(summary, indent=2))


main()
