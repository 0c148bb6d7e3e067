"""Benchmark: where the Deform click's time goes at 3M, beside the engine's own deform of the
same file and recipe in the same process, and Blender's API floor.

    blender -b --factory-startup --python bench/blender_deform_profile.py -- \
        [--count 3000000] [--repeats 3] [--out bench/results/blender_deform_profile.json]
    python bench/blender_deform_profile.py -- ...    (the same with the bpy module, e.g. Blender 5.3)

One session: a synthetic scene (Gaussians on a bumpy sheet, SH degree 3) is written as a
PLY and imported (File > Import); an anchor and a drag handle; the recipe is written (Write
Recipe). Then, ``repeats`` times each, in this order:

  click    the Deform operator (bpy.ops.arap_gs.deform, undo step included), the drag handle
           moved a little before each (so every click solves a new edit); the first click also
           copies the rest state aside, so it is reported on its own
  engine   ``arap_gs.deform`` of the file's scene (loaded once, as the CLI does) with the
           written recipe: what the click costs without Blender
  cli      ``python3 -m arap_gs deform FILE RECIPE OUT`` as its own process (loading and
           writing the file included), the whole process timed

The click is broken down per step by timing the add-on's own functions in place (exclusive
times: a step nested in another counts once): read attributes (foreach_get), convert (Blender's
arrays <-> Scene), the rest copy, the engine (precompute, solve, apply, from its report),
write back (foreach_set), display attributes (mesh path), Blender's update (the mesh's
update() and the depsgraph evaluation after the click) and the rest (undo push, operator).

The floor: ``foreach_set`` / ``foreach_get`` of the scene's float arrays into (from) point
attributes of the same size, alone (Blender's API cost for the data Deform must move), and
a numpy copy of the same bytes (the memory's).
"""

import argparse
import collections
import functools
import json
import os
import statistics
import subprocess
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

PROG = "blender_deform_profile.py"


def parse():
    argv = sys.argv[sys.argv.index("--") + 1:] if "--" in sys.argv else []
    p = argparse.ArgumentParser(prog=PROG)
    p.add_argument("--count", type=int, default=3_000_000)
    p.add_argument("--repeats", type=int, default=3)
    p.add_argument("--python", default="/usr/bin/python3", help="the interpreter that runs the CLI")
    p.add_argument("--before", default=None,
                   help="a folder holding an earlier native_splats.py and mesh_splats.py: their reads and writes "
                        "are timed beside the current ones on the same object")
    p.add_argument("--out", default=None)
    return p.parse_args(argv)


class StepTimer:
    """Exclusive wall time per named step: a step's time excludes the timed steps it calls."""

    def __init__(self):
        self.totals = collections.defaultdict(float)
        self.stack = []

    def wrap(self, owner, attribute, step):
        original = getattr(owner, attribute)

        @functools.wraps(original)
        def timed(*args, **kwargs):
            self.stack.append(0.0)
            t0 = time.perf_counter()
            try:
                return original(*args, **kwargs)
            finally:
                elapsed = time.perf_counter() - t0
                nested = self.stack.pop()
                self.totals[step] += elapsed - nested
                if self.stack:
                    self.stack[-1] += elapsed

        setattr(owner, attribute, timed)

    def take(self):
        out = dict(self.totals)
        self.totals.clear()
        return out


def instrument(timer):
    """Times the add-on's steps of a Deform click in place (both storages)."""
    from arap_gs import deformation, splat_attributes
    from arap_gs.bridge import columns, display
    from arap_gs.blender import compat
    from arap_gs.blender.adapter import attributes, edit, mesh_splats, native_splats, splat_object

    timer.wrap(attributes, "read_attribute", "read attributes")  # mesh_splats reads through the module
    timer.wrap(native_splats, "read_attribute", "read attributes")
    timer.wrap(compat, "get_vertex_positions", "read attributes")
    timer.wrap(native_splats, "write_attribute", "write back")
    timer.wrap(mesh_splats, "write_attribute", "write back")
    timer.wrap(compat, "set_vertex_positions", "write back")
    from arap_gs.native import core

    timer.wrap(splat_attributes, "scene_from_splat_attributes", "convert")
    timer.wrap(splat_attributes, "fill_scene_from_splat_attributes", "convert")
    timer.wrap(splat_attributes, "to_splat_attributes", "convert")
    timer.wrap(core(), "rows_to_scene_columns", "convert")
    timer.wrap(core(), "scene_columns_to_rows", "convert")
    timer.wrap(columns, "scene_from_columns", "convert")
    timer.wrap(columns, "scene_columns", "convert")
    timer.wrap(display, "display_attributes", "display attributes")
    timer.wrap(mesh_splats, "write_display_attributes", "display attributes")
    timer.wrap(splat_object, "ensure_rest_copies", "rest copy")
    timer.wrap(deformation.Deformer, "__init__", "engine: precompute")
    timer.wrap(deformation.Deformer, "solve", "engine: solve")
    timer.wrap(deformation.Deformer, "apply", "engine: apply")
    timer.wrap(edit, "deform", "add-on other")


