"""Running the benchmark's Blender scripts (Debian's blender, background mode) and reading what they render."""

import os
import subprocess

import numpy as np

import arap_gs

HERE = os.path.dirname(os.path.abspath(__file__))
BLENDER = os.environ.get("ARAPGS_BLENDER", "blender")


def run_blender(script, args, timeout=1800):
    cmd = [BLENDER, "-b", "--factory-startup", "--python", os.path.join(HERE, script), "--", *map(str, args)]
    proc = subprocess.run(cmd, capture_output=True, text=True, timeout=timeout)
    # Blender exits 0 after a Python error in --python scripts unless told otherwise: look at stderr too.
    if proc.returncode != 0 or "Traceback" in proc.stderr or "Error: Python" in proc.stdout:
        tail = "\n".join((proc.stdout + proc.stderr).strip().splitlines()[-15:])
        raise RuntimeError(f"{script} failed (exit {proc.returncode}):\n{tail}")
    return proc.stdout


def make_mesh(out_npz, mesh_path=None, up="z"):
    args = [out_npz] + (["--mesh", mesh_path, "--up", up] if mesh_path else [])
    run_blender("blender_mesh.py", args)
    return dict(np.load(out_npz))


def render_mesh(mesh_npz, texture, transforms, out_dir, count, prefix, vertices=None, highlight=None, samples=128,
                masks_only=False):
    """Renders and reads back the images (None with masks_only) and, with highlight, the masks (bool
    (H, W), None without), in camera order."""
    args = [mesh_npz, texture, transforms, out_dir, "--samples", samples, "--masks-only", int(masks_only)]
    if vertices is not None:
        np.save(os.path.join(out_dir, "vertices.npy"), np.asarray(vertices, np.float64))
        args += ["--vertices", os.path.join(out_dir, "vertices.npy")]
    if highlight is not None:
        np.save(os.path.join(out_dir, "highlight.npy"), np.asarray(highlight, np.float64))
        args += ["--highlight", os.path.join(out_dir, "highlight.npy")]
    os.makedirs(out_dir, exist_ok=True)
    run_blender("blender_render.py", args)
    images = None if masks_only else [arap_gs.read_image(os.path.join(out_dir, f"{prefix}_{i:03d}.png")) for i in range(count)]
    if highlight is None:
        return images, None
    masks = [arap_gs.read_image(os.path.join(out_dir, f"mask_{prefix}_{i:03d}.png"))[..., 0] > 0.5 for i in range(count)]
    return images, masks
