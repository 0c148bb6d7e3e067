"""Benchmark: one animation-render frame of the engine alone: 1M Gaussians at 1920 x 1080 against the
same frame at 512 x 512, and against this machine's memory-bandwidth floor for the buffers the render
touches.

    /usr/bin/python3 bench/bench_render_frame.py [--gaussians 1000000] [--repeats 3] [--threads 2]
        [--out bench/results/render_frame.json]

The scene is bench_render.trained_like_scene (SH degree 3), seen from the same point at both sizes
(1920 x 1080 with the 512 x 512 view's vertical field of view). Times are medians of whole
``Renderer.render`` calls (workspace and outputs reused) with the renderer's own stage seconds.

The floor: the bytes a render cannot avoid moving, at the rate numpy's memcpy moves them on this
machine in the same run (a 256 MB float32 buffer copied into a second one, split over ``threads``
threads; bytes read + bytes written per second): the scene's float arrays read once,
each visible Gaussian's 64-byte projected record written once and read once per tile entry's tile
(counted once: a lower bound), the tile lists (4 bytes per entry) written and read, and the output
images (RGB + alpha float32) written.
"""

import argparse
import os
import pathlib
import statistics
import sys
import threading
import time

import numpy as np

ROOT = pathlib.Path(__file__).resolve().parents[1]
sys.path[:0] = [str(ROOT / "addon"), str(ROOT / "tests"), str(ROOT / "bench")]

import arap_gs  # noqa: E402
import render_reference as ref  # noqa: E402
from bench_render import trained_like_scene  # noqa: E402
from json_out import write_json  # noqa: E402

PROJECTED_RECORD_BYTES = 64  # native/render/projected_splat.hpp
TILE_ENTRY_BYTES = 4


def streaming_bandwidth(threads, megabytes=256, repeats=3):
    """Bytes per second (GB/s) numpy moves on ``threads`` threads, each on its part of a float32 buffer:
    (copy: bytes read + bytes written, memcpy of the buffer into a second one; write: filling it)."""
    src = np.ones(megabytes * 2**20 // 4, np.float32)
    dst = np.zeros_like(src)
    pairs = list(zip(np.array_split(src, threads), np.array_split(dst, threads)))

    def timed(work):
        runs = []
        for _ in range(repeats):
            workers = [threading.Thread(target=work, args=pair) for pair in pairs]  # numpy releases the GIL
            t0 = time.perf_counter()
            for w in workers:
                w.start()
            for w in workers:
                w.join()
            runs.append(time.perf_counter() - t0)
        return statistics.median(runs)

    copy_s = timed(lambda a, b: np.copyto(b, a))
    fill_s = timed(lambda a, b: b.fill(0.5))
    return 2 * src.nbytes / copy_s / 1e9, src.nbytes / fill_s / 1e9


def scene_bytes(d):
    return sum(np.asarray(d[k], np.float32).nbytes for k in ("means", "log_scales", "rotations", "opacity",
                                                             "f_dc", "f_rest"))


def frame(renderer, scene, camera, threads, repeats):
    images = renderer.render(scene, camera, threads=threads)
    wall = []
    for _ in range(repeats):
        t0 = time.perf_counter()
        renderer.render(scene, camera, threads=threads, out=images)
        wall.append(time.perf_counter() - t0)
    stats = renderer.stats
    return {"median_s": statistics.median(wall), "all_s": wall, "stage_seconds": dict(stats["seconds"]),
            "visible": stats["visible"], "tile_entries": stats["tile_entries"], "evaluations": stats["evaluations"]}


def floor_seconds(d, case, width, height, copy_gbs):
    read = scene_bytes(d) + case["visible"] * PROJECTED_RECORD_BYTES + case["tile_entries"] * TILE_ENTRY_BYTES
    written = (case["visible"] * PROJECTED_RECORD_BYTES + case["tile_entries"] * TILE_ENTRY_BYTES
               + width * height * 4 * 4)
    return {"bytes_read": read, "bytes_written": written, "seconds": (read + written) / copy_gbs / 1e9}


def main():
    p = argparse.ArgumentParser(prog="bench_render_frame.py")
    p.add_argument("--gaussians", type=int, default=1_000_000)
    p.add_argument("--repeats", type=int, default=3)
    p.add_argument("--threads", type=int, default=2)
    p.add_argument("--out", default=str(ROOT / "bench" / "results" / "render_frame.json"))
    args = p.parse_args()
    load = os.getloadavg()[0]
    d = trained_like_scene(args.gaussians)
    scene = ref.to_scene(arap_gs, d)
    renderer = arap_gs.Renderer()
    sizes = {"1920x1080": (1920, 1080), "512x512": (512, 512)}
    cases = {}
    for name, (w, h) in sizes.items():
        # the 512 x 512 view's 50 degrees kept vertically: the wider frame sees more at the sides
        fov_x = np.degrees(2 * np.arctan(w / h * np.tan(np.radians(25.0))))
        camera = ref.look_at((0.15, -0.1, -3.2), (0, 0, 0), (0, -1, 0), w, h, fov_x).to_camera(arap_gs)
        cases[name] = frame(renderer, scene, camera, args.threads, args.repeats)
    copy_gbs, write_gbs = streaming_bandwidth(args.threads)
    for name, (w, h) in sizes.items():
        cases[name]["floor"] = floor_seconds(d, cases[name], w, h, copy_gbs)
        cases[name]["over_floor"] = cases[name]["median_s"] / cases[name]["floor"]["seconds"]
    result = {"benchmark": "render_frame", "gaussians": args.gaussians, "threads": args.threads,
              "cpu_count": os.cpu_count(), "load_average_1min": [load, os.getloadavg()[0]],
              "streaming_copy_GBps_read_plus_written": copy_gbs, "streaming_write_GBps": write_gbs, "cases": cases,
              "hd_over_512": cases["1920x1080"]["median_s"] / cases["512x512"]["median_s"],
              "pixels_ratio": 1920 * 1080 / 512 ** 2}
    for name, c in cases.items():
        print(f"{name}: {c['median_s'] * 1e3:.0f} ms, stages {c['stage_seconds']}, floor "
              f"{c['floor']['seconds'] * 1e3:.1f} ms ({c['over_floor']:.1f}x)")
    print(f"1920x1080 / 512x512 = {result['hd_over_512']:.2f} ({result['pixels_ratio']:.1f}x the pixels); "
          f"streaming copy {copy_gbs:.1f} GB/s (read + written), write {write_gbs:.1f} GB/s; load {result['load_average_1min']}")
    write_json(args.out, result)


if __name__ == "__main__":
    main()
