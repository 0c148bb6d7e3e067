"""The ground truth of an animated edit: Blender's renders of a sequence of deformed meshes (one per
frame) and their two region masks, from a few cameras, in one Blender process and cached under a key
of the scene, the vertex positions, the highlights, the cameras and the samples."""

import hashlib
import json
import os

import numpy as np

import arap_gs
import cache
from blender_runs import run_blender


def stack_digest(*arrays):
    h = hashlib.sha256()
    for a in arrays:
        a = np.ascontiguousarray(a)
        h.update(str((a.dtype.str, a.shape)).encode())
        h.update(a.tobytes())
    return h.hexdigest()[:16]


def render_frames(scene, label, names, vertices, highlight, transforms_json, samples, log=print):
    """{"images": per frame a list of per-view (H, W, 3), "masks": per frame a list of per-view
    (H, W, 2) bool} of the mesh at each frame's vertices (vertices (F, V, 3), highlight (V, 2) 0/1)."""
    vertices = np.asarray(vertices, np.float64)
    highlight = np.asarray(highlight, np.float32)
    with open(transforms_json) as f:
        views = [v["file_path"] for v in json.load(f)["frames"]]
    with open(transforms_json, "rb") as f:
        cameras = hashlib.sha256(f.read()).hexdigest()[:16]
    params = {"scene": os.path.basename(scene["path"]), "label": label, "names": list(names), "cameras": cameras,
              "frames": stack_digest(vertices, highlight), "samples": samples}
    path = cache.folder(cache.key("frames", params, ["blender_render.py", "blender_render_frames.py"]))
    if not cache.done(path):
        log(f"{label}: Blender renders {len(names)} frames x {len(views)} views")
        frames_npz = os.path.join(path, "frames.npz")
        np.savez(frames_npz, vertices=vertices, names=np.array(names), highlight=highlight)
        run_blender("blender_render_frames.py", [scene["mesh_npz"], scene["texture"], transforms_json, frames_npz,
                                                 path, "--samples", samples])
        os.remove(frames_npz)
        cache.mark_done(path, params)
    images = [[arap_gs.read_image(os.path.join(path, f"{n}_{v}.png")) for v in views] for n in names]
    masks = [[arap_gs.read_image(os.path.join(path, f"{n}_mask_{v}.png"))[..., :2] > 0.5 for v in views]
             for n in names]
    return {"images": images, "masks": masks, "path": path}
