"""Before/after figure of one refined edit (docs/images/refine_before_after.png) and its numbers.

    /usr/bin/python3 bench/refine_figure.py [--iterations 1000] [--prior esrgan] [--out-json FILE]

The shared donut (a trained scene) is stretched by 50 % along x with rigid interpolation (the same
edit as bench/bench_refine.py), then refined from the bare .ply: 16 orbit views around the edit,
supervision = renders of the original scene. The figure shows, from a view between two training
views, the original, the deformed scene and the refined scene, and a close-up of each; the JSON
gives the masked PSNR against the supervision before and after and the run's timings.
"""

import argparse
import json
import os
import sys
import time

import numpy as np

from bench_refine import DONUT, STRETCH, UP, VIEWS
from common import ROOT

import arap_gs  # noqa: E402  (path set by common)


def view_between_training_views(deformed, original, size):
    """An orbit camera half-way (in azimuth) between two of the training views."""
    ring = arap_gs.orbit_around_edit(deformed, original, count=2 * VIEWS, size=size, up=UP)
    return ring[1]


def panel(images, gap=4, colour=1.0):
    h = max(im.shape[0] for im in images)
    parts = []
    for im in images:
        parts.append(im)
        parts.append(np.full((h, gap, 3), colour, np.float32))
    return np.concatenate(parts[:-1], axis=1)


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--iterations", type=int, default=1000)
    ap.add_argument("--prior", default="esrgan")
    ap.add_argument("--size", type=int, default=256, help="training view size")
    ap.add_argument("--threads", type=int, default=0)
    ap.add_argument("--prior-resolution", default="full", choices=("full", "reduced"))
    ap.add_argument("--image", default=os.path.join(ROOT, "docs", "images", "refine_before_after.png"))
    ap.add_argument("--out-json", default=os.path.join(ROOT, "bench", "results", "refine_figure.json"))
    args = ap.parse_args()

    original = arap_gs.load_ply(DONUT)
    deformed, _ = arap_gs.deform(original, STRETCH)
    cams = arap_gs.orbit_around_edit(deformed, original, count=VIEWS, size=args.size, up=UP)
    t0 = time.perf_counter()
    refined, report = arap_gs.refine(deformed, original, cams, prior=args.prior, iterations=args.iterations,
                                     threads=args.threads, prior_resolution=args.prior_resolution)
    wall = time.perf_counter() - t0
    print(f"refined {report['optimised_gaussians']} Gaussians in {wall:.0f} s", file=sys.stderr)

    view = view_between_training_views(deformed, original, 384)
    renders = [np.clip(arap_gs.render(s, view, background=(1, 1, 1))["rgb"], 0, 1)
               for s in (original, deformed, refined)]
    h, w = renders[0].shape[:2]
    # Close-ups (2x) of the same half-size window in each, centred on the deformed object.
    ys, xs = np.nonzero(arap_gs.render(deformed, view)["alpha"] > 0.5)
    cy = int(np.clip(ys.mean(), h // 4, h - h // 4)) if len(ys) else h // 2
    cx = int(np.clip(xs.mean(), w // 4, w - w // 4)) if len(xs) else w // 2
    crop = (slice(cy - h // 4, cy - h // 4 + h // 2), slice(cx - w // 4, cx - w // 4 + w // 2))
    top = panel(renders)
    bottom = panel([np.repeat(np.repeat(r[crop], 2, axis=0), 2, axis=1) for r in renders])
    figure = np.concatenate([top, np.ones((4, top.shape[1], 3), np.float32), bottom], axis=0)
    arap_gs.write_image(figure, args.image)

    evaluations = report["evaluations"]
    result = {"scene": "shared/data/donut/donut.ply", "recipe": STRETCH, "prior": args.prior,
              "prior_resolution": args.prior_resolution,
              "iterations": report["iterations_run"], "views": VIEWS, "size": args.size,
              "optimised_gaussians": report["optimised_gaussians"], "wall_s": wall,
              "psnr_masked_before": evaluations[0]["psnr_masked"], "psnr_masked_after": evaluations[-1]["psnr_masked"],
              "psnr_unmasked_before": evaluations[0]["psnr_unmasked"],
              "psnr_unmasked_after": evaluations[-1]["psnr_unmasked"],
              "seconds": report["seconds"], "image": os.path.relpath(args.image, ROOT)}
    os.makedirs(os.path.dirname(args.out_json), exist_ok=True)
    with open(args.out_json, "w") as f:
        json.dump(result, f, indent=2)
    print(json.dumps({k: v for k, v in result.items() if k not in ("seconds", "recipe")}, indent=2))


if __name__ == "__main__":
    main()
