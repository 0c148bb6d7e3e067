"""Forward render through an orthographic camera against the brute-force float64 reference
(tests/render_reference.py, whose orthographic projection u = fx x + cx is written there, not taken
from the engine). Same scenes, tolerances and near-threshold accounting as tests/test_render_forward.py."""

import numpy as np
import pytest

import arap_gs
import render_reference as ref
from conftest import data_file
from test_render_forward import REAL_FILES, compare

# Oblique to the world axes, so the per-camera SH direction (the camera's axis) is not a coordinate axis.
EYE, TARGET, UP = (1.2, -0.9, 0.3), (0, 0, 4), (0, -1, 0)


def test_the_cameras_are_orthographic():
    cam = ref.ortho_look_at(EYE, TARGET, UP, 72, 56, 20.0).to_camera(arap_gs)
    assert cam.orthographic and cam.fx == cam.fy == 20.0


@pytest.mark.parametrize("sh_degree", [0, 1, 2, 3])
def test_random_scenes_match_reference(sh_degree):
    rng = np.random.default_rng(40 + sh_degree)
    d = ref.rounded(ref.random_scene(rng, 400, sh_degree))
    cam = ref.ortho_look_at(EYE, TARGET, UP, 72, 56, 20.0)
    got, want, _ = compare(d, cam, background=(0.2, 0.3, 0.4))
    assert want["alpha"].mean() > 0.3  # the scene covers much of the view


def test_dense_opaque_scene_matches_reference():
    # many layers: pixels reach the T < 1e-4 stop and alpha hits the 0.99 clamp
    rng = np.random.default_rng(43)
    d = ref.rounded(ref.random_scene(rng, 1500, 1, spread=0.8, log_scale=(-2.5, -1.2), opacity=(2.0, 8.0)))
    cam = ref.ortho_look_at((0, 0, 0), (0, 0, 4), UP, 64, 48, 36.0)
    got, want, _ = compare(d, cam, background=(1.0, 1.0, 1.0))
    assert want["alpha"].max() <= 0.9999 + 1e-12
    assert (want["alpha"] > 0.999).mean() > 0.5


def test_off_centre_principal_point_unequal_scales_and_rect_match_reference():
    rng = np.random.default_rng(44)
    d = ref.rounded(ref.random_scene(rng, 300, 2))
    cam = ref.ortho_look_at(EYE, TARGET, UP, 70, 50, 22.0)
    cam.cx, cam.cy, cam.fy = 30.3, 27.9, 22.0 * 1.1
    compare(d, cam, background=(0.0, 0.5, 1.0))
    compare(d, cam, background=(0.0, 0.5, 1.0), rect=(13, 7, 51, 40))


def test_sh_degree_cap_matches_reference():
    rng = np.random.default_rng(45)
    d = ref.rounded(ref.random_scene(rng, 200, 3))
    cam = ref.ortho_look_at(EYE, TARGET, UP, 48, 40, 15.0)
    for cap in (0, 1, 2):
        compare(d, cam, sh_degree=cap)


@pytest.mark.parametrize("relative, up", REAL_FILES)
def test_real_scenes_match_reference(relative, up):
    scene = arap_gs.load_ply(data_file(relative))
    d = ref.scene_dict(scene)
    for direction in [(0, 0, 1), (1, 0.3, 0.2), (-0.4, -1, 0.5)]:
        cam = ref.ortho_framing_camera(d["means"], 64, 48, direction, up, fill=1.2)
        got, want, _ = compare(d, cam, background=(0.1, 0.1, 0.1), scene=scene)
        assert want["alpha"].mean() > 0.1, "the camera should see the object"