def median_of(rows, key):
    values = [r.get(key, 0.0) for r in rows]
    return round(statistics.median(values), 4)


def click(obj, drag, timer, dz):
    """One Deform click from the panel (the operator with its undo step), then Blender's update."""
    drag.location.z += dz
    bpy.context.view_layer.update()
    timer.take()
    t0 = time.perf_counter()
    assert bpy.ops.arap_gs.deform() == {"FINISHED"}
    t1 = time.perf_counter()
    bpy.context.evaluated_depsgraph_get().update()  # what the next redraw or render waits for
    t2 = time.perf_counter()
    steps = timer.take()
    steps["depsgraph update"] = t2 - t1
    steps["click"] = t1 - t0
    steps["click + update"] = t2 - t0
    return {k: round(v, 4) for k, v in steps.items()}


def api_floor(n, scene_floats_per_gaussian):
    """foreach_set / foreach_get of (N, 4) float32 and of the scene's floats, into a fresh point cloud
    or mesh's attributes; a numpy copy of the same bytes."""
    mesh = bpy.data.meshes.new("floor")
    mesh.vertices.add(n)
    float4 = np.random.default_rng(1).random((n, 4), dtype=np.float32)
    # FLOAT4 from 4.x on; 3.4 has four floats per point as FLOAT_COLOR only
    float4_type = "FLOAT4" if bpy.app.version >= (4, 0, 0) else "FLOAT_COLOR"
    attr = mesh.attributes.new("floor4", float4_type, "POINT")
    key = "vector" if float4_type == "FLOAT4" else "color"
    out = np.empty_like(float4)
    timings = collections.defaultdict(list)
    for _ in range(3):
        t0 = time.perf_counter()
        attr.data.foreach_set(key, float4.reshape(-1))
        timings["foreach_set_float4_s"].append(time.perf_counter() - t0)
        t0 = time.perf_counter()
        attr.data.foreach_get(key, out.reshape(-1))
        timings["foreach_get_float4_s"].append(time.perf_counter() - t0)
        t0 = time.perf_counter()
        np.copyto(out, float4)
        timings["numpy_copy_float4_s"].append(time.perf_counter() - t0)
    assert np.array_equal(out, float4)
    floats = float4.size
    bpy.data.meshes.remove(mesh)
    result = {k: round(statistics.median(v), 4) for k, v in timings.items()}
    # The scene's floats per Gaussian in float4 units: what one whole read or write of the scene costs.
    scale = scene_floats_per_gaussian / 4
    result["scene_foreach_set_estimate_s"] = round(result["foreach_set_float4_s"] * scale, 3)
    result["scene_foreach_get_estimate_s"] = round(result["foreach_get_float4_s"] * scale, 3)
    result["float4_mib"] = round(floats * 4 / (1 << 20), 1)
    return result


def status_mib(field):
    with open("/proc/self/status") as f:
        for line in f:
            if line.startswith(field + ":"):
                return int(line.split()[1]) / 1024
    raise RuntimeError(f"/proc/self/status has no {field}")


def transient(function):
    """(seconds, result, MiB the process's peak rose above its size before the call)."""
    with open("/proc/self/clear_refs", "w") as f:
        f.write("5")  # the peak (VmHWM) := the current size
    before = status_mib("VmRSS")
    t0 = time.perf_counter()
    result = function()
    return time.perf_counter() - t0, result, status_mib("VmHWM") - before


def load_storage(folder, name):
    """An earlier version of an adapter storage module (adapter.<name>), loaded beside the current one."""
    import importlib.util

    spec = importlib.util.spec_from_file_location(f"arap_gs.blender.adapter._before_{name}",
                                                  os.path.join(folder, f"{name}.py"))
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    return module


def same_scene(a, b):
    return all(np.array_equal(np.asarray(getattr(a, f)), np.asarray(getattr(b, f)))
               for f in ("means", "f_dc", "f_rest", "opacity", "log_scales", "rotations"))


def before_after(obj, folder, repeats):
    """What Deform reads and writes (the rest scene; every deformed field) and the rest copy, through the
    earlier and the current storage module on the same object, alternately: seconds and transient MiB."""
    from arap_gs.blender.adapter import splat_object as so

    store = so.storage(obj)
    versions = {"before": load_storage(folder, store.__name__.rsplit(".", 1)[1]), "after": store}
    record, data, rest = so.record(obj), obj.data, so.rest_of(obj)
    rows = {name: collections.defaultdict(list) for name in versions}
    scenes = {}
    for _ in range(repeats):
        for name, module in versions.items():
            seconds, (scene, _), mib = transient(lambda: module.read_scene(data, record, rest))
            rows[name]["read_s"].append(seconds)
            rows[name]["read_transient_mib"].append(mib)
            seconds, _, mib = transient(lambda: module.write_scene(data, scene, record, so.REST))
            rows[name]["write_s"].append(seconds)
            rows[name]["write_transient_mib"].append(mib)
            seconds, copy, mib = transient(lambda: module.new_rest(data, record, so.REST, "ab_rest"))
            store.remove_data(copy)
            rows[name]["rest_copy_s"].append(seconds)
            rows[name]["rest_copy_transient_mib"].append(mib)
            scenes[name] = scene
            del scene
    assert same_scene(scenes["before"], scenes["after"]), "the two versions read different scenes"
    out = {name: {k: round(statistics.median(v), 3) for k, v in r.items()} for name, r in rows.items()}
    out["before_over_after"] = {k: round(out["before"][k] / out["after"][k], 2) for k in out["after"]
                                if k.endswith("_s") and out["after"][k] > 0}
    return out


