"""Animation benchmark: frames per second of a bake here and on a Dask cluster of 1 and 2 workers on this
machine, and how fast a baked frame reads back for playback (against reading the same frame as PLY).

    /usr/bin/python3 bench/bench_animate.py [--out bench/results/animate.json] [--count 200000]
                                            [--frames 24] [--repeats 3] [--read-count 1000000] [--quick]

Every figure is a median over ``--repeats`` runs; the three ways of baking take turns, run by run, so
that other load on the machine falls on each alike. Bakes: the head-on-neck sample (SH degree 3) with
the project's default edit parameters (16384 nodes, 16 iterations), an anchor and a drag handle that
turns a little more every frame. ``first_run_s`` counts the precompute (and, on a cluster, each
worker loading the scene); the median is over the runs after it, when the workers hold the scene.
The cluster is a real scheduler and real worker processes on 127.0.0.1 (tests/dask_local.py).
Reads: one frame of ``--read-count`` moved Gaussians from the bake cache (a reused buffer, the
playback case, and a fresh one), against ``load_splats`` of the same frame written by ``animate``
as PLY (the numbered-PLY-sequence playback peers use); the files are in the page cache (warm reads:
what a second pass over the timeline sees).
"""

import argparse
import os
import shutil
import statistics
import sys
import tempfile
import time

from common import ROOT, median_seconds, write_results

sys.path.insert(0, os.path.join(ROOT, "tests"))

import arap_gs  # noqa: E402  (path set by common)
from arap_gs.animation import BakeCache, Track, animate, bake, scene_sha256  # noqa: E402
from arap_gs.samples import head_on_neck  # noqa: E402
from dask_local import LocalDaskCluster  # noqa: E402


def turn_recipe(frame, nodes, iterations):
    return {"nodes": nodes, "iterations": iterations, "handles": [
        {"kind": "anchor", "center": [0.0, 0.05, 0.0], "radius": 0.2},
        {"kind": "drag", "center": [0.0, 0.9, 0.0], "radius": 0.38, "translate": [0.0, 0.002 * frame, -0.003 * frame],
         "rotate": {"axis": [1.0, 0.0, 0.0], "degrees": -1.5 * frame}}]}


def make_track(scene, frames, nodes, iterations):
    return Track.from_recipes({f: turn_recipe(f, nodes, iterations) for f in range(1, frames + 1)},
                              scene_sha256(scene), scene.count)


def time_bake(scene_path, track, folder, scheduler=None):
    """(seconds of the whole bake, seconds of its precompute here: None on a cluster)."""
    t0 = time.perf_counter()
    report = bake(scene_path, track, folder, scheduler=scheduler)
    seconds = time.perf_counter() - t0
    assert len(report["frames"]) == len(track.frames)
    shutil.rmtree(folder)
    return seconds, report.get("precompute_s")


def summary(runs, frames):
    """The first run and the median of the runs after it. Here every run loads the scene and
    precomputes (``precompute_s``); a cluster's workers do that in the first run only and keep it."""
    seconds = [s for s, _ in runs]
    steady = statistics.median(seconds[1:])
    out = {"first_run_s": seconds[0], "median_s": steady, "runs_s": seconds, "frames": frames,
           "frames_per_s": frames / steady, "first_run_frames_per_s": frames / seconds[0]}
    if runs[0][1] is not None:
        out["precompute_s"] = statistics.median(p for _, p in runs)
        out["frames_per_s_without_precompute"] = frames / (steady - out["precompute_s"])
    return out


