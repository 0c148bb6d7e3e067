"""Benchmark: peak memory of a large splat in Blender, from file to file.

    blender -b --factory-startup --python bench/blender_memory.py -- \
        [--count 3000000] [--out bench/results/blender_memory.json]
    python bench/blender_memory.py -- ...      (the same with the bpy module, e.g. Blender 5.3)

A synthetic scene (Gaussians on a bumpy sheet, SH degree 3: 59 floats per Gaussian, the
layout trained 3DGS files have) is written as a PLY; then, in one Blender session, what an
artist does: File > Import (arap_gs.import_splats), an anchor and a drag handle, the drag
moved, Deform, File > Export to a PLY. The exported file is read back and must hold every
Gaussian, the anchored ones where they were.

Per step: the process's peak resident memory during that step (the kernel's high-water
mark, reset before each step through /proc/self/clear_refs) and its resident memory after
it, in MiB, with the seconds taken. The scene's own size (its float arrays) and the file's
are reported beside them, with each peak as a multiple of the scene size.
"""

import argparse
import json
import os
import sys
import tempfile
import time

import bpy  # first: with the bpy module, importing bpy puts addon_utils on sys.path
import addon_utils
import numpy as np
from mathutils import Vector

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
from json_out import write_json  # noqa: E402
from sheet_scene import sheet  # noqa: E402

MIB = 1 << 20


def parse():
    argv = sys.argv[sys.argv.index("--") + 1:] if "--" in sys.argv else []
    p = argparse.ArgumentParser(prog="blender_memory.py")
    p.add_argument("--count", type=int, default=3_000_000)
    p.add_argument("--out", default=None)
    return p.parse_args(argv)


def status_mib(field):
    with open("/proc/self/status") as f:
        for line in f:
            if line.startswith(field + ":"):
                return int(line.split()[1]) / 1024
    raise RuntimeError(f"/proc/self/status has no {field}")


def reset_peak():
    """Sets the kernel's peak resident memory of this process (VmHWM) to its current size."""
    with open("/proc/self/clear_refs", "w") as f:
        f.write("5")


def step(rows, name, function):
    reset_peak()
    t0 = time.perf_counter()
    result = function()
    rows.append({"step": name, "seconds": round(time.perf_counter() - t0, 3),
                 "peak_rss_mib": round(status_mib("VmHWM"), 1), "rss_after_mib": round(status_mib("VmRSS"), 1)})
    print(f"blender_memory.py: {name:8s} {rows[-1]}", flush=True)
    return result


def main():
    args = parse()
    if os.environ.get("ARAPGS_ADDON_PATH"):  # a source tree's addon/ folder (bench/blender_memory_lanes.py)
        sys.path.insert(0, os.environ["ARAPGS_ADDON_PATH"])
    if addon_utils.enable("arap_gs", default_set=True) is None:
        sys.exit("blender_memory.py: the arap_gs add-on is not installed (or run with PYTHONPATH=addon)")
    import arap_gs
    from arap_gs.blender import api

    bpy.ops.wm.read_homefile(use_empty=True)
    n = args.count
    with tempfile.TemporaryDirectory(prefix="arapgs_memory_") as work:
        source, target = os.path.join(work, "sheet.ply"), os.path.join(work, "edited.ply")
        scene = sheet(arap_gs, n)
        arap_gs.save_splats(scene, source)
        scene_bytes = sum(np.asarray(getattr(scene, f)).nbytes
                          for f in ("means", "f_dc", "f_rest", "opacity", "log_scales", "rotations"))
        means = np.asarray(scene.means).copy()
        del scene
        rows = []
        baseline = status_mib("VmRSS")
        obj = step(rows, "import", lambda: api.import_splats(source))

        def place_handles():
            world = lambda p: tuple(obj.matrix_world @ Vector(p))  # noqa: E731
            api.add_handle(obj, "ANCHOR", location=world((-0.8, 0.0, 0.0)), radius=0.3)
            drag = api.add_handle(obj, "DRAG", location=world((0.8, 0.0, 0.0)), radius=0.3)
            drag.location.z += 0.3
            bpy.context.view_layer.update()

        step(rows, "handles", place_handles)
        summary = step(rows, "deform", lambda: api.deform(obj))
        step(rows, "export", lambda: api.export_splats(obj, target))
        edited = arap_gs.load_splats(target)
        assert len(edited) == n, (len(edited), n)
        anchored = np.linalg.norm(means[:, :2] - np.array([-0.8, 0.0]), axis=1) < 0.1
        moved = np.abs(np.asarray(edited.means) - means).max(axis=1)
        assert anchored.any() and moved[anchored].max() < 1e-3, moved[anchored].max()
        assert moved.max() > 0.1, moved.max()
        file_bytes = os.path.getsize(source)
    peak = max(r["peak_rss_mib"] for r in rows)
    result = {"benchmark": "blender_memory", "blender": bpy.app.version_string, "count": n, "sh_degree": 3,
              "storage": obj.type.lower(),
              "scene_mib": round(scene_bytes / MIB, 1), "ply_mib": round(file_bytes / MIB, 1),
              "baseline_rss_mib": round(baseline, 1), "steps": rows, "peak_rss_mib": peak,
              "peak_over_scene": round(peak / (scene_bytes / MIB), 2),
              "peak_above_baseline_over_scene": round((peak - baseline) / (scene_bytes / MIB), 2),
              "machine_memory_mib": round(os.sysconf("SC_PAGE_SIZE") * os.sysconf("SC_PHYS_PAGES") / MIB),
              "deform_seconds": summary.get("seconds"), "moved_gaussians": summary.get("moved_gaussians")}
    print(json.dumps(result, indent=2))
    if args.out:
        write_json(args.out, result)


main()