def main():
    args = parse()
    if os.environ.get("ARAPGS_ADDON_PATH"):  # a source tree's addon/ folder (bench/blender_deform_lanes.py)
        sys.path.insert(0, os.environ["ARAPGS_ADDON_PATH"])
    if addon_utils.enable("arap_gs", default_set=True) is None:
        sys.exit(f"{PROG}: the arap_gs add-on is not installed (or run with PYTHONPATH=addon)")
    import arap_gs
    from arap_gs.blender import api

    bpy.ops.wm.read_homefile(use_empty=True)
    load_start = os.getloadavg()
    timer = StepTimer()
    instrument(timer)
    with tempfile.TemporaryDirectory(prefix="arapgs_deform_profile_") as work:
        source, recipe_path = os.path.join(work, "sheet.ply"), os.path.join(work, "recipe.json")
        scene = sheet(arap_gs, args.count)
        arap_gs.save_splats(scene, source)
        floats_per_gaussian = sum(np.asarray(getattr(scene, f)).shape[1] if np.asarray(getattr(scene, f)).ndim > 1
                                  else 1 for f in ("means", "f_dc", "f_rest", "opacity", "log_scales", "rotations"))
        del scene
        t0 = time.perf_counter()
        obj = api.import_splats(source)
        import_s = time.perf_counter() - t0
        world = lambda p: tuple(obj.matrix_world @ Vector(p))  # noqa: E731
        api.add_handle(obj, "ANCHOR", location=world((-0.8, 0.0, 0.0)), radius=0.3)
        drag = api.add_handle(obj, "DRAG", location=world((0.8, 0.0, 0.0)), radius=0.3)
        bpy.context.view_layer.objects.active = obj
        t0 = time.perf_counter()
        bpy.context.evaluated_depsgraph_get().update()  # the first display evaluation
        first_update_s = time.perf_counter() - t0

        first = click(obj, drag, timer, 0.3)
        clicks = [click(obj, drag, timer, 0.01) for _ in range(args.repeats)]
        api.write_recipe(obj, recipe_path)
        with open(recipe_path) as f:
            recipe = json.load(f)

        file_scene = arap_gs.load_splats(source)
        engine_rows = []
        for _ in range(args.repeats):
            t0 = time.perf_counter()
            _, report = arap_gs.deform(file_scene, recipe)
            engine_rows.append({"total": time.perf_counter() - t0, **report["timings_s"]})
        del file_scene

        cli_s = []
        env = dict(os.environ, PYTHONPATH=os.environ.get("ARAPGS_ADDON_PATH", ""))
        for _ in range(args.repeats):
            t0 = time.perf_counter()
            proc = subprocess.run([args.python, "-m", "arap_gs", "deform", source, "--recipe", recipe_path,
                                   "-o", os.path.join(work, "cli.ply"), "-q"], env=env, capture_output=True, text=True)
            if proc.returncode != 0:
                sys.exit(f"{PROG}: the CLI failed ({proc.returncode}): {proc.stderr[-2000:]}")
            cli_s.append(time.perf_counter() - t0)

        t0 = time.perf_counter()
        api.export_splats(obj, os.path.join(work, "export.ply"))
        export_s = time.perf_counter() - t0
        floor = api_floor(args.count, floats_per_gaussian)
        compared = before_after(obj, args.before, args.repeats) if args.before else None
    keys = sorted({k for row in clicks for k in row})
    click_median = {k: median_of(clicks, k) for k in keys}
    engine_median = {k: median_of(engine_rows, k) for k in sorted(engine_rows[0])}
    result = {"benchmark": "blender_deform_profile", "blender": bpy.app.version_string, "count": args.count,
              "storage": obj.type.lower(), "sh_degree": 3, "repeats": args.repeats,
              "load_average_start": load_start, "load_average_end": os.getloadavg(),
              "import_s": round(import_s, 3), "export_s": round(export_s, 3),
              "first_display_update_s": round(first_update_s, 3),
              "first_click": first, "clicks": clicks, "click_median": click_median,
              "engine": engine_rows, "engine_median": engine_median,
              "cli_process_s": [round(s, 3) for s in cli_s], "cli_process_median_s": round(statistics.median(cli_s), 3),
              "click_over_engine": round(click_median["click + update"] / engine_median["total"], 2),
              "click_over_cli_process": round(click_median["click + update"] / statistics.median(cli_s), 2),
              "api_floor": floor, "storage_before_after": compared}
    print(json.dumps(result, indent=2))
    if args.out:
        write_json(args.out, result)


main()