def bench_bakes(args, work):
    """Here, on 1 worker (both cores: its OpenMP threads) and on 2 workers (one core each), the runs
    interleaved (here, 1, 2, here, 1, 2, ...) so that the machine's other load falls on all alike."""
    scene = head_on_neck(args.count, seed=0)
    scene_path = os.path.join(work, "rest.ply")
    arap_gs.save_ply(scene, scene_path)
    track = make_track(scene, args.frames, args.nodes, args.iterations)
    results = {"count": scene.count, "sh_degree": scene.sh_degree, "frames": args.frames, "nodes": args.nodes,
               "iterations": args.iterations, "order": "interleaved"}
    runs = {"here": [], "dask_1_workers": [], "dask_2_workers": []}
    with LocalDaskCluster(workers=1, omp_threads=2, timeout=120) as one, \
            LocalDaskCluster(workers=2, omp_threads=1, timeout=120) as two:
        for i in range(args.repeats + 1):
            runs["here"].append(time_bake(scene_path, track, os.path.join(work, f"here_{i}")))
            runs["dask_1_workers"].append(time_bake(scene_path, track, os.path.join(work, f"one_{i}"), one.address))
            runs["dask_2_workers"].append(time_bake(scene_path, track, os.path.join(work, f"two_{i}"), two.address))
    for name, seconds in runs.items():
        results[name] = summary(seconds, args.frames)
    results["dask_1_workers"]["omp_threads_per_worker"] = 2
    results["dask_2_workers"]["omp_threads_per_worker"] = 1
    for workers in (1, 2):
        r = results[f"dask_{workers}_workers"]
        r["ratio_to_here"] = r["frames_per_s"] / results["here"]["frames_per_s"]
    results["load_average_after"] = os.getloadavg()
    return results


def bench_read(args, work):
    """One frame of read_count moved Gaussians at SH degree 3: the bake cache against its PLY."""
    scene = head_on_neck(args.read_count, seed=1)
    track = make_track(scene, 1, 4096, 2)
    folder = os.path.join(work, "bake_read")
    bake(scene, track, folder)
    cache = BakeCache(folder)
    assert len(cache.rows) == scene.count  # no region: every Gaussian is a moved row
    frame_bytes = os.path.getsize(os.path.join(folder, "frame_0000001.bin"))
    buffer = cache.read_frame(1)
    reused, reused_all, _ = median_seconds(lambda: cache.read_frame(1, buffer), args.read_repeats)
    fresh, fresh_all, _ = median_seconds(lambda: cache.read_frame(1), args.read_repeats)
    rest = scene.copy()
    apply, _, _ = median_seconds(lambda: cache.apply_frame(1, rest, buffer), args.read_repeats)
    ply_folder = os.path.join(work, "ply")
    os.makedirs(ply_folder)
    animate(scene, track, os.path.join(ply_folder, "f_####.ply"))
    ply_path = os.path.join(ply_folder, "f_0001.ply")
    ply, ply_all, _ = median_seconds(lambda: arap_gs.load_splats(ply_path), args.read_repeats)
    return {"count": scene.count, "sh_degree": scene.sh_degree, "moved_rows": int(len(cache.rows)),
            "frame_file_bytes": frame_bytes, "ply_bytes": os.path.getsize(ply_path),
            "read_frame_reused_buffer_s": reused, "read_frame_reused_buffer_runs_s": reused_all,
            "read_frame_new_buffer_s": fresh, "read_frame_new_buffer_runs_s": fresh_all,
            "read_frame_reused_GB_per_s": frame_bytes / reused / 1e9,
            "apply_frame_to_scene_s": apply,
            "peer_load_ply_s": ply, "peer_load_ply_runs_s": ply_all, "ratio_peer_over_read": ply / reused,
            "page_cache": "warm"}


def main():
    p = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    p.add_argument("--out", default=os.path.join(ROOT, "bench", "results", "animate.json"))
    p.add_argument("--count", type=int, default=200000)
    p.add_argument("--frames", type=int, default=24)
    p.add_argument("--nodes", type=int, default=16384)
    p.add_argument("--iterations", type=int, default=16)
    p.add_argument("--repeats", type=int, default=5)
    p.add_argument("--read-count", type=int, default=1000000)
    p.add_argument("--read-repeats", type=int, default=7)
    p.add_argument("--quick", action="store_true", help="a small smoke run")
    args = p.parse_args()
    if args.quick:
        args.count, args.frames, args.nodes, args.repeats, args.read_count, args.read_repeats = 5000, 4, 500, 2, 20000, 2
    work = tempfile.mkdtemp(prefix="arapgs-bench-animate-")
    try:
        cases = {"bakes": bench_bakes(args, work), "read": bench_read(args, work)}
    finally:
        shutil.rmtree(work, ignore_errors=True)
    write_results(args.out, "animate", cases, {"quick": args.quick})
    print(f"wrote {args.out}")


if __name__ == "__main__":
    main()
