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
import subprocess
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
    p.add_argument("--before", default=None, metavar="COMMIT",
                   help="also time the storage modules of this commit (reads, writes, rest copy) beside the current "
                        "ones in the same session")
    p.add_argument("--out", default=str(ROOT / "bench" / "results" / "blender_deform.json"))
    return p.parse_args()


def storage_modules_of(commit, folder):
    """Writes the adapter's two storage modules as of ``commit`` into ``folder``; returns its path."""
    folder.mkdir(parents=True)
    for name in ("native_splats", "mesh_splats"):
        text = subprocess.run(["git", "-C", str(ROOT), "show", f"{commit}:addon/arap_gs/blender/adapter/{name}.py"],
                              check=True, capture_output=True, text=True).stdout
        (folder / f"{name}.py").write_text(text)
    return str(folder)


def main():
    args = parse()
    lanes = lanes_named(args.lanes, PROG)
    load_start = os.getloadavg()
    with tempfile.TemporaryDirectory(prefix="arapgs_deform_") as work:
        lane_args = ["--count", str(args.count), "--repeats", str(args.repeats)]
        if args.before:
            lane_args += ["--before", storage_modules_of(args.before, pathlib.Path(work) / "before")]
        results = {lane.id: run_in_lane(lane, "blender_deform_profile.py", lane_args, work, PROG) for lane in lanes}
    summary = [{"lane": name, "storage": r["storage"], "click_and_update_s": r["click_median"]["click + update"],
                "engine_deform_s": r["engine_median"]["total"], "cli_process_s": r["cli_process_median_s"],
                "click_over_engine": r["click_over_engine"], "click_over_cli_process": r["click_over_cli_process"],
                "target_click_over_cli": TARGETS.get(r["storage"]), "import_s": r["import_s"],
                "export_s": r["export_s"], "load_average": [r["load_average_start"], r["load_average_end"]],
                "storage_before_over_after": (r.get("storage_before_after") or {}).get("before_over_after")}
               for name, r in results.items()]
    result = {"benchmark": "blender_deform_lanes", "cpu_count": os.cpu_count(), "count": args.count,
              "load_average_start": load_start, "load_average_end": os.getloadavg(),
              "lanes": results, "summary": summary}
    print(json.dumps(summary, indent=2))
    write_json(args.out, result)


main()
