"""Small synthetic scenes for the refinement tests: a banded cylinder standing on a checkered
ground (z up), and a stretch of the cylinder with rigid interpolation, which keeps the Gaussians'
sizes and so opens visible gaps (the artefacts refinement is for)."""

import numpy as np

import arap_gs

C0 = 0.28209479177387814


def object_on_ground(n_object=2500, n_ground=2000, object_sigma=0.03, seed=0):
    rng = np.random.default_rng(seed)
    theta = rng.uniform(0, 2 * np.pi, n_object)
    z = rng.uniform(0.0, 0.8, n_object)
    obj = np.stack([0.3 * np.cos(theta), 0.3 * np.sin(theta), z], axis=1)
    band = (np.floor(z / 0.1) % 2)[:, None]
    obj_rgb = np.where(band > 0, [0.9, 0.3, 0.2], [0.2, 0.4, 0.9]) + 0.08 * np.sin(5 * theta)[:, None]
    ground_xy = rng.uniform(-1.5, 1.5, (n_ground, 2))
    ground = np.c_[ground_xy, np.full(n_ground, -0.01)]
    checker = ((np.floor(ground_xy[:, 0] * 2) + np.floor(ground_xy[:, 1] * 2)) % 2)[:, None]
    ground_rgb = np.where(checker > 0, [0.8, 0.8, 0.7], [0.3, 0.35, 0.3])
    sigma = np.r_[np.full((n_object, 3), object_sigma),
                  np.c_[np.full((n_ground, 2), 0.06), np.full(n_ground, 0.005)]]
    n = n_object + n_ground
    return arap_gs.scene_from_arrays(
        means=np.r_[obj, ground].astype(np.float32),
        f_dc=((np.r_[obj_rgb, ground_rgb] - 0.5) / C0).astype(np.float32),
        opacity=np.full(n, 3.0, np.float32),
        log_scales=np.log(sigma).astype(np.float32),
        rotations=np.tile([1.0, 0.0, 0.0, 0.0], (n, 1)).astype(np.float32),
    )


STRETCH = {
    "nodes": 1500, "k": 16, "interpolation": "rigid",
    "region": {"box_min": [-0.5, -0.5, -0.05], "box_max": [0.5, 0.5, 0.9]},
    "handles": [{"kind": "anchor", "center": [0, 0, 0.05], "radius": 0.35},
                {"kind": "drag", "center": [0, 0, 0.75], "radius": 0.35, "translate": [0, 0, 0.6]}],
}


def stretched(scene):
    edited, _ = arap_gs.deform(scene, STRETCH)
    return edited


def orbit(deformed, original, count=6, size=64):
    return arap_gs.orbit_around_edit(deformed, original, count=count, size=size, up=(0.0, 0.0, 1.0))
