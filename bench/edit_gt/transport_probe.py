"""How close is the unedited scene, carried through the solved deformation, to the truth? The ceiling
of a `transport` supervision for stage 2 (issue: the original scene's colour at the point the edit
moved there), measured before building one.

    /usr/bin/python3 bench/edit_gt/transport_probe.py [--edits bend,stretch,twist] [--modes rigid,adaptive]

For each held-out view of the deformed splat (render with depth): every pixel the moved part covers
is back-projected to a world point x', taken back through the inverse of the local linear map of the
deformed Gaussian nearest to it (A = M' M^-1, M = R S of the Gaussian before and after the edit) to
x in the unedited scene, with the viewing direction carried back the same way; then looked up
(bilinear) in the unedited fit's renders from the 48 training cameras: of those that see x (their
depth there within 0.02 of x's), the one whose direction to x is closest to the carried-back one.
Pixels nothing maps back to keep the render. The transported images are measured against the truth
as stage 1 is (measure.py). Uses run.py's cached scene, fit and truths. JSON:
bench/results/edit_gt_transport_probe.json.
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

import arap_gs  # noqa: E402
import edits  # noqa: E402
import measure  # noqa: E402
import scene_data  # noqa: E402
import scene_fit  # noqa: E402
from run import FULL  # noqa: E402
from truth import ground_truth  # noqa: E402

DEPTH_TOLERANCE = 0.02  # scene units: the occlusion test (the figure is 2.1 tall)


def rotation_matrices(q):
    q = np.asarray(q, np.float64)
    q = q / np.linalg.norm(q, axis=1, keepdims=True)
    w, x, y, z = q.T
    return np.stack([1 - 2 * (y * y + z * z), 2 * (x * y - w * z), 2 * (x * z + w * y),
                     2 * (x * y + w * z), 1 - 2 * (x * x + z * z), 2 * (y * z - w * x),
                     2 * (x * z - w * y), 2 * (y * z + w * x), 1 - 2 * (x * x + y * y)], 1).reshape(-1, 3, 3)


def inverse_local_maps(rest, deformed):
    """Each Gaussian's (M' M^-1)^-1 = M M'^-1, M = R S: deformed frame -> rest frame."""
    def frames(s):
        return rotation_matrices(s.rotations) * np.exp(s.log_scales.astype(np.float64))[:, None, :]
    return frames(rest) @ np.linalg.inv(frames(deformed))


def back_project(cam, depth, pixels):
    ys, xs = pixels
    z = depth[ys, xs].astype(np.float64)
    x_cam = np.stack([(xs + 0.5 - cam.cx) / cam.fx * z, (ys + 0.5 - cam.cy) / cam.fy * z, z], 1)
    return (x_cam - np.asarray(cam.t_wc)) @ np.asarray(cam.R_wc)


def bilinear(image, u, v):
    h, w = image.shape[:2]
    fu, fv = u - 0.5, v - 0.5
    u0 = np.clip(np.floor(fu).astype(int), 0, w - 2)
    v0 = np.clip(np.floor(fv).astype(int), 0, h - 2)
    a, b = np.clip(fu - u0, 0, 1)[:, None], np.clip(fv - v0, 0, 1)[:, None]
    return ((image[v0, u0] * (1 - a) + image[v0, u0 + 1] * a) * (1 - b) +
            (image[v0 + 1, u0] * (1 - a) + image[v0 + 1, u0 + 1] * a) * b)


