"""Ground-truth edit benchmark: a textured mesh rendered by Blender, its splat fit, edits applied to
both, and stage 1 (the ARAP edit) and stage 2 (appearance refinement with each prior) measured
against Blender's renders of the deformed mesh from held-out views.

    /usr/bin/python3 bench/edit_gt/run.py [--quick] [--mesh PATH [--mesh-up AXIS]] [--priors none,esrgan,...]
                                          [--edits bend,stretch,twist] [--interpolation rigid]
                                          [--iterations 800] [--out FILE]

Steps (docs/refinement.md, "Ground-truth edit benchmark"):
  scene     blender_mesh.py builds the figure (or reads --mesh), texture.py its texture;
            blender_render.py renders it (Cycles, CPU, emission only) from 2 x 24 training views
            and 8 held-out views at 256 x 256, written as transforms.json and read back with
            arap_gs.load_cameras
  fit       surface samples -> arap_gs.fit_splats against the training renders
  edits     each recipe (edits.py) solved once by arap_gs.Deformer: apply() moves the splat,
            transform_points() the mesh's vertices; Blender renders the deformed mesh (the truth)
  stage 1   the deformed splat; stage 2: arap_gs.refine from the bare deformed splat (orbit views
            around the edit, the original splat as reference) with each prior
  measure   measure.py on the held-out views; DAI on 10 random views
The renders and the fit are cached in ~/.cache/arap_gs/edit_gt/ (keyed by their inputs), so a
second run measures only. JSON: bench/results/edit_gt.json; pictures: docs/images/edit_gt_<edit>.png
(--quick: a small smoke into a temporary folder unless --out / --images are given).
"""

import argparse
import os
import sys
import tempfile
import time

HERE = os.path.dirname(os.path.abspath(__file__))
sys.path.insert(0, HERE)
sys.path.insert(0, os.path.dirname(HERE))

from common import ROOT, write_results  # noqa: E402  (also puts addon/ on the path)
from refine_setting import refine_keywords  # noqa: E402

import numpy as np  # noqa: E402

import arap_gs  # noqa: E402
import edits as edit_module  # noqa: E402
import measure  # noqa: E402
import scene_data  # noqa: E402
import scene_fit  # noqa: E402
import views  # noqa: E402
from figure import write_figure  # noqa: E402
from truth import ground_truth  # noqa: E402

# The table of docs/refinement.md: `none`, ESRGAN with the paper's iterative update (t = 10, b = 1) and
# with the default (one enhancement per view, b = 0.5), Real-ESRGAN general with the paper's update at
# full and half resolution and once, and Real-ESRGAN x4plus once at half resolution (RRDB, 23 blocks:
# ~3.5 s per 128 x 128 enhancement on 2 cores, so not with the iterative update's 104 per run).
DEFAULT_PRIORS = ("none", "esrgan*1.0+update_every=10", "esrgan", "realesrgan:general*1.0+update_every=10",
                  "realesrgan:general@half*1.0+update_every=10", "realesrgan:general*1.0",
                  "realesrgan:x4plus@half*1.0")
FULL = {"size": 256, "azimuths": 24, "held_out": 8, "samples": 128, "gaussians": 60000, "fit_iterations": 600,
        "iterations": 800, "orbit": 24, "dai_views": 10, "nodes": 2048}
QUICK = {"size": 64, "azimuths": 8, "held_out": 3, "samples": 16, "gaussians": 6000, "fit_iterations": 150,
         "iterations": 20, "orbit": 6, "dai_views": 3, "nodes": 512}


def log(msg):
    print(f"[edit_gt {time.strftime('%H:%M:%S')}] {msg}", file=sys.stderr, flush=True)


def usable_priors(specs):
    """(loadable settings, {setting: why not}) — a prior that cannot be loaded is reported, not fatal."""
    ok, skipped = [], {}
    for spec in specs:
        try:
            arap_gs.load_prior(refine_keywords(spec)["prior"])
            ok.append(spec)
        except (ValueError, RuntimeError) as exc:
            skipped[spec] = str(exc).splitlines()[0]
    return ok, skipped


def dai_views(box, size, count, seed=0):
    rng = np.random.default_rng(seed)
    cams = []
    for _ in range(count):
        cams += views.ring(*box, size, 1, (float(rng.uniform(5, 60)),), start=float(rng.uniform(0, 360)))
    return cams


def object_psnr(scene_splat, cameras, images):
    """PSNR over the pixels the object covers (truth or render not black, dilated 2 px), views pooled."""
    sq = n = 0.0
    for c, t in zip(cameras, images):
        r = np.clip(arap_gs.render(scene_splat, c)["rgb"], 0, 1)
        m = measure.dilate((t.max(axis=2) > 0.01) | (r.max(axis=2) > 0.01), 2)
        sq += ((r - t) ** 2)[m].sum()
        n += m.sum() * 3
    return float(10 * np.log10(n / sq))


