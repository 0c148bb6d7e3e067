"""Benchmark: F12 (the "Gaussian Splat" engine) against the engine's own render of the same view, in
each Blender lane (bench/blender_render.py in each; the ratio is taken inside one process).

    /usr/bin/python3 bench/blender_render_lanes.py [--lanes debian-3.4.1 bpy-4.2.23 bpy-4.5.18 bpy-5.0.1 bpy-5.3.1]
        [--counts 150000 1000000] [--repeats 3] [--write-by-assignment] [--out bench/results/blender_render.json]

Each lane runs the add-on of this checkout. Target (issue 24): F12 <= 1.5x the engine's render at
150k and 1M, 1920 x 1080. ``--write-by-assignment`` measures the pass write the add-on used before.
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

PROG = "blender_render_lanes.py"
TARGET_F12_OVER_ENGINE = 1.5


def parse():
    p = argparse.ArgumentParser(prog=PROG)
    p.add_argument("--lanes", nargs="+",
                   default=["debian-3.4.1", "bpy-4.2.23", "bpy-4.5.18", "bpy-5.0.1", "bpy-5.3.1"])
    p.add_argument("--counts", type=int, nargs="+", default=[150_000, 1_000_000])
    p.add_argument("--repeats", type=int, default=3)
    p.add_argument("--write-by-assignment", action="store_true")
    p.add_argument("--out", default=str(ROOT / "bench" / "results" / "blender_render.json"))
    return p.parse_args()


def main():
    args = parse()
    lanes = lanes_named(args.lanes, PROG)
    lane_args = ["--counts", *map(str, args.counts), "--repeats", str(args.repeats)]
    if args.write_by_assignment:
        lane_args.append("--write-by-assignment")
    with tempfile.TemporaryDirectory(prefix="arapgs_render_") as work:
        results = {lane.id: run_in_lane(lane, "blender_render.py", lane_args, work, PROG) for lane in lanes}
    comparison = []
    for n in args.counts:
        row = {"gaussians": n, "target_f12_over_engine": TARGET_F12_OVER_ENGINE}
        for name, result in results.items():
            size = next(s for s in result["sizes"] if s["gaussians"] == n)
            row[name] = {"storage": size["storage"], "f12_s": size["f12_median_s"], "engine_s": size["engine_median_s"],
                         "f12_over_engine": size["f12_over_engine"], "steps_s": size["steps_median_s"],
                         "persistent_data_f12_s": size["persistent_data_f12_median_s"],
                         "persistent_data_f12_over_engine": size["persistent_data_f12_over_engine"],
                         "persistent_data_steps_s": size["persistent_data_steps_median_s"],
                         "outside_steps_s": size["outside_steps_median_s"],
                         "gather_floor_foreach_get_s": size["gather_floor_foreach_get_median_s"],
                         "load_average_1min": result["load_average_1min"]}
        comparison.append(row)
    result = {"benchmark": PROG, "cpu_count": os.cpu_count(),
              "pass_write": "rect assignment (before)" if args.write_by_assignment else "foreach_set",
              "lanes": results, "comparison": comparison}
    print(json.dumps(comparison, indent=2))
    write_json(args.out, result)


main()
