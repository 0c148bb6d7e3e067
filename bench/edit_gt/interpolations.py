"""Stage 1 under each interpolation mode, on every edit of the benchmark, against Blender's truth and
the unedited fit's floor: which interpolation is the default is decided here, on all edits at once.

    /usr/bin/python3 bench/edit_gt/interpolations.py [--edits bend,stretch,...] [--modes rigid,affine,adaptive]
                                                     [--mesh PATH [--mesh-up AXIS]] [--out FILE] [--images DIR]

For each edit and mode, one arap_gs.Deformer solve moves the fitted splat and the mesh's vertices
(edits.apply_edit with the recipe's "interpolation" set to the mode, so the truth follows the mode's
own deformation of the mesh); Blender renders the deformed mesh from the held-out views (cached by
truth.py). Reported per edit: the unedited fit's masked PSNR in the edit's region (the floor: what a
perfect move of the splat would still show), and per mode the masked PSNR, its distance to the floor
and to rigid, SSIM and the gradient-energy ratio. Uses run.py's cached scene and fit. JSON:
bench/results/edit_gt_interpolation.json; pictures: docs/images/edit_gt_interp_<edit>.png (truth and
stage 1 of each mode, one held-out view).
"""

import argparse
import os
import sys
import time

HERE = os.path.dirname(os.path.abspath(__file__))
sys.path.insert(0, HERE)
sys.path.insert(0, os.path.dirname(HERE))

from common import ROOT, write_results  # noqa: E402  (also puts addon/ on the path)

import numpy as np  # noqa: E402

import edits  # noqa: E402
import measure  # noqa: E402
import scene_data  # noqa: E402
import scene_fit  # noqa: E402
from figure import write_figure  # noqa: E402
from run import FULL  # noqa: E402
from truth import ground_truth  # noqa: E402


def log(msg):
    print(f"[interpolations {time.strftime('%H:%M:%S')}] {msg}", file=sys.stderr, flush=True)


def measure_edit(name, modes, scene, fit, fit_key, cfg, image_dir):
    held = scene["held_cameras"]
    case = {"modes": {}}
    columns, figure_mask, best_view = [], None, None
    for mode in modes:
        rec = dict(edits.recipe(name, scene["mesh"], cfg["nodes"]), interpolation=mode)
        deformed, vertices, moved, report = edits.apply_edit(fit, scene["mesh"], rec)
        truths, dmasks, omasks = ground_truth(scene, fit_key, name, vertices, moved, cfg["samples"])
        masks = measure.region_masks(dmasks, omasks)
        stage1 = measure.renders_of(deformed, held)
        m = measure.compare(stage1, truths, masks)
        m["floor"] = measure.compare(measure.renders_of(fit, held), scene["held_images"],
                                     measure.region_masks(omasks, omasks))["psnr_mask"]
        m["below_floor"] = m["floor"] - m["psnr_mask"]
        m["warnings"] = report.get("warnings", [])
        case["modes"][mode] = m
        if best_view is None:
            best_view = int(np.argmax([k.sum() for k in masks]))
            figure_mask = masks[best_view]
            columns.append(("truth (rigid's mesh)" if mode == "rigid" else f"truth ({mode})", truths[best_view]))
        columns.append((f"stage 1 {mode}", stage1[best_view]))
        log(f"{name} {mode}: {m['psnr_mask']:.2f} dB (floor {m['floor']:.2f}, below it by {m['below_floor']:.2f}), "
            f"grad {m['grad_ratio_mask']:.2f}")
    if "rigid" in case["modes"]:
        for mode, m in case["modes"].items():
            m["minus_rigid"] = m["psnr_mask"] - case["modes"]["rigid"]["psnr_mask"]
    if image_dir:
        path = os.path.join(image_dir, f"edit_gt_interp_{name}.png")
        case["figure"] = {"path": os.path.relpath(path, ROOT), "view": best_view,
                          "columns": write_figure(path, columns, figure_mask)}
    return case


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--edits", default=",".join(edits.EXTENDED))
    ap.add_argument("--modes", default="rigid,affine,adaptive")
    ap.add_argument("--mesh", help="an OBJ or glTF file instead of the built figure (run.py's --mesh)")
    ap.add_argument("--mesh-up", default="z", help="its limb axis after Blender's import (run.py's --mesh-up)")
    ap.add_argument("--out", default=os.path.join(ROOT, "bench", "results", "edit_gt_interpolation.json"))
    ap.add_argument("--images", default=os.path.join(ROOT, "docs", "images"))
    args = ap.parse_args()
    cfg = FULL
    start = time.perf_counter()
    scene = scene_data.build(cfg["size"], cfg["azimuths"], cfg["held_out"], cfg["samples"], args.mesh, args.mesh_up)
    fit, fit_rec = scene_fit.fitted(scene, cfg["gaussians"], cfg["fit_iterations"], 0, log)
    os.makedirs(args.images, exist_ok=True)
    modes = args.modes.split(",")
    cases = {name: measure_edit(name, modes, scene, fit, fit_rec["key"], cfg, args.images)
             for name in args.edits.split(",")}
    write_results(args.out, "edit_gt_interpolation", [], {"modes": modes, "nodes": cfg["nodes"],
                                                          "mesh": args.mesh or "built figure (blender_mesh.py)",
                                                          "load_average": os.getloadavg(),
                                                          "total_s": time.perf_counter() - start, "edits": cases})
    print("| edit | floor | " + " | ".join(modes) + " |")
    print("|---|---|" + "---|" * len(modes))
    for name, case in cases.items():
        cells = [f"{case['modes'][m]['psnr_mask']:.2f} ({-case['modes'][m]['below_floor']:+.2f})" for m in modes]
        print(f"| {name} | {case['modes'][modes[0]]['floor']:.2f} | " + " | ".join(cells) + " |")


if __name__ == "__main__":
    main()
