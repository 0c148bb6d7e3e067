"""Benchmark of the splat file formats: read and write of 1M Gaussians in each format, with
PlayCanvas splat-transform (the third-party reference reader and writer, Node.js) timed on the
same files in the same run as the peer.

    /usr/bin/python3 bench/bench_formats.py [--out bench/results/formats.json] [--repeats 3] [--count 1000000]

The scene is a real capture with SH degree 3 (../shared/data/fruit_drops, 4,721 Gaussians) tiled
on a grid until it holds --count Gaussians, each copy's attributes jittered a little (see
tiled_scene), so the attribute statistics are a trained scene's and no copy repeats another.
Ours: medians of whole calls through the Python API (arap_gs.load_splats / save_splats), file
to scene and scene to file, page cache warm. splat-transform: it has no in-process API here, so
each of its figures is a CLI run minus the same CLI run with nothing to do in that step:
read = `IN null` minus `tiny.ply null` (Node start-up and module loading), write = `source.ply
OUT` minus `source.ply null` (its reading of the source). It cannot write .splat and cannot read
GLB (it writes GLB: for glTF only its write is timed). Ratio = splat-transform's time / ours.
``--formats gltf,spz v4`` runs some formats only (and writes to --out, which then holds those).
"""

import argparse
import os
import pathlib
import shutil
import subprocess
import sys
import tempfile
import time

import numpy as np

ROOT = pathlib.Path(__file__).resolve().parents[1]
sys.path[:0] = [str(ROOT / "addon"), str(ROOT / "bench")]

import arap_gs  # noqa: E402
from arap_gs.refinement import model_cache_dir  # noqa: E402
from common import median_seconds, write_results  # noqa: E402

DATA = ROOT.parent / "shared" / "data"
# name, file ending, save_splats options, splat-transform output options (None: it cannot write it)
FORMATS = [
    ("ply", ".ply", {}, []),
    ("compressed-ply", ".compressed.ply", {}, []),
    ("splat", ".splat", {}, None),
    ("spz v4", ".spz", {"spz_version": 4}, ["--spz-version", "4"]),
    ("spz v3", ".spz", {"spz_version": 3}, ["--spz-version", "3"]),
    ("sog", ".sog", {}, ["-g", "cpu"]),
    ("gltf", ".glb", {}, []),
]
UNREADABLE_BY_THEM = {"gltf"}  # splat-transform 2.7.1 writes GLB but has no GLB reader


