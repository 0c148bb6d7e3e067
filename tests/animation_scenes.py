"""Small animated edits for the animation tests: a head nodding on its neck, and its track.

The head (arap_gs.samples.head_on_neck, SH degree 3) is held at the base of the neck by an anchor
and turned, lifted and scaled by a drag handle whose motion changes every frame, so every
frame moves positions, rotations and SH differently. Frames may be any integers (Blender's).
"""

import math

import numpy as np

import arap_gs
from arap_gs import samples
from arap_gs.animation import Track, scene_sha256

ATTRIBUTES = ("means", "rotations", "log_scales", "f_rest", "f_dc", "opacity")


def nod_scene(count=3000, seed=0):
    return samples.head_on_neck(count, seed=seed)


def nod_recipe(frame, nodes=300, interpolation="rigid", region=False):
    """The recipe of one frame of the nod: the drag turns by 4 degrees a frame about a tilted axis.
    With ``region`` only the head and the top of the neck (y >= 0.3) are edited."""
    angle = 4.0 * frame
    recipe = {"nodes": nodes, "k": 12, "k_interp": 6, "iterations": 6, "seed": 3, "interpolation": interpolation,
              "handles": [
                {"kind": "anchor", "center": [0.0, 0.4 if region else 0.05, 0.0], "radius": 0.2, "name": "neck base"},
                {"kind": "drag", "center": [0.0, 0.9, 0.0], "radius": 0.38, "name": "head",
                 "translate": [0.01 * math.sin(frame), 0.004 * frame, -0.006 * frame],
                 "rotate": {"axis": [1.0, 0.2 * math.cos(frame), 0.1], "degrees": angle},
                 "scale": [1.0 + 0.01 * frame, 1.0, 1.0 - 0.005 * frame]}]}
    if region:
        recipe["region"] = {"box_min": [-1.0, 0.3, -1.0], "box_max": [1.0, 2.0, 1.0]}
    return recipe


def nod_track(scene, frames, **recipe_options):
    return Track.from_recipes({f: nod_recipe(f, **recipe_options) for f in frames}, scene_sha256(scene), scene.count)


def differing_attributes(a, b, attributes=ATTRIBUTES):
    """Names of the attributes whose bytes differ between scenes ``a`` and ``b`` ([] when none)."""
    return [name for name in attributes
            if np.asarray(getattr(a, name)).tobytes() != np.asarray(getattr(b, name)).tobytes()]


def fresh_deform(scene, recipe):
    return arap_gs.deform(scene, recipe)[0]
