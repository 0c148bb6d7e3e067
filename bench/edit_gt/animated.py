"""Animated ground-truth edits: the benchmark's limb bent 0 -> 90 degrees and twisted 0 -> 180 degrees
over 24 frames, solved frame by frame as the add-on's timeline solves them, against Blender's renders of
the mesh moved by the same solve at every frame, side by side with linear blend skinning (LBS) of the
same splat by the same bones.

    /usr/bin/python3 bench/edit_gt/animated.py [--quick] [--edits bend,twist] [--frames 24] [--out FILE]
                                               [--images DIR] [--threads N]

Steps (docs/refinement.md, "Animated edits against the truth"):
  scene, fit  run.py's (the same cache: the figure, its renders, the 60,000-Gaussian fit)
  frames      per edit, a recipe per frame (edits.recipe at that frame's angle), one track
              (arap_gs.animation.Track.from_recipes), every frame solved cold by one FrameSolver
              (bit for bit arap_gs.deform of that frame's recipe); the mesh's vertices moved by the
              same solve (FrameSolver.deformer.transform_points)
  LBS         skinning.py: the anchor and the drag handle as bones, softmax-of-distance weights,
              means, covariances and SH skinned; the mesh skinned by the same weights too
  truth       frame_truth.py: Blender (Cycles, CPU, emission only, 128 samples) renders every frame's
              deformed mesh from 4 of the held-out views at the fit's 256 x 256, with two masks: the
              edited region and the joint; and the mesh skinned by LBS the same way
  measure     per frame, masked PSNR / SSIM of ours and of LBS against the truth (the region and the
              joint), LBS also against its own skinned mesh; coherence.py: jump ratio and change ratio
              between consecutive frames, the jump ratio again at 4 solves per frame with the recipe's
              30 iterations and run to convergence; the limb's waist (its thinnest ring against rest)
  pictures    docs/images/edit_gt_anim_<edit>.png (every 4th frame and the last: truth / ours / LBS,
              one view) and docs/images/edit_gt_anim_<edit>_joint.png (the last frame at 384 x 384:
              truth, ours, LBS, LBS's own truth, with 2x close-ups of the joint)
Everything Blender renders is cached in ~/.cache/arap_gs/edit_gt/ by a hash of its inputs.
JSON: bench/results/edit_gt_animated.json (--quick: a small smoke into a temporary folder).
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

import numpy as np  # noqa: E402

import arap_gs  # noqa: E402
import coherence  # noqa: E402
import edits as edit_module  # noqa: E402
import measure  # noqa: E402
import run as still_benchmark  # noqa: E402
import scene_data  # noqa: E402
import scene_fit  # noqa: E402
import skinning  # noqa: E402
import cache  # noqa: E402
import views  # noqa: E402
from arap_gs.animation import FrameSolver, Track, scene_sha256  # noqa: E402
from figure import write_figure  # noqa: E402
from frame_strip import write_strip  # noqa: E402
from frame_truth import render_frames  # noqa: E402

FINAL_DEGREES = {"bend": 90.0, "twist": 180.0}
# The scene and fit are run.py's (FULL / QUICK), so both benchmarks share one cache.
# The views are measured at the fit's own resolution (a splat fitted at 256 x 256 and rendered smaller
# aliases where Blender's pixel filter does not: 128 x 128 cost about 12 dB at rest).
FULL = dict(still_benchmark.FULL, frames=24, views=(0, 2, 4, 6), view_size=still_benchmark.FULL["size"],
            truth_samples=still_benchmark.FULL["samples"], detail_size=384, dilation=measure.DILATION, strip_every=4,
            substeps=4)
QUICK = dict(still_benchmark.QUICK, frames=5, views=(0, 1), view_size=still_benchmark.QUICK["size"], truth_samples=8,
             detail_size=96, dilation=1, strip_every=2, substeps=2)
# The sub-frame sweep's second setting: iterations run to convergence (the edits' recipes stop at 30).
CONVERGED = {"iterations": 300, "tolerance": 1e-7}
JOINT_HALF_LENGTH = 1.0  # the joint's mask: the limb within this x its radius of the joint, along the axis


def log(msg):
    print(f"[edit_gt animated {time.strftime('%H:%M:%S')}] {msg}", file=sys.stderr, flush=True)


def frame_degrees(final, count):
    """Frames 1..count (Blender's numbering), the angle rising linearly from 0 at frame 1 to final."""
    return {f: final * (f - 1) / (count - 1) for f in range(1, count + 1)}


def frame_recipes(name, mesh, nodes, degrees):
    return {f: edit_module.recipe(name, mesh, nodes, degrees=d) for f, d in degrees.items()}


def solve_frames(fit, mesh, recipes, cameras):
    """Ours: a track of the recipes, each frame solved cold by one FrameSolver, the mesh moved by
    the same solve. Returns per-frame renders, region means, mesh vertices, times, the last scene."""
    track = Track.from_recipes(recipes, scene_sha256(fit), fit.count, source=f"{len(recipes)}-frame track")
    t0 = time.perf_counter()
    solver = FrameSolver(fit, track)
    precompute_s = time.perf_counter() - t0
    rest_vertices = np.ascontiguousarray(mesh["vertices"], np.float64)
    out = {"renders": [], "means": [], "vertices": [], "solve_s": [], "iterations": [], "converged": [],
           "precompute_s": precompute_s, "rows": solver.rows}
    scene = None
    for f in track.frames:
        t0 = time.perf_counter()
        scene = solver.deform(track.recipe(f))
        out["solve_s"].append(time.perf_counter() - t0)
        report = solver.report()
        out["iterations"].append(report["iterations"])
        out["converged"].append(report["converged"])
        out["vertices"].append(solver.deformer.transform_points(rest_vertices))
        out["means"].append(scene.means[solver.rows].astype(np.float64))
        out["renders"].append(measure.renders_of(scene, cameras))
    out["last"] = scene
    return out


def skin_frames(fit, mesh, recipes, rows, cameras):
    """LBS of the same splat and mesh by the edit's bones at every frame (skinning.py)."""
    first = recipes[min(recipes)]
    rig = skinning.bones(mesh, first)
    weights = skinning.skin_weights(fit.means[rows].astype(np.float64), rig)
    rest_vertices = np.asarray(mesh["vertices"], np.float64)
    inside = skinning.in_box(rest_vertices, first["region"])
    vertex_weights = skinning.skin_weights(rest_vertices[inside], rig)
    out = {"renders": [], "means": [], "vertices": [], "rig": rig}
    scene = None
    for f in sorted(recipes):
        A, b = skinning.bone_transforms(recipes[f])
        scene = skinning.skin_scene(fit, rows, weights, A, b)
        vertices = rest_vertices.copy()
        vertices[inside] = skinning.skin_points(rest_vertices[inside], vertex_weights, A, b)
        out["vertices"].append(vertices)
        out["means"].append(scene.means[rows].astype(np.float64))
        out["renders"].append(measure.renders_of(scene, cameras))
    out["last"] = scene
    return out


def handle_motion(fit, recipes, rows):
    """Per frame, the drag handle's rest Gaussians (within its radius of its centre) moved by that
    frame's handle transform: the handle's own motion for the jump ratio."""
    drag = next(i for i, h in enumerate(recipes[min(recipes)]["handles"]) if h["kind"] == "drag")
    h = recipes[min(recipes)]["handles"][drag]
    means = fit.means[rows].astype(np.float64)
    points = means[np.linalg.norm(means - np.asarray(h["center"]), axis=1) <= h["radius"]]
    moved = []
    for f in sorted(recipes):
        A, b = skinning.bone_transforms(recipes[f])
        moved.append(points @ A[drag].T + b[drag])
    return moved, len(points)


def joint_vertices(mesh, rig, inside):
    """(V,) bool: the limb's vertices (in the region) within JOINT_HALF_LENGTH radii of the joint along its axis."""
    bottom, top, length, radius = edit_module.limb_frame(mesh)
    axis = (top - bottom) / np.linalg.norm(top - bottom)
    p = np.asarray(mesh["vertices"], np.float64) - rig["joint"]
    along = p @ axis
    across = np.linalg.norm(p - along[:, None] * axis, axis=1)
    return inside & (np.abs(along) <= JOINT_HALF_LENGTH * radius) & (across <= 1.5 * radius)


def limb_rings(mesh):
    """The built figure's limb side as rings: lists of vertex indices of one rest height on the
    limb's side (none for a given mesh, which has no part labels)."""
    bottom, top, _, radius = edit_module.limb_frame(mesh)
    v = np.asarray(mesh["vertices"], np.float64)
    side = (np.asarray(mesh["part"]) == 1) & (np.abs(np.hypot(v[:, 0] - bottom[0], v[:, 1] - bottom[1]) - radius)
                                             < 1e-3 * radius)
    heights = np.round(v[side, 2], 6)
    index = np.nonzero(side)[0]
    return [index[heights == h] for h in np.unique(heights)]


def waist(rings, rest, vertices):
    """The limb's thinnest cross-section against the rest: the smallest over its rings of the mean
    distance of a ring's vertices to their centroid, divided by the same at rest (1: no ring
    shrank; 0: a ring collapsed onto a point, LBS's "candy wrapper")."""
    if not rings:
        return None
    size = lambda p: float(np.linalg.norm(p - p.mean(axis=0), axis=1).mean())  # noqa: E731
    return min(size(vertices[r]) / size(rest[r]) for r in rings)


def masks_of(truth, rest, dilation):
    """Per frame and view: (region, joint) masks. Region: the moved part where the truth sees it or
    where the rest mesh had it, dilated (measure.py's rule); joint: where the truth sees the joint."""
    region = [[measure.dilate(m[..., 0] | r[..., 0], dilation) for m, r in zip(frame, rest)] for frame in truth]
    joint = [[measure.dilate(m[..., 1], dilation) for m in frame] for frame in truth]
    return region, joint


def per_frame(renders, truths, region, joint):
    rows = []
    for r, t, mr, mj in zip(renders, truths, region, joint):
        a, j = measure.compare(r, t, mr), measure.compare(r, t, mj)
        rows.append({"psnr_region": a["psnr_mask"], "ssim_region": a["ssim_mask"], "psnr_joint": j["psnr_mask"],
                     "ssim_joint": j["ssim_mask"], "psnr_image": a["psnr_image"], "region_px": a["mask_pixels"],
                     "joint_px": j["mask_pixels"]})
    return rows


def sweep_jumps(fit, mesh, name, cfg, overrides=None):
    """The jump ratio with cfg substeps solves per frame (solves only, no renders): whether the
    frames' deformation is a continuous function of the handle's angle or only looks smooth at
    24 frames. ``overrides`` change the recipes (CONVERGED). Keeps only the previous step."""
    count = (cfg["frames"] - 1) * cfg["substeps"] + 1
    degrees = frame_degrees(FINAL_DEGREES[name], count)
    recipes = {f: dict(r, **(overrides or {})) for f, r in frame_recipes(name, mesh, cfg["nodes"], degrees).items()}
    solver = FrameSolver(fit, Track.from_recipes(recipes, scene_sha256(fit), fit.count))
    handle, _ = handle_motion(fit, recipes, solver.rows)
    ratios, previous, unconverged = [], None, 0
    t0 = time.perf_counter()
    for i, f in enumerate(sorted(recipes)):
        means = solver.deform(recipes[f]).means[solver.rows].astype(np.float64)
        report = solver.report()
        unconverged += not report["converged"]
        if previous is not None:
            jump = np.linalg.norm(means - previous, axis=1).max()
            ratios.append(float(jump / np.linalg.norm(handle[i] - handle[i - 1], axis=1).max()))
        previous = means
    worst = int(np.argmax(ratios))
    return dict(coherence.summary(ratios), substeps=cfg["substeps"], steps=len(ratios), ratio=ratios,
                recipe={k: report["parameters"][k] for k in ("iterations", "tolerance")}, unconverged=unconverged,
                max_between_degrees=[degrees[worst + 1], degrees[worst + 2]], seconds=time.perf_counter() - t0)


def coherence_of(means, handle, renders, truths, region):
    jumps = coherence.jump_ratios(means, handle)
    change = coherence.change_ratios(renders, truths, region)
    return {"jump": jumps, "jump_ratio": coherence.summary(jumps["ratio"]), "change": change,
            "change_ratio": coherence.summary(change["ratio"])}


def camera_files(scene, cfg):
    """The held-out cameras the animation is measured from (cfg views, cfg view_size) and their transforms.json."""
    cams = [arap_gs.resize_camera(scene["held_cameras"][i], cfg["view_size"], cfg["view_size"]) for i in cfg["views"]]
    folder = cache.folder(cache.key("anim_cameras", {"scene": os.path.basename(scene["path"]),
                                                     "views": list(cfg["views"]), "size": cfg["view_size"]}))
    return cams, views.write_transforms(cams, os.path.join(folder, "transforms.json"), "view")


def detail_files(scene, cfg, held_index):
    cam = arap_gs.resize_camera(scene["held_cameras"][held_index], cfg["detail_size"], cfg["detail_size"])
    folder = cache.folder(cache.key("anim_cameras", {"scene": os.path.basename(scene["path"]), "views": [held_index],
                                                     "size": cfg["detail_size"]}))
    return cam, views.write_transforms([cam], os.path.join(folder, "transforms.json"), "view")


def run_edit(name, cfg, scene, fit, image_dir):
    mesh = scene["mesh"]
    degrees = frame_degrees(FINAL_DEGREES[name], cfg["frames"])
    recipes = frame_recipes(name, mesh, cfg["nodes"], degrees)
    cams, cams_json = camera_files(scene, cfg)
    ours = solve_frames(fit, mesh, recipes, cams)
    rows = ours["rows"]
    if not np.array_equal(np.sort(rows), np.nonzero(skinning.in_box(fit.means.astype(np.float64),
                                                                    recipes[1]["region"]))[0]):
        log(f"{name}: note: the Deformer's region rows differ from the box test")
    log(f"{name}: {len(degrees)} frames solved (precompute {ours['precompute_s']:.2f} s, median solve "
        f"{np.median(ours['solve_s']):.2f} s, {len(rows)} Gaussians in the region)")
    lbs = skin_frames(fit, mesh, recipes, rows, cams)
    handle, handle_count = handle_motion(fit, recipes, rows)
    rest_vertices = np.asarray(mesh["vertices"], np.float64)
    threshold = 1e-3 * float(np.linalg.norm(fit.means.max(axis=0) - fit.means.min(axis=0)))
    moved = np.linalg.norm(ours["vertices"][-1] - rest_vertices, axis=1) > threshold
    inside = skinning.in_box(rest_vertices, recipes[1]["region"])
    joint = joint_vertices(mesh, lbs["rig"], inside)
    highlight = np.stack([moved, joint], axis=1)
    rings = limb_rings(mesh)
    names = [f"f{f:03d}" for f in sorted(degrees)]
    rest = render_frames(scene, f"{name}-rest", ["rest"], rest_vertices[None], highlight, cams_json,
                         cfg["truth_samples"], log)
    truth = render_frames(scene, f"{name}-arap", names, ours["vertices"], highlight, cams_json, cfg["truth_samples"],
                          log)
    lbs_truth = render_frames(scene, f"{name}-lbs", names, lbs["vertices"], highlight, cams_json,
                              cfg["truth_samples"], log)
    region, joint_masks = masks_of(truth["masks"], rest["masks"][0], cfg["dilation"])
    lbs_region, lbs_joint = masks_of(lbs_truth["masks"], rest["masks"][0], cfg["dilation"])
    result = {
        "final_degrees": FINAL_DEGREES[name], "frames": sorted(degrees),
        "degrees": [degrees[f] for f in sorted(degrees)],
        "recipe_last": recipes[max(recipes)], "region_gaussians": int(len(rows)), "handle_gaussians": handle_count,
        "moved_vertices": int(moved.sum()), "joint_vertices": int(joint.sum()),
        "lbs": {"joint": lbs["rig"]["joint"].tolist(), "tau": lbs["rig"]["tau"],
                "segments": [[a.tolist(), b.tolist()] for a, b in lbs["rig"]["segments"]]},
        "precompute_s": ours["precompute_s"], "solve_s": ours["solve_s"], "iterations": ours["iterations"],
        "converged": ours["converged"],
        "ours": per_frame(ours["renders"], truth["images"], region, joint_masks),
        "lbs_vs_truth": per_frame(lbs["renders"], truth["images"], region, joint_masks),
        "lbs_vs_own_mesh": per_frame(lbs["renders"], lbs_truth["images"], lbs_region, lbs_joint),
        "waist": {"ours": [waist(rings, rest_vertices, v) for v in ours["vertices"]],
                  "lbs": [waist(rings, rest_vertices, v) for v in lbs["vertices"]]},
        "coherence": {"ours": coherence_of(ours["means"], handle, ours["renders"], truth["images"], region),
                      "lbs": coherence_of(lbs["means"], handle, lbs["renders"], lbs_truth["images"], lbs_region)},
        "truth_cache": [os.path.basename(x["path"]) for x in (rest, truth, lbs_truth)],
    }
    result["coherence"]["ours_substeps"] = sweep_jumps(fit, mesh, name, cfg)
    result["coherence"]["ours_substeps_converged"] = sweep_jumps(fit, mesh, name, cfg, CONVERGED)
    for key in ("ours_substeps", "ours_substeps_converged"):
        c = result["coherence"][key]
        log(f"{name}: jump ratio at {c['substeps']} solves per frame ({c['recipe']}): max {c['max']:.2f} "
            f"(between {c['max_between_degrees'][0]:.1f} and {c['max_between_degrees'][1]:.1f} degrees), "
            f"median {c['median']:.2f}, {c['unconverged']} of {c['steps'] + 1} solves stopped at the cap, "
            f"{c['seconds']:.0f} s")
    if image_dir:
        result["pictures"] = pictures(name, cfg, scene, ours, lbs, truth, region, highlight, image_dir)
    return result


def covered_box(images, margin):
    """(rows, cols) slices of the box holding every pixel that any image covers (not black), grown by margin."""
    covered = np.any([im.max(axis=2) > 0.01 for im in images], axis=0)
    ys, xs = np.nonzero(covered)
    h, w = covered.shape
    return (slice(max(0, ys.min() - margin), min(h, ys.max() + 1 + margin)),
            slice(max(0, xs.min() - margin), min(w, xs.max() + 1 + margin)))


def pictures(name, cfg, scene, ours, lbs, truth, region, highlight, image_dir):
    """From the view seeing most of the edited region at the last frame (the limb in profile): the
    strip (every strip_every-th frame and the last, cropped to what any of them covers) and the
    joint at the last frame, larger."""
    n = len(truth["images"])
    picks = sorted(set(range(0, n, cfg["strip_every"])) | {n - 1})
    v = int(np.argmax([m.sum() for m in region[-1]]))
    rows = [[truth["images"][f][v] for f in picks], [ours["renders"][f][v] for f in picks],
            [lbs["renders"][f][v] for f in picks]]
    crop = covered_box([im for row in rows for im in row], margin=6)
    strip_path = os.path.join(image_dir, f"edit_gt_anim_{name}.png")
    write_strip(strip_path, [[im[crop] for im in row] for row in rows])
    held_index = cfg["views"][v]
    cam, cam_json = detail_files(scene, cfg, held_index)
    label = f"f{n:03d}"
    detail = render_frames(scene, f"{name}-arap-detail", [label], ours["vertices"][-1][None], highlight, cam_json,
                           cfg["truth_samples"], log)
    detail_lbs = render_frames(scene, f"{name}-lbs-detail", [label], lbs["vertices"][-1][None], highlight, cam_json,
                               cfg["truth_samples"], log)
    joint = measure.dilate(detail["masks"][0][0][..., 1], 2 * cfg["dilation"])
    joint_path = os.path.join(image_dir, f"edit_gt_anim_{name}_joint.png")
    columns = write_figure(joint_path, [("truth", detail["images"][0][0]),
                                        ("ours", measure.renders_of(ours["last"], [cam])[0]),
                                        ("LBS", measure.renders_of(lbs["last"], [cam])[0]),
                                        ("LBS's own truth (the mesh skinned by the same weights)",
                                         detail_lbs["images"][0][0])], joint)
    return {"strip": {"path": os.path.relpath(strip_path, ROOT), "frames": [f + 1 for f in picks],
                      "view": int(held_index), "rows": ["truth", "ours", "LBS"],
                      "crop": [[int(c.start), int(c.stop)] for c in crop]},
            "joint": {"path": os.path.relpath(joint_path, ROOT), "frame": n, "view": int(held_index),
                      "size": cfg["detail_size"], "columns": columns}}


def frame_summary(rows, key):
    vals = [r[key] for r in rows[1:] if r[key] is not None]  # frame 1 is the rest pose: the fit's own error
    return {"median": float(np.median(vals)), "min": float(np.min(vals)), "last": rows[-1][key]}


def summarise(results):
    out = {}
    for name, r in results.items():
        out[name] = {who: {k: frame_summary(r[who], k) for k in ("psnr_region", "psnr_joint", "ssim_region",
                                                                 "ssim_joint")}
                     for who in ("ours", "lbs_vs_truth", "lbs_vs_own_mesh")}
        out[name]["coherence"] = {who: {"jump_ratio": r["coherence"][who]["jump_ratio"],
                                        "change_ratio": r["coherence"][who]["change_ratio"]}
                                  for who in ("ours", "lbs")}
        for key in ("ours_substeps", "ours_substeps_converged"):
            c = r["coherence"][key]
            out[name]["coherence"][key] = {k: c[k] for k in ("max", "median", "max_between_degrees", "recipe",
                                                             "unconverged", "steps")}
        out[name]["waist_last"] = {who: r["waist"][who][-1] for who in ("ours", "lbs")}
    return out


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--quick", action="store_true", help="tiny sizes, 5 frames: a smoke of every step")
    ap.add_argument("--edits", default=",".join(FINAL_DEGREES))
    ap.add_argument("--frames", type=int, help="frames per edit (default 24; quick 5)")
    ap.add_argument("--threads", type=int, default=0, help="threads of the fit, when it is not cached yet")
    ap.add_argument("--out", help="JSON result (default bench/results/edit_gt_animated.json; "
                                  "quick: a temporary folder)")
    ap.add_argument("--images", help="folder of the pictures (default docs/images; quick: beside --out)")
    args = ap.parse_args()
    cfg = dict(QUICK if args.quick else FULL)
    if args.frames is not None:
        if args.frames < 2:
            ap.error(f"--frames: needs at least 2 frames, got {args.frames}")
        cfg["frames"] = args.frames
    names = args.edits.split(",")
    for name in names:
        if name not in FINAL_DEGREES:
            ap.error(f"--edits: expected some of {','.join(FINAL_DEGREES)}, got {name!r}")
    if args.quick and not args.out:
        args.out = os.path.join(tempfile.mkdtemp(prefix="edit_gt_animated_quick_"), "edit_gt_animated.json")
    out = args.out or os.path.join(ROOT, "bench", "results", "edit_gt_animated.json")
    image_dir = args.images or (os.path.dirname(os.path.abspath(out)) if args.quick or args.out else
                                os.path.join(ROOT, "docs", "images"))
    os.makedirs(image_dir, exist_ok=True)
    start = time.perf_counter()
    scene = scene_data.build(cfg["size"], cfg["azimuths"], cfg["held_out"], cfg["samples"])
    fit, fit_rec = scene_fit.fitted(scene, cfg["gaussians"], cfg["fit_iterations"], args.threads, log)
    log(f"scene {os.path.basename(scene['path'])}, fit {fit_rec['key']}: {fit.count} Gaussians")
    results = {}
    for name in names:
        t0 = time.perf_counter()
        results[name] = run_edit(name, cfg, scene, fit, image_dir)
        results[name]["seconds"] = time.perf_counter() - t0
        log(f"{name}: done in {results[name]['seconds']:.0f} s")
    extra = {"config": cfg, "quick": args.quick, "scene_cache": os.path.basename(scene["path"]),
             "fit": {"key": fit_rec["key"], "gaussians": fit.count, "cached": fit_rec["cached"]},
             "lbs_tau_fraction": skinning.TAU_FRACTION, "joint_half_length_radii": JOINT_HALF_LENGTH,
             "summary": summarise(results), "total_s": time.perf_counter() - start, "edits": results}
    write_results(out, "edit_gt_animated", [], extra)
    log(f"done in {extra['total_s']:.0f} s -> {out}")
    print_tables(results, cfg)


def print_tables(results, cfg):
    print("| edit | frame | degrees | PSNR region ours | PSNR region LBS | PSNR joint ours | PSNR joint LBS | "
          "SSIM joint ours | SSIM joint LBS | LBS vs its own mesh, joint |")
    print("|---|---|---|---|---|---|---|---|---|---|")
    for name, r in results.items():
        n = len(r["frames"])
        for i in sorted(set(range(0, n, cfg["strip_every"])) | {n - 1}):
            o, s, m = r["ours"][i], r["lbs_vs_truth"][i], r["lbs_vs_own_mesh"][i]
            print(f"| {name} | {r['frames'][i]} | {r['degrees'][i]:.1f} | {o['psnr_region']:.2f} | "
                  f"{s['psnr_region']:.2f} | {o['psnr_joint']:.2f} | {s['psnr_joint']:.2f} | {o['ssim_joint']:.3f} | "
                  f"{s['ssim_joint']:.3f} | {m['psnr_joint']:.2f} |")
    print()
    print("| edit | method | jump ratio max | jump ratio median | change ratio max | change ratio median |")
    print("|---|---|---|---|---|---|")
    for name, r in results.items():
        for who in ("ours", "lbs"):
            c = r["coherence"][who]
            print(f"| {name} | {who} | {c['jump_ratio']['max']:.2f} | {c['jump_ratio']['median']:.2f} | "
                  f"{c['change_ratio']['max']:.2f} | {c['change_ratio']['median']:.2f} |")
    print()
    print("| edit | recipe | solves per frame | jump ratio max | between degrees | median | stopped at the cap |")
    print("|---|---|---|---|---|---|---|")
    for name, r in results.items():
        for key in ("ours_substeps", "ours_substeps_converged"):
            c = r["coherence"][key]
            print(f"| {name} | {c['recipe']['iterations']} iterations, tolerance {c['recipe']['tolerance']:g} | "
                  f"{c['substeps']} | {c['max']:.2f} | {c['max_between_degrees'][0]:.1f}-"
                  f"{c['max_between_degrees'][1]:.1f} | {c['median']:.2f} | {c['unconverged']} of {c['steps'] + 1} |")
    print()
    print("| edit | waist ours (last frame) | waist LBS |")
    print("|---|---|---|")
    for name, r in results.items():
        w = r["waist"]
        fmt = lambda v: "n/a" if v is None else f"{v:.2f}"  # noqa: E731
        print(f"| {name} | {fmt(w['ours'][-1])} | {fmt(w['lbs'][-1])} |")


if __name__ == "__main__":
    main()
