"""The add-on zip alone in a machine without build tools, libtorch or OpenImageIO.

    python portable_session.py -- ZIP OUT      (the bpy module's Python; see tests/test_blender_lanes.py)

Installs the zip as an extension, then records into OUT/results.json, step by
step (a failing step records its error and the rest still run):

- ``engine``: the engine alone: a PLY of the shared data read, deformed with a
  recipe and written (arap_gs.load_ply / deform / save_ply), the module files
  loaded and the OpenMP runtime the process mapped;
- ``addon``: what an artist does: import the PLY, an anchor and a drag handle,
  move the drag, Deform, write the recipe, export;
- ``missing``: what image I/O and refinement say without their libraries (predicted by
  arap_gs.capabilities, then from the failed loads).

Plain Python, no pytest: the clean machine has none. The outer test compares the
exported files with the engine of the machine that runs it.
"""

import json
import os
import sys
import traceback

HERE = os.path.dirname(os.path.abspath(__file__))
SOURCE = "playbot/playbot_lod5.ply"


def mapped(fragment):
    with open("/proc/self/maps") as f:
        return sorted({line.split()[-1] for line in f if fragment in line.split()[-1]})


def engine_step(pkg, data, out):
    scene = pkg.load_ply(os.path.join(data, SOURCE))
    p = scene.means
    recipe = {"nodes": 300, "seed": 3, "handles": [
        {"kind": "anchor", "center": p[p[:, 1].argmax()].tolist(), "radius": 0.3},
        {"kind": "drag", "center": p[p[:, 1].argmin()].tolist(), "radius": 0.3, "translate": [0.0, 0.0, 0.2]}]}
    with open(os.path.join(out, "engine_recipe.json"), "w") as f:
        json.dump(recipe, f)
    edited, report = pkg.deform(scene, recipe)
    pkg.save_ply(edited, os.path.join(out, "engine_edited.ply"))
    import arap_gs.native

    return {"gaussians": int(len(p)), "nodes": report["nodes"], "core": arap_gs.native.core().__file__,
            "openmp": mapped("libgomp"), "glibc": os.confstr("CS_GNU_LIBC_VERSION")}


def addon_step(pkg, data, out):
    import bpy
    from mathutils import Vector

    from arap_gs.blender import api

    source = os.path.join(data, SOURCE)
    obj = api.import_ply(source, axis="Y_DOWN")
    obj.arap_gs.nodes = 300
    p = pkg.load_ply(source).means
    to_world = lambda q: tuple(obj.matrix_world @ Vector([float(v) for v in q]))  # noqa: E731
    api.add_handle(obj, "ANCHOR", location=to_world(p[p[:, 1].argmax()]), radius=0.4)
    drag = api.add_handle(obj, "DRAG", at="NEAREST", location=to_world(p[p[:, 1].argmin()]), radius=0.4)
    drag.location.z += 0.2
    bpy.context.view_layer.update()
    summary = api.deform(obj)
    api.write_recipe(obj, os.path.join(out, "addon_recipe.json"))
    api.export_ply(obj, os.path.join(out, "addon_edited.ply"))
    return {"moved_gaussians": summary["moved_gaussians"]}


def missing_step(pkg, data, out):
    import importlib

    import arap_gs.images
    import arap_gs.native

    # What the panel shows, read from the modules' headers before anything tries to load them.
    predicted = importlib.import_module(pkg.__name__ + ".capabilities").problems()
    result = {"capabilities": predicted, "image_io_error": arap_gs.images.image_io_error()}
    try:
        arap_gs.native.refine_core()
        result["refine_error"] = None
    except ImportError as exc:
        result["refine_error"] = str(exc)
    return result


def main():
    zip_path, out = sys.argv[sys.argv.index("--") + 1:][:2]
    os.makedirs(out, exist_ok=True)
    results = {}
    try:
        sys.path.insert(0, HERE)
        import addon_install

        module = addon_install.install_extension(zip_path)
        results["installed"] = module.__file__
        import arap_gs

        data = os.environ["ARAPGS_TEST_DATA"]
        for name, step in (("engine", engine_step), ("addon", addon_step), ("missing", missing_step)):
            try:
                results[name] = step(arap_gs, data, out)
            except Exception:  # noqa: BLE001 - recorded for the outer test, which names the step
                results[name] = {"error": traceback.format_exc()}
    except Exception:  # noqa: BLE001
        results["error"] = traceback.format_exc()
    with open(os.path.join(out, "results.json"), "w") as f:
        json.dump(results, f, indent=1)
    if "installed" in results:
        addon_install.finish(module, 0)


main()
