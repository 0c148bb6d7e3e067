"""The benchmark scene: the mesh (blender_mesh.py), its texture, and Blender's renders of it from the
training and the held-out cameras, cached under a key of all of them."""

import os

import numpy as np

import arap_gs
import cache
import texture as texture_module
import views
from blender_runs import make_mesh, render_mesh

# A box holding the figure and every edit of it (the stretch reaches z = 2.1, the bend y = +-0.6):
# all cameras frame it, so held-out views see each edited figure whole.
FIGURE_BOX = ([-0.6, -0.75, 0.0], [0.6, 0.75, 2.1])


def edit_box(mesh):
    """FIGURE_BOX for the built figure; for a given mesh, its box grown to hold a 1.5x stretch and a bend."""
    if not str(mesh["texture"]):
        return FIGURE_BOX
    lo, hi = mesh["vertices"].min(axis=0), mesh["vertices"].max(axis=0)
    h = hi[2] - lo[2]
    pad = np.array([0.35 * h, 0.35 * h, 0.0])
    return (lo - pad).tolist(), (hi + np.array([0.35 * h, 0.35 * h, 0.4 * h])).tolist()


def build(size, azimuths, held_out, samples, mesh_path=None, mesh_up="z"):
    """mesh_up: the given mesh's limb axis after Blender's import (blender_mesh.py --up)."""
    params = {"size": size, "azimuths": azimuths, "held_out": held_out, "samples": samples,
              "mesh": os.path.abspath(mesh_path) if mesh_path else None, "blender": cache.blender_version()}
    if mesh_path:
        params["up"] = mesh_up
    files = ["blender_mesh.py", "blender_render.py", "texture.py", "views.py"] + ([mesh_path] if mesh_path else [])
    path = cache.folder(cache.key("scene", params, files))
    mesh_npz = os.path.join(path, "mesh.npz")
    if not cache.done(path):
        mesh = make_mesh(mesh_npz, mesh_path, mesh_up)
    mesh = dict(np.load(mesh_npz))
    tex_path = str(mesh["texture"]) or os.path.join(path, "texture.png")
    box = edit_box(mesh)
    train = views.training_views(*box, size=size, azimuths=azimuths)
    held = views.held_out_views(*box, size=size, count=held_out)
    train_json = os.path.join(path, "train", "transforms.json")
    held_json = os.path.join(path, "held_out", "transforms.json")
    if not cache.done(path):
        if not str(mesh["texture"]):
            arap_gs.write_image(texture_module.make_texture(), tex_path, bits=16)
        views.write_transforms(train, train_json, "train")
        views.write_transforms(held, held_json, "held")
        render_mesh(mesh_npz, tex_path, train_json, os.path.dirname(train_json), len(train), "train", samples=samples)
        render_mesh(mesh_npz, tex_path, held_json, os.path.dirname(held_json), len(held), "held", samples=samples)
        cache.mark_done(path, params)
    # The cameras as the project reads them back from the files Blender rendered from.
    train_cams, _ = arap_gs.load_cameras(train_json)
    held_cams, _ = arap_gs.load_cameras(held_json)
    read = lambda folder, prefix, n: [arap_gs.read_image(os.path.join(folder, f"{prefix}_{i:03d}.png"))  # noqa: E731
                                      for i in range(n)]
    return {"path": path, "mesh": mesh, "mesh_npz": mesh_npz, "texture": tex_path, "box": box,
            "texture_image": arap_gs.read_image(tex_path),
            "train_cameras": train_cams, "train_images": read(os.path.dirname(train_json), "train", len(train_cams)),
            "held_cameras": held_cams, "held_images": read(os.path.dirname(held_json), "held", len(held_cams)),
            "params": params}
