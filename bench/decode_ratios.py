"""What real splat files decode to, per byte on disk: the evidence behind the readers' memory
rule (docs/robustness.md, "The memory rule").

For each real capture in ../shared/data (and any files given), writes it in every compressed
format with the engine's writers and with splat-transform (the third-party writer artists use),
then reports decoded bytes (the scene's float arrays) / bytes on disk. Writes JSON.

    PYTHONPATH=addon /usr/bin/python3 bench/decode_ratios.py [--out bench/results/decode_ratios.json] [FILE ...]
"""

import argparse
import json
import os
import pathlib
import shutil
import subprocess
import sys
import tempfile

ROOT = pathlib.Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT / "addon"))

import arap_gs  # noqa: E402

DATA = ROOT.parent / "shared" / "data"
CAPTURES = ["fruit_drops/fruit_drops_minimal.ply", "donut/donut.ply", "playbot/playbot_lod4.ply",
            "playbot/playbot_lod5.ply", "lod_tiles/lod4_tile_0.ply", "guitar/guitar.compressed.ply"]


def decoded_bytes(scene):
    rest = 3 * ((scene.sh_degree + 1) ** 2 - 1)
    return scene.count * (14 + rest) * 4


def disk_bytes(path):
    path = pathlib.Path(path)
    if path.is_dir():
        return sum(p.stat().st_size for p in path.iterdir() if p.is_file())
    return path.stat().st_size


def splat_transform():
    tool = ROOT / ".cache" / "models" / "splat-transform" / "node_modules" / ".bin" / "splat-transform"
    return tool if tool.exists() and shutil.which("node") else None


def writes(scene, source, folder):
    """(writer, path) of each file made from one scene."""
    out = []
    for name, kwargs in [("ours spz v4", dict(spz_version=4)), ("ours spz v3", dict(spz_version=3))]:
        path = folder / f"{name.replace(' ', '_')}.spz"
        arap_gs.save_splats(scene, path, **kwargs)
        out.append((name, path))
    for name, file in [("ours sog zip", "ours.sog"), ("ours compressed ply", "ours.compressed.ply"),
                       ("ours splat", "ours.splat"), ("ours ply", "ours.ply")]:
        arap_gs.save_splats(scene, folder / file)
        out.append((name, folder / file))
    tool = splat_transform()
    if tool:
        for name, file in [("splat-transform sog zip", "st.sog"), ("splat-transform spz", "st.spz"),
                           ("splat-transform compressed ply", "st.compressed.ply")]:
            proc = subprocess.run([str(tool), "-q", "-w", str(source), str(folder / file)], capture_output=True,
                                  text=True, timeout=600)
            if proc.returncode == 0:
                out.append((name, folder / file))
    return out


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("files", nargs="*")
    parser.add_argument("--out", default=str(ROOT / "bench" / "results" / "decode_ratios.json"))
    args = parser.parse_args()
    files = [pathlib.Path(f) for f in args.files] or [DATA / c for c in CAPTURES if (DATA / c).exists()]
    rows = []
    for source in files:
        scene = arap_gs.load_splats(source)
        with tempfile.TemporaryDirectory() as tmp:
            for writer, path in writes(scene, source, pathlib.Path(tmp)):
                back = arap_gs.load_splats(path)
                rows.append(dict(source=source.name, writer=writer, gaussians=back.count, sh_degree=back.sh_degree,
                                 bytes_on_disk=disk_bytes(path), decoded_bytes=decoded_bytes(back),
                                 ratio=round(decoded_bytes(back) / disk_bytes(path), 2)))
                print(f"{source.name:28s} {writer:32s} {rows[-1]['ratio']:7.2f}x  ({back.count} Gaussians, "
                      f"SH {back.sh_degree}, {disk_bytes(path)} bytes)")
    os.makedirs(os.path.dirname(args.out), exist_ok=True)
    with open(args.out, "w") as f:
        json.dump({"rows": rows, "max_ratio_by_writer": _max_by(rows)}, f, indent=1)


def _max_by(rows):
    out = {}
    for r in rows:
        out[r["writer"]] = max(out.get(r["writer"], 0), r["ratio"])
    return out


if __name__ == "__main__":
    main()
