"""The live preview's recipe (bridge/live_preview.py), with the real engine: by default the preview
solves with the edit's own nodes, so its handles constrain what the release constrains."""

import numpy as np

import arap_gs
from arap_gs import samples
from arap_gs.bridge.live_preview import LIVE_ITERATIONS, LIVE_NODES, live_recipe

EDIT = {"nodes": 3000, "k": 16, "k_interp": 8, "iterations": 16, "seed": 3, "weights": "gaussian",
        "interpolation": "rigid"}


def edit_of(scene):
    p = np.asarray(scene.means)
    low, high = p[np.argmin(p[:, 1])], p[np.argmax(p[:, 1])]
    return [{"kind": "anchor", "center": low.tolist(), "radius": 0.3},
            {"kind": "drag", "center": high.tolist(), "radius": 0.3, "translate": [0.0, 0.0, 0.2]}]


def test_the_recipe_caps_nodes_and_iterations_only():
    assert live_recipe(EDIT) == dict(EDIT, iterations=LIVE_ITERATIONS)  # 3000 nodes: under the cap
    assert live_recipe(dict(EDIT, nodes=65536))["nodes"] == LIVE_NODES == 16384  # the edit's default
    assert live_recipe(EDIT, live_nodes=500, live_iterations=2) == dict(EDIT, nodes=500, iterations=2)


def test_by_default_the_preview_constrains_the_nodes_the_release_constrains():
    scene = samples.head_on_neck(20000)
    handles = edit_of(scene)
    per_handle = {}
    for name, recipe in (("release", EDIT), ("preview", live_recipe(EDIT)), ("coarse", live_recipe(EDIT, 750))):
        deformer = arap_gs.Deformer(scene, dict(recipe, handles=handles))
        per_handle[name] = [h["nodes"] for h in deformer.solve(handles)["handles"]]
    assert per_handle["preview"] == per_handle["release"]
    assert all(c < r for c, r in zip(per_handle["coarse"], per_handle["release"]))  # a quarter of the nodes
