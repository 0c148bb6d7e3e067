"""One deform, render and export with whichever engine build this process loads.

    python3 tests/engine_path_session.py OUT_DIR      (PYTHONPATH=addon:tests; ARAPGS_ENGINE may force a build)

Run by tests/test_engine_choice.py natively with each build and under qemu-user
with a CPU without AVX; kept small because the emulator is slow. Writes
OUT_DIR/edited.ply and edited.spz (the exports, default interpolation), edited_rigid.ply
(the rigid interpolation's export), render.npy (an RGB render of the
edited scene) and session.json (the loaded build's instruction set, the solve's
energies).
"""

import json
import os
import sys

import numpy as np

import arap_gs
from arap_gs.native import core
from helpers import bar_scene


def main(out):
    scene = bar_scene(2000, degree=3)
    recipe = {"nodes": 400, "handles": [
        {"kind": "anchor", "center": [-0.9, 0.0, 0.0], "radius": 0.25},
        {"kind": "drag", "center": [0.9, 0.0, 0.0], "radius": 0.25, "translate": [0.0, 0.4, 0.0],
         "rotate": {"axis": [0, 0, 1], "degrees": 60.0}}]}
    # The rigid interpolation too: the default (adaptive) ramps each node's stretch in over a band of
    # singular values, where a last-bit difference upstream moves a Gaussian's rotation by more.
    rigid, _ = arap_gs.deform(scene, dict(recipe, interpolation="rigid"))
    arap_gs.save_ply(rigid, os.path.join(out, "edited_rigid.ply"))
    edited, report = arap_gs.deform(scene, recipe)
    arap_gs.save_ply(edited, os.path.join(out, "edited.ply"))
    arap_gs.save_splats(edited, os.path.join(out, "edited.spz"))
    camera = arap_gs.orbit_cameras([0.0, 0.2, 0.0], 3.0, count=1, width=96, height=64)[0]
    image = arap_gs.render(edited, camera)
    rgb = image["rgb"] if isinstance(image, dict) else image
    np.save(os.path.join(out, "render.npy"), np.asarray(rgb))
    with open(os.path.join(out, "session.json"), "w") as f:
        json.dump({"instruction_set": core().instruction_set, "energy": report["energy"]}, f)


if __name__ == "__main__":
    main(sys.argv[1])