def run_edit(name, cfg, scene, fit, fit_rec, priors, dai_cams, image_dir, threads, interpolation):
    rec = dict(edit_module.recipe(name, scene["mesh"], cfg["nodes"]), interpolation=interpolation)
    t0 = time.perf_counter()
    deformed, vertices, moved, deform_report = edit_module.apply_edit(fit, scene["mesh"], rec)
    deform_s = time.perf_counter() - t0
    log(f"{name}: deformed ({int(moved.sum())} of {len(moved)} vertices moved) in {deform_s:.1f} s; rendering the truth")
    truths, dmasks, omasks = ground_truth(scene, fit_rec["key"], name, vertices, moved, cfg["samples"])
    masks = measure.region_masks(dmasks, omasks)
    held = scene["held_cameras"]
    handles, targets = edit_module.handle_points(rec)
    stage1 = measure.renders_of(deformed, held)
    result = {"recipe": rec, "moved_vertices": int(moved.sum()), "deform_s": deform_s,
              "moved_gaussians": int(arap_gs.moved_mask(deformed, fit).sum()),
              "stage1": dict(measure.compare(stage1, truths, masks),
                             dai=measure.dai(fit, deformed, dai_cams, handles, targets)),
              "stage2": {}}
    # The fit's own error in that region before the edit (its masks where the moved part was): what
    # an edit that moved the splat perfectly would still show; stage 1 cannot do better than the fit.
    original_masks = measure.region_masks(omasks, omasks)
    result["fit_unedited"] = measure.compare(measure.renders_of(fit, held), scene["held_images"], original_masks)
    log(f"{name}: stage 1 psnr_mask {result['stage1']['psnr_mask']:.2f} dB "
        f"(the unedited fit there: {result['fit_unedited']['psnr_mask']:.2f} dB)")
    best_view = int(np.argmax([m.sum() for m in masks]))
    columns = [("truth", truths[best_view]), ("stage 1", stage1[best_view])]
    for spec in priors:
        t0 = time.perf_counter()
        refined, report = arap_gs.refine(deformed, fit, None, orbit=cfg["orbit"], size=cfg["size"],
                                         up=views.UP, iterations=cfg["iterations"], threads=threads,
                                         **refine_keywords(spec))
        seconds = time.perf_counter() - t0
        stage2 = measure.renders_of(refined, held)
        m = measure.compare(stage2, truths, masks)
        m.update(seconds=seconds, dai=measure.dai(fit, refined, dai_cams, handles, targets),
                 prior=report["parameters"]["prior"],
                 prior_resolution=report["parameters"].get("prior_resolution"),
                 prior_blend=report["parameters"].get("prior_blend"),
                 update_every=report["parameters"].get("update_every"), iterations=report["iterations_run"],
                 optimised_gaussians=report["optimised_gaussians"],
                 psnr_supervision_masked=[report["evaluations"][0]["psnr_masked"],
                                          report["evaluations"][-1]["psnr_masked"]])
        result["stage2"][spec] = m
        columns.append((f"stage 2 {spec}", stage2[best_view]))
        log(f"{name}: stage 2 {spec}: psnr_mask {m['psnr_mask']:.2f} dB, grad {m['grad_ratio_mask']:.2f}, "
            f"{seconds:.0f} s")
    if image_dir:
        path = os.path.join(image_dir, f"edit_gt_{name}.png")
        result["figure"] = {"path": os.path.relpath(path, ROOT), "view": best_view,
                            "columns": write_figure(path, columns, masks[best_view])}
    return result


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--quick", action="store_true", help="tiny sizes: a smoke of every step")
    ap.add_argument("--mesh", help="an OBJ or glTF file instead of the built figure")
    ap.add_argument("--mesh-up", default="z", help="the mesh's limb axis after Blender's import: z (default), y, x, "
                                                   "-z, -y, -x, or longest (its bounding box's longest side)")
    ap.add_argument("--priors", help="comma-separated stage-2 settings SPEC[@full|half|reduced][*BLEND] "
                                     f"(default: {','.join(DEFAULT_PRIORS)}, those that load)")
    ap.add_argument("--edits", default=",".join(edit_module.EDITS), help=f"any of {','.join(edit_module.EXTENDED)}")
    ap.add_argument("--interpolation", default="rigid",
                    help="stage 1's interpolation mode (default rigid: the tables of docs/refinement.md)")
    ap.add_argument("--iterations", type=int, help="refinement iterations (default 800; quick 20)")
    ap.add_argument("--fit-iterations", type=int)
    ap.add_argument("--gaussians", type=int)
    ap.add_argument("--threads", type=int, default=0)
    ap.add_argument("--out", help="JSON result (default bench/results/edit_gt.json; quick: a temporary folder)")
    ap.add_argument("--images", help="folder of the pictures (default docs/images; quick: beside --out)")
    args = ap.parse_args()
    cfg = dict(QUICK if args.quick else FULL)
    for key in ("iterations", "fit_iterations", "gaussians"):
        if getattr(args, key) is not None:
            cfg[key] = getattr(args, key)
    if args.quick and not args.out:
        args.out = os.path.join(tempfile.mkdtemp(prefix="edit_gt_quick_"), "edit_gt.json")
    out = args.out or os.path.join(ROOT, "bench", "results", "edit_gt.json")
    image_dir = args.images or (os.path.dirname(os.path.abspath(out)) if args.quick or args.out else
                                os.path.join(ROOT, "docs", "images"))
    os.makedirs(image_dir, exist_ok=True)
    start = time.perf_counter()
    specs = args.priors.split(",") if args.priors else (["none"] if args.quick else list(DEFAULT_PRIORS))
    priors, skipped = usable_priors(specs)
    for spec, why in skipped.items():
        log(f"prior {spec} skipped: {why}")

    t0 = time.perf_counter()
    scene = scene_data.build(cfg["size"], cfg["azimuths"], cfg["held_out"], cfg["samples"], args.mesh, args.mesh_up)
    scene_s = time.perf_counter() - t0
    log(f"scene: {len(scene['train_cameras'])} training + {len(scene['held_cameras'])} held-out views "
        f"({scene_s:.0f} s, {scene['path']})")
    t0 = time.perf_counter()
    fit, fit_rec = scene_fit.fitted(scene, cfg["gaussians"], cfg["fit_iterations"], args.threads, log)
    fit_s = time.perf_counter() - t0
    fit_summary = {"gaussians": fit.count, "iterations": fit_rec["iterations"], "seconds": fit_rec["seconds"],
                   "cached": fit_rec["cached"], "psnr_train_image": fit_rec["psnr_train"],
                   "psnr_train_image_min_view": min(fit_rec["psnr_train_views"]),
                   "psnr_train_object": object_psnr(fit, scene["train_cameras"], scene["train_images"]),
                   "psnr_held_out_object": object_psnr(fit, scene["held_cameras"], scene["held_images"]),
                   "psnr_held_out_image": measure.compare(measure.renders_of(fit, scene["held_cameras"]),
                                                          scene["held_images"],
                                                          [np.zeros(im.shape[:2], bool) for im in
                                                           scene["held_images"]])["psnr_image"]}
    log(f"fit: {fit.count} Gaussians, training views {fit_summary['psnr_train_image']:.2f} dB (image), "
        f"{fit_summary['psnr_train_object']:.2f} dB (object); held-out {fit_summary['psnr_held_out_object']:.2f} dB "
        f"(object)")
    dai_cams = dai_views(scene["box"], cfg["size"], cfg["dai_views"])
    results = {}
    for name in args.edits.split(","):
        results[name] = run_edit(name, cfg, scene, fit, fit_rec, priors, dai_cams, image_dir, args.threads,
                                 args.interpolation)
    total = time.perf_counter() - start
    extra = {"config": cfg, "quick": args.quick, "interpolation": args.interpolation,
             "mesh": args.mesh or "built figure (blender_mesh.py)",
             "priors": priors, "priors_skipped": skipped, "scene_cache": os.path.basename(scene["path"]),
             "scene_s": scene_s, "fit_s": fit_s, "fit": fit_summary, "mask": {"dilation_px": measure.DILATION},
             "total_s": total, "edits": results}
    write_results(out, "edit_gt", [], extra)
    log(f"done in {total:.0f} s -> {out}")
    print_table(results, priors)


def print_table(results, priors):
    print("| edit | stage | PSNR mask | PSNR image | SSIM mask | SSIM image | grad ratio | DAI | s |")
    print("|---|---|---|---|---|---|---|---|---|")
    for name, r in results.items():
        rows = [("stage 1", r["stage1"], r["deform_s"])] + [(f"stage 2 {p}", r["stage2"][p], r["stage2"][p]["seconds"])
                                                            for p in priors]
        for label, m, s in rows:
            print(f"| {name} | {label} | {m['psnr_mask']:.2f} | {m['psnr_image']:.2f} | {m['ssim_mask']:.3f} | "
                  f"{m['ssim_image']:.3f} | {m['grad_ratio_mask']:.2f} | {m['dai']['dai']:.4f} | {s:.1f} |")


if __name__ == "__main__":
    main()