def transported(cam, deformed, rest, back_maps, moved, sources):
    """(transported image, fraction of the moved part's pixels that found a source)."""
    r = arap_gs.render(deformed, cam, depth=True)
    out = np.clip(r["rgb"], 0, 1)
    ys, xs = np.nonzero((r["alpha"] > 0.5) & (r["depth"] > 0))
    x_new = back_project(cam, r["depth"], (ys, xs))
    nearest = arap_gs.knn(deformed.means.astype(np.float32), x_new.astype(np.float32), 1)[0][:, 0]
    keep = moved[nearest]
    ys, xs, x_new, g = ys[keep], xs[keep], x_new[keep], nearest[keep]
    x = rest.means[g] + np.einsum("nij,nj->ni", back_maps[g], x_new - deformed.means[g])
    direction = np.einsum("nij,nj->ni", back_maps[g], x_new - np.asarray(cam.center))
    direction /= np.linalg.norm(direction, axis=1, keepdims=True)
    best, colour = np.full(len(x), -2.0), np.zeros((len(x), 3))
    for src, (rgb, depth) in sources:
        u, v, z = src.project(x).T
        inside = (u >= 0) & (u < src.width) & (v >= 0) & (v < src.height) & (z > 0)
        ui, vi = np.clip(u.astype(int), 0, src.width - 1), np.clip(v.astype(int), 0, src.height - 1)
        seen = inside & (np.abs(depth[vi, ui] - z) < DEPTH_TOLERANCE)
        to_x = x - np.asarray(src.center)
        score = np.einsum("ni,ni->n", to_x / np.linalg.norm(to_x, axis=1, keepdims=True), direction)
        take = seen & (score > best)
        best[take] = score[take]
        colour[take] = bilinear(rgb, u[take], v[take])
    found = best > 0.5  # within 60 degrees of the carried-back direction
    out[ys[found], xs[found]] = colour[found]
    return out, float(found.mean()) if len(found) else 0.0


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--edits", default="bend,stretch,twist")
    ap.add_argument("--modes", default="rigid,adaptive")
    ap.add_argument("--out", default=os.path.join(ROOT, "bench", "results", "edit_gt_transport_probe.json"))
    args = ap.parse_args()
    cfg = FULL
    scene = scene_data.build(cfg["size"], cfg["azimuths"], cfg["held_out"], cfg["samples"])
    fit, fit_rec = scene_fit.fitted(scene, cfg["gaussians"], cfg["fit_iterations"], 0, print)
    held = scene["held_cameras"]
    t0 = time.perf_counter()
    sources = []
    for cam in scene["train_cameras"]:
        r = arap_gs.render(fit, cam, depth=True)
        sources.append((cam, (np.clip(r["rgb"], 0, 1), r["depth"])))
    source_s = time.perf_counter() - t0
    cases = {}
    for name in args.edits.split(","):
        for mode in args.modes.split(","):
            rec = dict(edits.recipe(name, scene["mesh"], cfg["nodes"]), interpolation=mode)
            deformed, vertices, moved_vertices, _ = edits.apply_edit(fit, scene["mesh"], rec)
            truths, dmasks, omasks = ground_truth(scene, fit_rec["key"], name, vertices, moved_vertices, cfg["samples"])
            masks = measure.region_masks(dmasks, omasks)
            t0 = time.perf_counter()
            back_maps = inverse_local_maps(fit, deformed)
            moved = arap_gs.moved_mask(deformed, fit)
            views = [transported(c, deformed, fit, back_maps, moved, sources) for c in held]
            seconds = time.perf_counter() - t0
            stage1 = measure.compare(measure.renders_of(deformed, held), truths, masks)
            carried = measure.compare([v[0] for v in views], truths, masks)
            cases[f"{name} {mode}"] = {"stage1": stage1, "transported": carried, "seconds": seconds,
                                       "found": float(np.mean([v[1] for v in views]))}
            print(f"{name} {mode}: stage 1 {stage1['psnr_mask']:.2f} dB, transported {carried['psnr_mask']:.2f} dB "
                  f"(grad {carried['grad_ratio_mask']:.2f}, {cases[f'{name} {mode}']['found']:.0%} of the moved "
                  f"pixels found a source, {seconds:.0f} s)", flush=True)
    write_results(args.out, "edit_gt_transport_probe", [], {"depth_tolerance": DEPTH_TOLERANCE, "source_s": source_s,
                                                            "load_average": os.getloadavg(), "cases": cases})


if __name__ == "__main__":
    main()
