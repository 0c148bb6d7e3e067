"""Refinement benchmark: seconds per iteration and for 1000 iterations, at 256x256 and 512x512,
with the ESRGAN prior and without (prior 'none'), on a real trained scene.

    /usr/bin/python3 bench/bench_refine.py [--out bench/results/refine.json] [--repeats 3]
                                           [--iterations 60] [--threads 1] [--full] [--quick]

Scene: the shared donut (45,624 Gaussians, a trained Mip-Splatting object) stretched by 50 % with
rigid interpolation; the 41k Gaussians that move are the masked region. 16 orbit views around the
edit, supervision = renders of the original. Each case runs `iterations` iterations `repeats`
times: seconds per iteration = the loop's time / iterations (dataset updates every 10 iterations
included); the 1000-iteration figure = the fixed costs of a run (I_gt renders, masks, culling, the
initial update of every view, the PSNR evaluations) + 1000 x that. `--full` also runs one real
1000-iteration refinement at 256x256 with the prior.

Peers, measured in the same run (ratio = peer seconds / ARAP-GS seconds, above 1: ARAP-GS faster):
  python_loop  the same training step written in Python (bench/refine_python_peer.py: PyTorch's
               Adam and SSIM, arap_gs.Renderer forward/backward through numpy), same views and rects;
  rasterizer   the rasterizer's own forward + backward of the same views' rects (the floor of any
               loop built on it).
"""

import argparse
import json
import os
import statistics
import subprocess
import sys
import tempfile
import time

import numpy as np

from common import ROOT, write_results

import arap_gs  # noqa: E402  (path set by common)

DATA = os.path.join(os.path.dirname(ROOT), "shared", "data")
DONUT = os.path.join(DATA, "donut", "donut.ply")
STRETCH = {"nodes": 4096, "k": 16, "interpolation": "rigid",
           "handles": [{"kind": "anchor", "center": [-0.1, 0.0, 0.04], "radius": 0.05},
                       {"kind": "drag", "center": [0.1, 0.0, 0.04], "radius": 0.05, "translate": [0.1, 0.0, 0.0]}]}
UP = (0.0, 0.0, 1.0)
VIEWS = 16


def one_run(original, deformed, cams, prior, iterations, threads, keep_images=False):
    t0 = time.perf_counter()
    _, report = arap_gs.refine(deformed, original, cams, prior=prior, iterations=iterations, threads=threads,
                               keep_images=keep_images)
    wall = time.perf_counter() - t0
    sec = report["seconds"]
    per_iteration = sec["optimise"] / report["iterations_run"]
    fixed = wall - sec["optimise"]
    return {"wall_s": wall, "s_per_iteration": per_iteration, "fixed_s": fixed,
            "estimated_1000_iterations_s": fixed + 1000 * per_iteration,
            "train_step_s": (sec["render_and_loss"] + sec["backward"] + sec["adam"]) / report["iterations_run"],
            "update_s": sec.get("dataset_update", 0.0) / max(1, report["updates"]),
            "psnr_masked": [e["psnr_masked"] for e in report["evaluations"]],
            "optimised_gaussians": report["optimised_gaussians"], "threads": report["threads"],
            "stages_s": sec}, report


def rasterizer_floor(deformed, cams, rects, threads, repeats=3):
    """Median over views of the rasterizer's forward + backward of that view's rect."""
    renderer = arap_gs.Renderer()
    times = []
    for _ in range(repeats):
        for cam, rect in zip(cams, rects):
            if rect[2] <= rect[0]:
                continue
            t0 = time.perf_counter()
            out = renderer.render(deformed, cam, rect=rect, threads=threads)
            renderer.backward(np.ones_like(out["rgb"]))
            times.append(time.perf_counter() - t0)
    return statistics.median(times)


def python_peer(paths, size, rects, extent, threads, iterations):
    with tempfile.NamedTemporaryFile("w", suffix=".json", delete=False) as f:
        json.dump({"original": paths[0], "deformed": paths[1], "size": size, "views": VIEWS, "up": UP,
                   "iterations": iterations, "threads": threads, "rects": rects, "scene_extent": extent}, f)
    try:
        out = subprocess.run([sys.executable, os.path.join(ROOT, "bench", "refine_python_peer.py"), f.name],
                             check=True, capture_output=True, text=True)
        return json.loads(out.stdout.strip().splitlines()[-1])
    finally:
        os.unlink(f.name)


