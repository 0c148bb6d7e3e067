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
sys.path.insert(0, str(ROOT / "scripts" / "lanes"))
sys.path.insert(0, str(ROOT / "bench"))
import launch  # noqa: E402
import table  # noqa: E402
from json_out import write_json  # noqa: E402


def parse():
    p = argparse.ArgumentParser(prog="blender_memory_lanes.py")
    p.add_argument("--lanes", nargs="+", default=["debian-3.4.1", "bpy-5.3.1"])
    p.add_argument("--count", type=int, default=3_000_000)
    p.add_argument("--out", default=str(ROOT / "bench" / "results" / "blender_memory.json"))
    return p.parse_args()


def run_lane(lane, count, work):
    problem = lane.problem()
    if problem:
        sys.exit(f"blender_memory_lanes.py: lane {lane.id} cannot run: {problem}")
    out = pathlib.Path(work) / f"{lane.id}.json"
    addon = launch.checkout_path(lane, ROOT / "addon")
    proc = launch.run(lane, ROOT / "bench" / "blender_memory.py", ["--count", str(count), "--out", str(out)], work,
                      env={"ARAPGS_ADDON_PATH": str(addon)}, timeout=3600)
    if proc.returncode != 0 or not out.is_file():
        sys.exit(f"blender_memory_lanes.py: lane {lane.id} failed:\n{proc.stdout[-4000:]}")
    return json.loads(out.read_text())


def main():
    args = parse()
    lanes = {lane.id: lane for lane in table.lanes()}
    unknown = [name for name in args.lanes if name not in lanes]
    if unknown:
        sys.exit(f"blender_memory_lanes.py: unknown lanes {unknown}; known: {sorted(lanes)}")
    with tempfile.TemporaryDirectory(prefix="arapgs_memory_") as work:
        results = {name: run_lane(lanes[name], args.count, work) for name in args.lanes}
    summary = [{"lane": name, "storage": r["storage"], "scene_mib": r["scene_mib"], "peak_rss_mib": r["peak_rss_mib"],
                "peak_over_scene": r["peak_over_scene"], "baseline_rss_mib": r["baseline_rss_mib"],
                "peak_above_baseline_over_scene": r["peak_above_baseline_over_scene"]}
               for name, r in results.items()]
    result = {"benchmark": "blender_memory_lanes", "cpu_count": os.cpu_count(), "count": args.count,
              "lanes": results, "summary": summary}
    print(json.dumps(summary, indent=2))
    write_json(args.out, result)


main()
