"""Benchmark: peak memory of a 3M-Gaussian splat from import to export, in Debian's Blender
3.4.1 (a mesh with the Geometry Nodes display) and Blender 5.3 (its own splat objects), in
the same run (bench/blender_memory.py in each lane).

    /usr/bin/python3 bench/blender_memory_lanes.py [--lanes debian-3.4.1 bpy-5.3.1]
        [--count 3000000] [--out bench/results/blender_memory.json]

Each lane runs the add-on of this checkout (its addon/ folder; the lanes come from
scripts/lanes/lanes.json and must be prepared). The lanes run one after the other, so
each has the machine's memory to itself.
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

PROG = "blender_memory_lanes.py"


def parse():
    p = argparse.ArgumentParser(prog="blender_memory_lanes.py")
    p.add_argument("--lanes", nargs="+", default=["debian-3.4.1", "bpy-5.3.1"])
    p.add_argument("--count", type=int, default=3_000_000)
    p.add_argument("--out", default=str(ROOT / "bench" / "results" / "blender_memory.json"))
    return p.parse_args()


def main():
    args = parse()
    lanes = lanes_named(args.lanes, PROG)
    with tempfile.TemporaryDirectory(prefix="arapgs_memory_") as work:
        results = {lane.id: run_in_lane(lane, "blender_memory.py", ["--count", str(args.count)], work, PROG)
                   for lane in lanes}
    summary = [{"lane": name, "storage": r["storage"], "scene_mib": r["scene_mib"], "peak_rss_mib": r["peak_rss_mib"],
                "peak_over_scene": r["peak_over_scene"], "baseline_rss_mib": r["baseline_rss_mib"],
                "peak_above_baseline_over_scene": r["peak_above_baseline_over_scene"]}
               for name, r in results.items()]
    result = {"benchmark": "blender_memory_lanes", "cpu_count": os.cpu_count(), "count": args.count,
              "lanes": results, "summary": summary}
    print(json.dumps(summary, indent=2))
    write_json(args.out, result)


main()
