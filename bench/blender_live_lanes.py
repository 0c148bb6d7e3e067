"""Benchmark: live mode on Blender 5.3's native splat objects against the mesh path of
Debian's Blender 3.4.1, in the same run (bench/blender_live.py in each lane).

    /usr/bin/python3 bench/blender_live_lanes.py [--lanes bpy-5.3.1 debian-3.4.1]
        [--counts 100000 1000000] [--steps 8] [--out bench/results/blender_live.json]

Each lane runs the add-on of this checkout (its addon/ folder; the lanes come from
scripts/lanes/lanes.json and must be prepared). The JSON holds every lane's result and,
per size, the native step + update over the mesh one.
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

PROG = "blender_live_lanes.py"

TARGETS_S = {100_000: 0.030, 1_000_000: 0.100}  # per live step, solve + writes + Blender's update


def parse():
    p = argparse.ArgumentParser(prog="blender_live_lanes.py")
    p.add_argument("--lanes", nargs="+", default=["bpy-5.3.1", "debian-3.4.1"])
    p.add_argument("--counts", type=int, nargs="+", default=[100_000, 1_000_000])
    p.add_argument("--steps", type=int, default=8)
    p.add_argument("--out", default=str(ROOT / "bench" / "results" / "blender_live.json"))
    return p.parse_args()


def main():
    args = parse()
    lanes = lanes_named(args.lanes, PROG)
    lane_args = ["--counts", *map(str, args.counts), "--steps", str(args.steps)]
    with tempfile.TemporaryDirectory(prefix="arapgs_live_") as work:
        results = {lane.id: run_in_lane(lane, "blender_live.py", lane_args, work, PROG) for lane in lanes}
    comparison = []
    for n in args.counts:
        row = {"gaussians": n, "target_step_s": TARGETS_S.get(n)}
        for name, result in results.items():
            size = next(s for s in result["sizes"] if s["gaussians"] == n)
            row[f"{name}_storage"] = size["storage"]
            row[f"{name}_step_and_update_s"] = size["step_and_update_median_s"]
        if len(args.lanes) == 2:
            a, b = args.lanes
            row[f"{b}_over_{a}"] = row[f"{b}_step_and_update_s"] / row[f"{a}_step_and_update_s"]
        comparison.append(row)
    result = {"benchmark": "blender_live_lanes", "cpu_count": os.cpu_count(), "lanes": results,
              "comparison": comparison}
    print(json.dumps(comparison, indent=2))
    write_json(args.out, result)


main()
