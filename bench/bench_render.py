"""Benchmark of the CPU rasterizer: forward and forward+backward times, evaluations per second per core,
and the brute-force reference renderer of the tests on a small input as the peer (ratio).

    /usr/bin/python3 bench/bench_render.py [--out out/bench_render.json] [--repeats 5] [--threads 2] [--quick]

Scenes are random but shaped like trained ones (statistics of the trained scenes in ../shared/data):
Gaussians on surfaces (the shells of a few overlapping spheres and a back wall, so the view is
filled and pixels see a few surfaces), largest axis lognormal with median 0.024 R * sqrt(45k / N)
(R: the scene radius; trained scenes with more Gaussians have smaller ones), strongly anisotropic
(log-scale spread ~2.8 between the longest and shortest axes), opacities sigmoid(N(0.6, 2)), SH degree 3.
Times are medians of `repeats` runs of whole calls through the Python API (workspace and output arrays
reused, as in an optimiser loop). The machine is shared, so medians are reported with the spread, the process CPU time
and the load average. With other work on the cores, OMP_WAIT_POLICY=passive (threads sleep at barriers
instead of spinning) is markedly faster for 2 threads.
"""

import argparse
import json
import os
import pathlib
import platform
import sys
import time

import numpy as np

ROOT = pathlib.Path(__file__).resolve().parents[1]
sys.path[:0] = [str(ROOT / "addon"), str(ROOT / "tests")]

import arap_gs  # noqa: E402
import render_reference as ref  # noqa: E402


def trained_like_scene(n, seed=0, sh_degree=3):
    """A scene dict of n Gaussians on surfaces around the origin (radius ~1), see the module docstring."""
    rng = np.random.default_rng(seed)
    spheres = [((0.0, 0.0, 0.0), 0.8), ((-0.6, 0.3, 0.4), 0.45), ((0.55, -0.35, 0.3), 0.5), ((0.2, 0.5, -0.5), 0.4)]
    n_wall = n // 4
    n_sph = n - n_wall
    which = rng.integers(0, len(spheres), n_sph)
    dirs = rng.normal(size=(n_sph, 3))
    dirs /= np.linalg.norm(dirs, axis=1, keepdims=True)
    centres = np.array([c for c, _ in spheres])[which]
    radii = np.array([r for _, r in spheres])[which]
    on_spheres = centres + dirs * radii[:, None] * (1 + 0.01 * rng.normal(size=(n_sph, 1)))
    wall = np.column_stack([rng.uniform(-1.6, 1.6, n_wall), rng.uniform(-1.6, 1.6, n_wall),
                            1.2 + 0.01 * rng.normal(size=n_wall)])
    means = np.vstack([on_spheres, wall])
    largest = np.log(0.024 * np.sqrt(45_000 / n)) + 0.9 * rng.normal(size=n)
    log_scales = np.column_stack([largest, largest - rng.uniform(0, 1.0, n), largest - rng.uniform(2.0, 3.6, n)])
    m = (sh_degree + 1) ** 2 - 1
    return {
        "means": means,
        "log_scales": log_scales,
        "rotations": rng.normal(size=(n, 4)),
        "opacity": rng.normal(0.6, 2.0, n),
        "f_dc": rng.normal(0.2, 0.7, (n, 3)),
        "f_rest": rng.normal(0, 0.1, (n, 3 * m)),
        "sh_degree": sh_degree,
    }


def bench_camera(size):
    """Looks at the scene from z = -3.2 (the spheres and the wall fill the view)."""
    return ref.look_at((0.15, -0.1, -3.2), (0, 0, 0), (0, -1, 0), size, size, 50)


def time_calls(fn, repeats):
    """Wall-clock and process CPU seconds (all threads) per call. On a shared machine the CPU time is
    the steadier measure of the work; wall time is what a user waits."""
    wall, cpu = [], []
    for _ in range(repeats):
        c0, t0 = time.process_time(), time.perf_counter()
        fn()
        wall.append(time.perf_counter() - t0)
        cpu.append(time.process_time() - c0)
    return {"median_s": float(np.median(wall)), "min_s": float(np.min(wall)), "max_s": float(np.max(wall)),
            "cpu_median_s": float(np.median(cpu)), "runs": len(wall)}


