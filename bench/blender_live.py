"""Benchmark: live mode in Blender, one handle moving over a splat.

    blender -b --factory-startup --python bench/blender_live.py -- \
        [--counts 100000 1000000] [--steps 8] [--out bench/results/blender_live.json]
    python bench/blender_live.py -- ...          (the same with the bpy module, e.g. Blender 5.3)

Blender 5.3+ holds the splat as its own splat point cloud, older versions as a mesh with
the Geometry Nodes display (the "storage" in the result).
For each size, a synthetic splat (Gaussians on a bumpy sheet, SH degree 3) gets an
anchor and a drag handle; then the drag handle moves ``steps`` times and each step
is what live mode does while the handle moves: the handler records the move, the
timer step re-solves with the cached Deformer (the factorisation is reused) and
writes positions, and the depsgraph re-evaluates the display. Reported: medians of
the live step and of the display update, the first step (precompute), the full
update on release, and the peer measured in the same run: a one-shot Deform
(precompute + solve + every attribute), as ratio peer / live step.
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
    p = argparse.ArgumentParser(prog="blender_live.py")
    p.add_argument("--counts", type=int, nargs="+", default=[100_000, 1_000_000])
    p.add_argument("--steps", type=int, default=8)
    p.add_argument("--out", default=None)
    return p.parse_args(argv)


def measure(api, live, arap_gs, n, steps):
    bpy.ops.wm.read_homefile(use_empty=True)
    obj = api.new_splat_object(sheet(arap_gs, n), "Sheet")
    api.add_handle(obj, "ANCHOR", location=(-0.8, 0.0, 0.0), radius=0.3)
    drag = api.add_handle(obj, "DRAG", location=(0.8, 0.0, 0.0), radius=0.3)
    obj.arap_gs.live = True
    bpy.context.evaluated_depsgraph_get().update()
    t0 = time.perf_counter()
    live.tick()  # switching Live on: precompute + first full solve (in the release worker)
    live.wait_for_releases()
    live.tick()
    first = time.perf_counter() - t0
    step_s, display_s, stages = [], [], []
    for i in range(steps):
        drag.location.z += 0.02
        bpy.context.view_layer.update()  # runs the depsgraph handler: records the move
        # The timer's next tick, as the clock would give it: due for a live solve (an interval after
        # the last one) and before the settle time after the move.
        entry, (interval, settle) = live._pending[obj.name], live._timings()
        moved = live.last_move(obj.name)
        now = max(moved, entry["solved"] + interval) + 1e-3
        assert now - moved < settle
        t0 = time.perf_counter()
        assert live.tick(now=now) == {obj.name: "live"}
        step_s.append(time.perf_counter() - t0)
        stages.append(dict(live._SOLVERS[obj.name].timings))
        t0 = time.perf_counter()
        bpy.context.evaluated_depsgraph_get().update()
        display_s.append(time.perf_counter() - t0)
    t0 = time.perf_counter()
    assert live.tick(now=now + 10.0) == {obj.name: "releasing"}  # the full solve starts in its worker
    release_start = time.perf_counter() - t0
    live.wait_for_releases()
    t1 = time.perf_counter()
    assert live.tick(now=now + 10.1) == {obj.name: "full"}  # its result written
    release_write = time.perf_counter() - t1
    release = time.perf_counter() - t0
    obj.arap_gs.live = False
    t0 = time.perf_counter()
    api.deform(obj)
    one_shot = time.perf_counter() - t0
    from arap_gs.blender.adapter import splat_object as so

    step_median = statistics.median(step_s)
    display_median = statistics.median(display_s)
    return {"gaussians": n, "nodes": obj.arap_gs.nodes, "steps": steps,
            "storage": "native" if so.is_native(obj) else "mesh",
            "live_step_median_s": step_median, "display_update_median_s": display_median,
            "step_and_update_median_s": statistics.median([a + b for a, b in zip(step_s, display_s)]),
            "stage_medians_s": {k: statistics.median(t[k] for t in stages) for k in ("solve", "apply", "write")},
            "first_step_with_precompute_s": first, "release_full_update_s": release,
            "release_main_thread_s": release_start + release_write,
            "peer_one_shot_deform_s": one_shot,
            "peer_over_live_step": one_shot / step_median,
            "live_steps_s": step_s, "display_updates_s": display_s}


def main():
    args = parse()
    if os.environ.get("ARAPGS_ADDON_PATH"):  # a source tree's addon/ folder (bench/blender_live_lanes.py)
        sys.path.insert(0, os.environ["ARAPGS_ADDON_PATH"])
    if addon_utils.enable("arap_gs", default_set=True) is None:
        sys.exit("blender_live.py: the arap_gs add-on is not installed (or run with PYTHONPATH=addon)")
    import arap_gs
    from arap_gs.blender import api, live

    load = os.getloadavg()[0]
    rows = [measure(api, live, arap_gs, n, args.steps) for n in args.counts]
    result = {"benchmark": "blender_live", "blender": bpy.app.version_string, "cpu_count": os.cpu_count(),
              "load_average_1min": [load, os.getloadavg()[0]],
              "peer": "one-shot Deform of the same edit (precompute + solve + all attributes)", "sizes": rows}
    text = json.dumps(result, indent=2)
    print(text)
    if args.out:
        write_json(args.out, result)


main()