def tiled_scene(source, count, seed=0):
    """``source`` repeated on a grid (spacing 1.5 x its extent) until ``count`` Gaussians, every
    attribute of every copy jittered a little (normal noise, fixed seed: colours 0.02, SH 0.01,
    opacity 0.05, log-scales 0.02, quaternions 0.01), so that the copies are not byte-identical:
    exact copies compress to almost nothing and make codebooks and palettes trivially easy,
    which no real 1M-Gaussian capture is."""
    base = arap_gs.load_ply(source)
    reps = -(-count // len(base))
    side = int(np.ceil(reps ** (1 / 3)))
    extent = np.ptp(base.means, axis=0) * 1.5
    cells = np.stack(np.meshgrid(*[np.arange(side)] * 3, indexing="ij"), -1).reshape(-1, 3)[:reps]
    offsets = np.repeat(cells * extent, len(base), axis=0)[:count]
    rng = np.random.default_rng(seed)

    def tile(a, noise=0.0):
        a = np.tile(np.asarray(a), (reps,) + (1,) * (np.asarray(a).ndim - 1))[:count]
        return (a + rng.normal(0.0, noise, a.shape)).astype(np.float32) if noise else a

    return arap_gs.scene_from_arrays(tile(base.means) + offsets.astype(np.float32), tile(base.f_dc, 0.02),
                                     tile(base.opacity, 0.05), tile(base.log_scales, 0.02),
                                     tile(base.rotations, 0.01), f_rest=tile(base.f_rest, 0.01))


def splat_transform():
    tool = model_cache_dir() / "splat-transform" / "node_modules" / ".bin" / "splat-transform"
    if not tool.exists() or shutil.which("node") is None:
        sys.exit(f"bench_formats: splat-transform or Node.js missing ({tool}); run bash scripts/setup.sh")
    return tool


def cli_seconds(tool, args, repeats, timeout=None):
    """Median seconds of a splat-transform run, or None when one run takes longer than ``timeout``."""
    def run():
        subprocess.run([str(tool), "-q", "-w", *map(str, args)], check=True, capture_output=True, timeout=timeout)
    try:
        return median_seconds(run, repeats)[0]
    except subprocess.TimeoutExpired:
        return None


def main(argv=None):
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--out", default=str(ROOT / "bench" / "results" / "formats.json"))
    p.add_argument("--repeats", type=int, default=3)
    p.add_argument("--count", type=int, default=1_000_000)
    p.add_argument("--formats", help="comma-separated names of FORMATS to run (default: all)")
    p.add_argument("--their-timeout", type=int, default=300,
                   help="seconds splat-transform may take to write SOG before it is stopped (default 300)")
    args = p.parse_args(argv)
    tool = splat_transform()
    work = pathlib.Path(tempfile.mkdtemp(prefix="bench_formats."))
    try:
        scene = tiled_scene(DATA / "fruit_drops" / "fruit_drops_minimal.ply", args.count)
        source = work / "source.ply"
        arap_gs.save_ply(scene, source)
        tiny = work / "tiny.ply"
        arap_gs.save_ply(arap_gs.load_ply(DATA / "lod_tiles" / "lod5_tile_0.ply"), tiny)
        startup = cli_seconds(tool, [tiny, "null"], args.repeats)
        their_source_read = cli_seconds(tool, [source, "null"], args.repeats)
        cases = []
        chosen = None if not args.formats else set(args.formats.split(","))
        for name, ending, options, their_options in FORMATS:
            if chosen is not None and name not in chosen:
                continue
            path = work / ("ours" + ending)
            t_write = median_seconds(lambda: arap_gs.save_splats(scene, path, **options), args.repeats)[0]
            t_read = median_seconds(lambda: arap_gs.load_splats(path), args.repeats)[0]
            case = {"format": name, "count": len(scene), "sh_degree": min(scene.sh_degree, 0 if name == "splat" else 3),
                    "bytes": os.path.getsize(path), "ours_write_s": t_write, "ours_read_s": t_read}
            their_read = None
            if name not in UNREADABLE_BY_THEM:
                their_read = cli_seconds(tool, [path, "null"], args.repeats) - startup
                case["splat_transform_read_s"] = their_read
                case["read_ratio"] = their_read / t_read
            if their_options is not None:
                theirs = work / ("theirs" + ending)
                # Its SOG writer runs k-means on the CPU here (-g cpu): one run, with a time limit.
                slow = name == "sog"
                their = cli_seconds(tool, [*their_options, source, theirs], 1 if slow else args.repeats,
                                    timeout=args.their_timeout if slow else None)
                if their is None:
                    case["splat_transform_write_s"] = f"> {args.their_timeout} s (stopped)"
                    case["write_ratio"] = f"> {(args.their_timeout - their_source_read) / t_write:.0f}"
                else:
                    their_write = their - their_source_read
                    case["splat_transform_write_s"] = their_write
                    case["write_ratio"] = their_write / t_write
                    case["splat_transform_bytes"] = os.path.getsize(theirs)
            cases.append(case)
            print(f"{name:15s} write {t_write:6.3f} s  read {t_read:6.3f} s  | splat-transform read "
                  + (f"{their_read:6.3f} s" if their_read is not None else "(none)") + (f" write {case['splat_transform_write_s']}"
                                            if their_options is not None else ""), flush=True)
        write_results(args.out, "splat formats: read and write, 1M Gaussians", cases,
                      {"scene": "fruit_drops_minimal.ply tiled, copies jittered (SH degree 3)",
                       "splat_transform": {"version": "2.7.1", "startup_s": startup,
                                           "source_ply_read_s": their_source_read},
                       "load_average_at_end": os.getloadavg()})
    finally:
        shutil.rmtree(work, ignore_errors=True)


if __name__ == "__main__":
    main()
