"""Benchmark: the timeline on Blender 5.3's native splat objects against the mesh path of Debian's
Blender 3.4.1, in the same run (bench/blender_timeline.py in each lane).

    /usr/bin/python3 bench/blender_timeline_lanes.py [--lanes bpy-5.3.1 debian-3.4.1]
        [--counts 100000 1000000] [--frames 24] [--out bench/results/blender_timeline.json]

Each lane runs the add-on of this checkout. Targets (docs/blender.md): playback >= 24 frames/s at
100k and >= 10 frames/s at 1M on 5.3 native splats; playback from the bake within 1.5x of the floor
of Blender's own attribute writes (>= 24 frames/s at 1M where that floor allows it).
"""

import argparse
import json
import os
import pathlib
import sys
import tempfile

ROOT = pathlib.Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT / "bench"))
from json_out import write_json  # noqa: E402
from lane_runs import lanes_named, run_in_lane  # noqa: E402

PROG = "blender_timeline_lanes.py"
PLAYBACK_TARGET_FPS = {100_000: 24.0, 1_000_000: 10.0}


def parse():
    p = argparse.ArgumentParser(prog=PROG)
    p.add_argument("--lanes", nargs="+", default=["bpy-5.3.1", "debian-3.4.1"])
    p.add_argument("--counts", type=int, nargs="+", default=[100_000, 1_000_000])
    p.add_argument("--frames", type=int, default=24)
    p.add_argument("--out", default=str(ROOT / "bench" / "results" / "blender_timeline.json"))
    return p.parse_args()


def main():
    args = parse()
    lanes = lanes_named(args.lanes, PROG)
    lane_args = ["--counts", *map(str, args.counts), "--frames", str(args.frames)]
    with tempfile.TemporaryDirectory(prefix="arapgs_timeline_") as work:
        results = {lane.id: run_in_lane(lane, "blender_timeline.py", lane_args, work, PROG) for lane in lanes}
    comparison = []
    for n in args.counts:
        row = {"gaussians": n, "playback_target_fps": PLAYBACK_TARGET_FPS.get(n)}
        for name, result in results.items():
            size = next(s for s in result["sizes"] if s["gaussians"] == n)
            row[name] = {"storage": size["storage"], "playback_fps": size["playback"]["frames_per_s"],
                         "exact_frame_s": size["exact"]["frame_median_s"],
                         "from_bake_fps": size["from_bake"]["frames_per_s"],
                         "floor_fps": size["peer_floor_frames_per_s"],
                         "from_bake_over_floor": size["from_bake_over_floor"]}
        comparison.append(row)
    result = {"benchmark": PROG, "cpu_count": os.cpu_count(), "lanes": results, "comparison": comparison}
    print(json.dumps(comparison, indent=2))
    write_json(args.out, result)


main()
