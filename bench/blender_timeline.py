"""Benchmark: the timeline in Blender: frames of an animated edit, played (coarse), set (exact) and
played from the bake, against the floor of Blender's own attribute writes.

    blender -b --factory-startup --python bench/blender_timeline.py -- \
        [--counts 100000 1000000] [--frames 24] [--out bench/results/blender_timeline.json]
    python bench/blender_timeline.py -- ...          (the same with the bpy module, e.g. Blender 5.3)

A synthetic splat (Gaussians on a bumpy sheet, SH degree 3) gets an anchor and a drag handle keyframed
over ``frames`` frames. Each measurement is ``scene.frame_set(f)`` over the frames, which is what
playback does per frame: Blender evaluates the frame, the add-on's frame handler shows it, Blender
evaluates the changed splat again. Reported per size (medians): playback (the coarse solve, positions
written; the timeline played as in a window: timeline.played_back), an exact frame (the edit's own
parameters, every deformed field written), the bake (seconds per frame) and playback from it (no solve:
the baked fields written), and the peer in the same run: the floor of writing those same fields with no
solve and no cache read (the splat's attribute writes and Blender's evaluation alone), as ratio
baked playback / floor. The handler's own time (solve + write) is split from Blender's evaluation.
"""

import argparse
import json
import os
import statistics
import sys
import tempfile
import time

import bpy  # first: with the bpy module, importing bpy puts addon_utils on sys.path
import addon_utils
import numpy as np

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
from json_out import write_json  # noqa: E402
from sheet_scene import sheet  # noqa: E402


def parse():
    argv = sys.argv[sys.argv.index("--") + 1:] if "--" in sys.argv else []
    p = argparse.ArgumentParser(prog="blender_timeline.py")
    p.add_argument("--counts", type=int, nargs="+", default=[100_000, 1_000_000])
    p.add_argument("--frames", type=int, default=24)
    p.add_argument("--exact-frames", type=int, default=3)
    p.add_argument("--out", default=None)
    return p.parse_args(argv)


def frame_times(scene, frames, timeline, obj):
    """(wall seconds per frame_set, the handler's own seconds per frame) over ``frames``."""
    from arap_gs.blender.ui_state import FRAME_SHOWN

    wall, handler, sources = [], [], set()
    for f in frames:
        t0 = time.perf_counter()
        scene.frame_set(f)
        wall.append(time.perf_counter() - t0)
        shown_frame, source, seconds = FRAME_SHOWN[obj.name]
        assert shown_frame == f
        handler.append(seconds)
        sources.add(source)
    return wall, handler, sources


def summary(wall, handler):
    w, h = statistics.median(wall), statistics.median(handler)
    return {"frame_median_s": w, "frames_per_s": 1.0 / w, "handler_median_s": h, "blender_median_s": w - h}


def measure(api, timeline, arap_gs, n, frames, exact_frames, work):
    from arap_gs.blender.adapter import splat_object as so

    bpy.ops.wm.read_homefile(use_empty=True)
    scene = bpy.context.scene
    scene.frame_start, scene.frame_end = 1, frames
    obj = api.new_splat_object(sheet(arap_gs, n), "Sheet")
    api.add_handle(obj, "ANCHOR", location=(-0.8, 0.0, 0.0), radius=0.3)
    drag = api.add_handle(obj, "DRAG", location=(0.8, 0.0, 0.0), radius=0.3)
    drag.keyframe_insert("location", frame=1)
    drag.location.z += 0.4
    drag.keyframe_insert("location", frame=frames)
    obj.arap_gs.bake_folder = os.path.join(work, f"bake_{n}")
    t0 = time.perf_counter()
    scene.frame_set(2)  # the first frame: rest copies, the precompute, the first exact solve
    first = time.perf_counter() - t0
    with timeline.played_back:
        scene.frame_set(1)  # the coarse solver's own precompute
        wall, handler, sources = frame_times(scene, range(2, frames + 1), timeline, obj)
    assert sources == {"COARSE"}, sources
    playback = summary(wall, handler)
    wall, handler, sources = frame_times(scene, range(2, 2 + exact_frames), timeline, obj)
    assert sources == {"EXACT"}, sources
    exact = summary(wall, handler)
    t0 = time.perf_counter()
    baked = api.bake(obj)
    bake_s = time.perf_counter() - t0
    with timeline.played_back:
        wall, handler, sources = frame_times(scene, range(1, frames + 1), timeline, obj)
    assert sources == {"BAKED"}, sources
    from_bake = summary(wall, handler)
    # The floor: the same fields written from scenes already in memory, no solve, no cache read.
    cache = timeline.bake_cache(obj)
    state = timeline._STATES[obj.name]
    scenes = [cache.scene(f, state.rest) for f in (1, frames)]
    with timeline.frames_set_by_the_addon:
        floor_wall = []
        for i, f in enumerate(range(1, frames + 1)):
            t0 = time.perf_counter()
            scene.frame_set(f)
            so.write_scene(obj, scenes[i % 2], timeline.FRAME_FIELDS)
            bpy.context.evaluated_depsgraph_get().update()
            floor_wall.append(time.perf_counter() - t0)
    floor = statistics.median(floor_wall)
    api.free_bake(obj)
    return {"gaussians": n, "frames": frames, "storage": "native" if so.is_native(obj) else "mesh",
            "first_frame_with_precompute_s": first, "playback": playback, "exact": exact,
            "bake_s_per_frame": bake_s / frames, "bake_bytes": baked["bytes"], "from_bake": from_bake,
            "peer_floor_frame_median_s": floor, "peer_floor_frames_per_s": 1.0 / floor,
            "from_bake_over_floor": from_bake["frame_median_s"] / floor,
            "exact_over_playback": exact["frame_median_s"] / playback["frame_median_s"]}


def main():
    args = parse()
    if os.environ.get("ARAPGS_ADDON_PATH"):  # a source tree's addon/ folder (bench/blender_timeline_lanes.py)
        sys.path.insert(0, os.environ["ARAPGS_ADDON_PATH"])
    if addon_utils.enable("arap_gs", default_set=True) is None:
        sys.exit("blender_timeline.py: the arap_gs add-on is not installed (or run with PYTHONPATH=addon)")
    import arap_gs
    from arap_gs.blender import api, timeline

    load = os.getloadavg()[0]
    with tempfile.TemporaryDirectory(prefix="arapgs_timeline_") as work:
        rows = [measure(api, timeline, arap_gs, n, args.frames, args.exact_frames, work) for n in args.counts]
    result = {"benchmark": "blender_timeline", "blender": bpy.app.version_string, "cpu_count": os.cpu_count(),
              "load_average_1min": [load, os.getloadavg()[0]],
              "peer": "the floor: the baked fields written from memory, no solve, no cache read", "sizes": rows}
    print(json.dumps(result, indent=2))
    if args.out:
        write_json(args.out, result)


main()