def bench_case(scene, n, size, threads, repeats):
    cam = bench_camera(size).to_camera(arap_gs)
    renderer = arap_gs.Renderer()
    v_rgb = np.random.default_rng(1).normal(size=(size, size, 3)).astype(np.float32)
    images = renderer.render(scene, cam, threads=threads)  # first call allocates the workspace
    grads = renderer.backward(v_rgb)
    forward = time_calls(lambda: renderer.render(scene, cam, threads=threads, out=images), repeats)
    stats_f = renderer.stats
    seconds_f = dict(stats_f["seconds"])
    cpu_f = dict(stats_f["cpu_seconds"])

    def both():
        renderer.render(scene, cam, threads=threads, out=images)
        renderer.backward(v_rgb, out=grads)

    forward_backward = time_calls(both, repeats)
    stats = renderer.stats
    alpha = renderer.render(scene, cam, threads=threads)["alpha"]
    return {
        "gaussians": n, "width": size, "height": size, "threads": threads,
        "forward": forward, "forward_backward": forward_backward,
        "visible": stats["visible"], "tile_entries": stats["tile_entries"],
        "evaluations_forward": stats["evaluations"], "evaluations_backward": stats["backward_evaluations"],
        "tile_evaluations_graphdeco": stats["tile_evaluations"],
        "stage_seconds_forward": seconds_f, "stage_seconds_backward": {
            k: stats["seconds"][k] for k in ("blend_backward", "project_backward")},
        "stage_cpu_seconds_forward": cpu_f, "stage_cpu_seconds_backward": {
            k: stats["cpu_seconds"][k] for k in ("blend_backward", "project_backward")},
        # per core = per CPU second of the process (the steady measure on a shared machine)
        "forward_evaluations_per_cpu_s": stats_f["evaluations"] / forward["cpu_median_s"],
        "forward_blend_evaluations_per_cpu_s": stats_f["evaluations"] / cpu_f["blend"],
        "backward_blend_evaluations_per_cpu_s": stats["backward_evaluations"] / stats["cpu_seconds"]["blend_backward"],
        "mean_alpha": float(alpha.mean()),
        "evaluations_per_pixel": stats_f["evaluations"] / (size * size),
    }


def bench_peer(repeats):
    """The tests' float64 numpy reference renderer and the rasterizer on the same small input, both on
    one thread (the reference is single-threaded numpy)."""
    threads = 1
    d = ref.rounded(trained_like_scene(3000, seed=7))
    scene = ref.to_scene(arap_gs, d)
    cam = bench_camera(96)
    native_cam = cam.to_camera(arap_gs)
    renderer = arap_gs.Renderer()
    renderer.render(scene, native_cam, threads=threads)
    native = time_calls(lambda: renderer.render(scene, native_cam, threads=threads), max(repeats, 5))
    reference = time_calls(lambda: ref.render(d, cam), max(1, repeats // 2))
    diff = float(np.abs(renderer.render(scene, native_cam, threads=threads)["rgb"] - ref.render(d, cam)["rgb"]).max())
    return {"gaussians": 3000, "width": 96, "height": 96, "threads": threads, "native_forward": native,
            "reference_forward": reference, "speedup": reference["median_s"] / native["median_s"],
            "max_abs_difference": diff}


def load_average():
    try:
        return list(os.getloadavg())
    except OSError:
        return None


def main(argv=None):
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--out", default=str(ROOT / "out" / "bench_render.json"))
    parser.add_argument("--repeats", type=int, default=5)
    parser.add_argument("--threads", type=int, default=2)
    parser.add_argument("--quick", action="store_true", help="100k at 512x512 only")
    args = parser.parse_args(argv)
    counts = [100_000] if args.quick else [100_000, 500_000]
    sizes = [512] if args.quick else [512, 1024]
    result = {
        "benchmark": "render", "machine": {"cpus": os.cpu_count(), "load_average_before": load_average(),
                                           "python": platform.python_version(),
                                           "OMP_WAIT_POLICY": os.environ.get("OMP_WAIT_POLICY")},
        "threads": args.threads, "repeats": args.repeats, "cases": [],
    }
    for n in counts:
        scene = ref.to_scene(arap_gs, trained_like_scene(n))
        for size in sizes:
            case = bench_case(scene, n, size, args.threads, args.repeats)
            result["cases"].append(case)
            print(f"{n:>7} Gaussians {size}x{size}: forward {case['forward']['median_s'] * 1e3:7.1f} ms, "
                  f"forward+backward {case['forward_backward']['median_s'] * 1e3:7.1f} ms "
                  f"(CPU {case['forward']['cpu_median_s'] * 1e3:.0f} / {case['forward_backward']['cpu_median_s'] * 1e3:.0f} ms), "
                  f"{case['evaluations_per_pixel']:.0f} evaluations/pixel, "
                  f"blend {case['forward_blend_evaluations_per_cpu_s'] / 1e9:.2f}e9 (fwd) "
                  f"{case['backward_blend_evaluations_per_cpu_s'] / 1e9:.2f}e9 (bwd) evaluations per CPU second",
                  flush=True)
    result["peer"] = bench_peer(args.repeats)
    result["machine"]["load_average_after"] = load_average()
    print(f"peer: reference {result['peer']['reference_forward']['median_s'] * 1e3:.0f} ms, "
          f"rasterizer {result['peer']['native_forward']['median_s'] * 1e3:.2f} ms, "
          f"ratio {result['peer']['speedup']:.0f}x")
    out = pathlib.Path(args.out)
    out.parent.mkdir(parents=True, exist_ok=True)
    tmp = out.with_suffix(out.suffix + ".tmp")
    tmp.write_text(json.dumps(result, indent=2))
    os.replace(tmp, out)
    print(f"wrote {out}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
