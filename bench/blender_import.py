"""Benchmark: importing a Gaussian splat PLY into Blender.

    blender -b --factory-startup --python bench/blender_import.py -- \
        [--count 1000000] [--runs 3] [--peer-runs 1] [--out bench/results/blender_import.json]

Writes a synthetic scene (SH degree 3 with normals: 62 float properties per
Gaussian, the layout trained 3DGS files have) and times, in the same Blender:

  ours   File > Import > Gaussian Splat (arap_gs.import_ply): native reader, mesh,
         one point attribute per property, display attributes, display modifier;
         then the first depsgraph evaluation of the display (points and quality modes).
  peer   Blender's own PLY importer (import_mesh.ply) on the same file: it keeps
         positions (and normals/colours) only, so it does less work than ours.

Reports medians (seconds; wall clock and this process's CPU time, which other work on
shared cores disturbs less) and the ratios peer / ours as JSON.
"""

import argparse
import json
import os
import statistics
import sys
import tempfile
import time

import addon_utils
import bpy
import numpy as np

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
from json_out import write_json  # noqa: E402


def parse():
    argv = sys.argv[sys.argv.index("--") + 1:] if "--" in sys.argv else []
    p = argparse.ArgumentParser(prog="blender_import.py")
    p.add_argument("--count", type=int, default=1_000_000)
    p.add_argument("--runs", type=int, default=3)
    p.add_argument("--peer-runs", type=int, default=1)
    p.add_argument("--out", default=None)
    return p.parse_args(argv)


def synthetic_scene(arap_gs, n, seed=0):
    rng = np.random.default_rng(seed)
    return arap_gs.scene_from_arrays(
        means=rng.normal(size=(n, 3)).astype(np.float32),
        f_dc=rng.normal(size=(n, 3)).astype(np.float32),
        opacity=rng.normal(size=n).astype(np.float32),
        log_scales=rng.uniform(-5, -2, size=(n, 3)).astype(np.float32),
        rotations=rng.normal(size=(n, 4)).astype(np.float32),
        f_rest=(0.1 * rng.normal(size=(n, 45))).astype(np.float32),
        normals=np.zeros((n, 3), dtype=np.float32))


def clear():
    for obj in list(bpy.data.objects):
        bpy.data.objects.remove(obj)
    for mesh in list(bpy.data.meshes):
        bpy.data.meshes.remove(mesh)


def time_ours(path):
    clear()
    c0 = time.process_time()
    t0 = time.perf_counter()
    assert bpy.ops.arap_gs.import_ply(filepath=path, quality=False) == {"FINISHED"}
    t1 = time.perf_counter()
    cpu = time.process_time() - c0
    bpy.context.evaluated_depsgraph_get().update()
    t2 = time.perf_counter()
    obj = bpy.context.active_object
    obj.arap_gs.display_quality = True
    t3 = time.perf_counter()
    bpy.context.evaluated_depsgraph_get().update()
    t4 = time.perf_counter()
    return {"import_s": t1 - t0, "import_cpu_s": cpu, "import_and_points_display_s": t2 - t0,
            "quality_display_s": t4 - t3}


def time_peer(path):
    clear()
    c0 = time.process_time()
    t0 = time.perf_counter()
    assert bpy.ops.import_mesh.ply(filepath=path) == {"FINISHED"}
    return time.perf_counter() - t0, time.process_time() - c0


def main():
    args = parse()
    if addon_utils.enable("arap_gs", default_set=True) is None:
        sys.exit("blender_import.py: the arap_gs add-on is not installed (or run with PYTHONPATH=addon)")
    import arap_gs

    load_before = os.getloadavg()[0]
    folder = tempfile.mkdtemp(prefix="arapgs_bench_")
    path = os.path.join(folder, f"synthetic_{args.count}.ply")
    arap_gs.save_ply(synthetic_scene(arap_gs, args.count), path)
    ours = [time_ours(path) for _ in range(args.runs)]
    peer_times = [time_peer(path) for _ in range(args.peer_runs)]
    peer = [wall for wall, _ in peer_times]
    peer_cpu = [cpu for _, cpu in peer_times]
    median = {k: statistics.median(r[k] for r in ours) for k in ours[0]}
    result = {
        "benchmark": "blender_import",
        "blender": bpy.app.version_string,
        "gaussians": args.count,
        "properties": 62,
        "file_bytes": os.path.getsize(path),
        "runs": args.runs,
        "ours_median_s": median,
        "ours_runs": ours,
        "peer": "Blender built-in PLY importer (import_mesh.ply), positions/normals only",
        "peer_median_s": statistics.median(peer),
        "peer_runs": peer,
        "peer_cpu_median_s": statistics.median(peer_cpu),
        "peer_over_ours": statistics.median(peer) / median["import_s"],
        "peer_over_ours_cpu": statistics.median(peer_cpu) / median["import_cpu_s"],
        "target_import_s": 5.0,
        "cpu_count": os.cpu_count(),
        "load_average_1min": [load_before, os.getloadavg()[0]],  # other work on the machine skews timings
    }
    os.remove(path)
    os.rmdir(folder)
    text = json.dumps(result, indent=2)
    print(text)
    if args.out:
        write_json(args.out, result)


main()
