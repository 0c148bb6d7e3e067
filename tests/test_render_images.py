"""Renders real scenes from several angles and writes the PNGs, for looking at them.

The images go to $ARAPGS_RENDER_IMAGES when it is set (docs/images/render_playbot.png was made this way),
else to pytest's temporary folder. The checks here are about framing and coverage; correctness of the
pixels is what test_render_forward.py checks against the reference renderer.

Frames: fruit_drops and donut are y-down (COLMAP); this playbot file is y-down too (its ground plane is
at y ~ 0 and the robot spans y in [-1.04, 0]).
"""

import os
import pathlib

import numpy as np
import pytest

import arap_gs
import render_reference as ref
from conftest import data_file


@pytest.fixture
def image_dir(tmp_path):
    folder = pathlib.Path(os.environ.get("ARAPGS_RENDER_IMAGES", tmp_path))
    folder.mkdir(parents=True, exist_ok=True)
    return folder


def orbit_direction(azimuth_deg, elevation_deg):
    """Viewing direction of a camera above a y-down scene (elevation > 0 looks down)."""
    a, e = np.radians(azimuth_deg), np.radians(elevation_deg)
    return -np.array([np.cos(e) * np.sin(a), -np.sin(e), np.cos(e) * np.cos(a)])


def aimed_camera(points, size, direction, fov_deg=40.0, margin=1.15):
    """Looks along `direction` at the bounding-box centre of `points`, far enough to see them all."""
    lo, hi = points.min(axis=0), points.max(axis=0)
    centre, radius = (lo + hi) / 2, np.linalg.norm(hi - lo) / 2
    dist = margin * radius / np.sin(np.radians(fov_deg) / 2)
    return ref.look_at(centre - dist * direction / np.linalg.norm(direction), centre, (0, -1, 0), size, size, fov_deg)


def coverage_centroid(alpha):
    h, w = alpha.shape
    ys, xs = np.mgrid[0:h, 0:w]
    total = alpha.sum()
    return total / alpha.size, np.array([(xs * alpha).sum() / total / w, (ys * alpha).sum() / total / h])


def test_playbot_orbit(image_dir):
    scene = arap_gs.load_ply(data_file("playbot/playbot_lod4.ply"))
    means = np.asarray(scene.means, np.float64)
    robot = means[(np.hypot(means[:, 0], means[:, 2]) < 0.35) & (means[:, 1] < -0.05)]  # above the ground
    renderer = arap_gs.Renderer()
    views = []
    for azimuth in (20, 110, 200, 290):
        cam = aimed_camera(robot, 256, orbit_direction(azimuth, 12)).to_camera(arap_gs)
        out = renderer.render(scene, cam, background=(1, 1, 1))
        coverage, centroid = coverage_centroid(out["alpha"])
        assert 0.2 < coverage < 0.95
        assert abs(centroid[0] - 0.5) < 0.15, centroid  # the ground fills the lower part; x is centred
        views.append(out["rgb"])
    assert min(np.abs(a - b).mean() for a, b in zip(views, views[1:])) > 0.01  # the views differ
    ref.write_png(image_dir / "render_playbot.png", np.concatenate(views, axis=1))


@pytest.mark.parametrize("relative, elevation", [("fruit_drops/fruit_drops_minimal.ply", 70),
                                                 ("donut/donut.ply", 35)])
def test_object_views(image_dir, relative, elevation):
    scene = arap_gs.load_ply(data_file(relative))
    means = np.asarray(scene.means, np.float64)
    core = means[np.all(np.abs(means - np.median(means, 0)) <= np.percentile(np.abs(means - np.median(means, 0)),
                                                                              98, axis=0), axis=1)]
    views = []
    for azimuth in (0, 120, 240):
        cam = aimed_camera(core, 256, orbit_direction(azimuth, elevation)).to_camera(arap_gs)
        out = arap_gs.render(scene, cam, background=(1, 1, 1))
        assert out["alpha"].mean() > 0.1
        views.append(out["rgb"])
    ref.write_png(image_dir / f"render_{pathlib.Path(relative).stem}.png", np.concatenate(views, axis=1))
