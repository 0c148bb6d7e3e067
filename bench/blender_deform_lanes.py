"""Benchmark: the Deform click at 3M broken down per step, beside the engine's own deform and
the CLI of the same file and recipe, in Blender 5.3 (its own splat objects) and Debian's 3.4.1
(the mesh path), in the same run (bench/blender_deform_profile.py in each lane).

    /usr/bin/python3 bench/blender_deform_lanes.py [--lanes bpy-5.3.1 debian-3.4.1]
        [--count 3000000] [--repeats 3] [--out bench/results/blender_deform.json]

Each lane runs the add-on of this checkout (its addon/ folder; the lanes come from
scripts/lanes/lanes.json and must be prepared), one after the other.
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

PROG = "blender_deform_lanes.py"
# The click (with Blender's update) over the CLI's deform, per storage (issue 24).
TARGETS = {"pointcloud": 1.5, "mesh": 2.0}


def parse():
    p = argparse.ArgumentParser(prog=PROG)
    p.add_argument("--lanes", nargs="+", default=["bpy-5.3.1", "debian-3.4.1"])
    p.add_argument("--count", type=int, default=3_000_000)
    p.add_argument("--repeats", type=int, default=3)
    p.add_argument("--out", default=str(ROOT / "bench" / "results" / "blender_deform.json"))
    return p.parse_args()


def main():
    args = parse()
    lanes = lanes_named(args.lanes, PROG)
    load_start = os.getloadavg()
    with tempfile.TemporaryDirectory(prefix="arapgs_deform_") as work:
        results = {lane.id: run_in_lane(lane, "blender_deform_profile.py",
                                        ["--count", str(args.count), "--repeats", str(args.repeats)], work, PROG)
                   for lane in lanes}
    summary = [{"lane": name, "storage": r["storage"], "click_and_update_s": r["click_median"]["click + update"],
                "engine_deform_s": r["engine_median"]["total"], "cli_process_s": r["cli_process_median_s"],
                "click_over_engine": r["click_over_engine"], "click_over_cli_process": r["click_over_cli_process"],
                "target_click_over_cli": TARGETS.get(r["storage"]), "import_s": r["import_s"],
                "export_s": r["export_s"], "load_average": [r["load_average_start"], r["load_average_end"]]}
               for name, r in results.items()]
    result = {"benchmark": "blender_deform_lanes", "cpu_count": os.cpu_count(), "count": args.count,
              "load_average_start": load_start, "load_average_end": os.getloadavg(),
              "lanes": results, "summary": summary}
    print(json.dumps(summary, indent=2))
    write_json(args.out, result)


main()