def bench_case(original, deformed, paths, size, prior, args):
    cams = arap_gs.orbit_around_edit(deformed, original, count=VIEWS, size=size, up=UP)
    runs, peer_runs, floors = [], [], []
    rects, extent = None, None
    for r in range(args.repeats):
        run, report = one_run(original, deformed, cams, prior, args.iterations, args.threads, keep_images=r == 0)
        runs.append(run)
        if r == 0:
            rects = [list(v["rect"]) for v in report["images"]]
            extent = report["scene_extent"]
        floors.append(rasterizer_floor(deformed, cams, rects, args.threads))
        if prior == "none":  # the peer has no dataset update: compare it with the loop without the prior
            peer_runs.append(python_peer(paths, size, rects, extent, args.threads, min(args.iterations, 40)))
    med = lambda key, rs=runs: statistics.median(x[key] for x in rs)  # noqa: E731
    case = {"size": size, "prior": prior, "views": VIEWS, "iterations": args.iterations,
            "repeats": args.repeats, "threads": runs[0]["threads"],
            "optimised_gaussians": runs[0]["optimised_gaussians"],
            "median_s_per_iteration": med("s_per_iteration"), "median_train_step_s": med("train_step_s"),
            "median_update_s": med("update_s"), "median_fixed_s": med("fixed_s"),
            "median_estimated_1000_iterations_s": med("estimated_1000_iterations_s"),
            "rasterizer_fwd_bwd_s": statistics.median(floors),
            "ratio_rasterizer_floor": statistics.median(floors) / med("train_step_s"),
            "psnr_masked_first_run": runs[0]["psnr_masked"], "runs": runs}
    if peer_runs:
        peer = statistics.median(p["seconds_per_iteration"] for p in peer_runs)
        case["python_loop_peer_s_per_iteration"] = peer
        case["ratio_python_loop"] = peer / med("train_step_s")
    return case


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--out", default=os.path.join(ROOT, "bench", "results", "refine.json"))
    ap.add_argument("--repeats", type=int, default=3)
    ap.add_argument("--iterations", type=int, default=60)
    ap.add_argument("--threads", type=int, default=1)
    ap.add_argument("--full", action="store_true", help="also one real 1000-iteration run at 256x256")
    ap.add_argument("--quick", action="store_true", help="256x256 only, 1 repeat, 30 iterations")
    args = ap.parse_args()
    if args.quick:
        args.repeats, args.iterations = 1, 30
    original = arap_gs.load_ply(DONUT)
    deformed, _ = arap_gs.deform(original, STRETCH)
    tmp = tempfile.mkdtemp(prefix="arapgs-bench-refine-")
    paths = (os.path.join(tmp, "original.ply"), os.path.join(tmp, "deformed.ply"))
    arap_gs.save_ply(original, paths[0])
    arap_gs.save_ply(deformed, paths[1])
    cases = []
    for size in ((256,) if args.quick else (256, 512)):
        for prior in ("esrgan", "none"):
            cases.append(bench_case(original, deformed, paths, size, prior, args))
            c = cases[-1]
            print(f"{size}px {prior:6s}: {c['median_s_per_iteration']:.3f} s/it, 1000 it ~ "
                  f"{c['median_estimated_1000_iterations_s']:.0f} s (fixed {c['median_fixed_s']:.1f} s)",
                  file=sys.stderr)
    extra = {"scene": {"file": "shared/data/donut/donut.ply", "gaussians": original.count, "recipe": STRETCH},
             "threads": args.threads}
    if args.full:
        cams = arap_gs.orbit_around_edit(deformed, original, count=VIEWS, size=256, up=UP)
        run, report = one_run(original, deformed, cams, "esrgan", 1000, args.threads)
        extra["full_1000_iterations_256"] = {"wall_s": run["wall_s"], "s_per_iteration": run["s_per_iteration"],
                                             "psnr_masked": run["psnr_masked"], "stages_s": run["stages_s"]}
        print(f"1000 iterations at 256px with the prior: {run['wall_s']:.0f} s", file=sys.stderr)
    write_results(args.out, "refine", cases, extra)


if __name__ == "__main__":
    main()
