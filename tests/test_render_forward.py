"""Forward render against the brute-force float64 reference (tests/render_reference.py), through a
pinhole and through an orthographic camera (the reference's parallel projection u = fx x + cx is
written there, not taken from the engine): the same scenes, tolerances and near-threshold accounting
for both kinds, each with cameras of its own.

Pixels whose reference decisions (alpha >= 1/255, T (1 - alpha) >= 1e-4) lie within 1e-5 relative of
the threshold are decided by float32 rounding either way (the inputs are float32 and the standard
rasterizer computes in float32); they are counted, bounded, and reported, not compared at 1e-4.
"""

import numpy as np
import pytest

import arap_gs
import render_reference as ref
from conftest import data_file

TOL = 1e-4
AMBIGUOUS = 1e-5


def compare(scene_d, cam, background=(0.0, 0.0, 0.0), rect=None, sh_degree=None, scene=None):
    want = ref.render(scene_d, cam, background, rect=rect, sh_degree=3 if sh_degree is None else sh_degree,
                      record=True)
    scene = scene if scene is not None else ref.to_scene(arap_gs, scene_d)
    got = arap_gs.render(scene, cam.to_camera(arap_gs), background=background, rect=rect, depth=True,
                         sh_degree=sh_degree)
    assert got["rgb"].shape == want["rgb"].shape and got["rgb"].dtype == np.float32
    clear = want["margin"] >= AMBIGUOUS
    n_ambiguous = int((~clear).sum())
    assert n_ambiguous <= max(2, 0.002 * clear.size), f"{n_ambiguous} near-threshold pixels"
    d_rgb = np.abs(got["rgb"] - want["rgb"]).max(axis=-1)
    d_alpha = np.abs(got["alpha"] - want["alpha"])
    assert d_rgb[clear].max() <= TOL, f"rgb differs by {d_rgb[clear].max():.3g}"
    assert d_alpha[clear].max() <= TOL, f"alpha differs by {d_alpha[clear].max():.3g}"
    # one flipped contribution changes a pixel by at most about alpha T |colour| with alpha ~ 1/255
    assert d_rgb.max() <= 0.05
    covered = clear & (want["alpha"] > 0.05)
    d_depth = np.abs(got["depth"] - want["depth"])[covered] / want["depth"][covered]
    assert d_depth.size == 0 or d_depth.max() <= 1e-5
    return got, want, n_ambiguous


KINDS = ["pinhole", "orthographic"]
# Oblique to the world axes, so an orthographic camera's SH direction (its axis) is not a coordinate axis.
EYE, TARGET, UP = (1.2, -0.9, 0.3), (0, 0, 4), (0, -1, 0)


def camera(kind, pinhole, orthographic):
    """The reference camera of a test: ``pinhole`` = (eye, target, up, width, height, fov_x_deg),
    ``orthographic`` = (eye, target, up, width, height, pixels per unit)."""
    return ref.look_at(*pinhole) if kind == "pinhole" else ref.ortho_look_at(*orthographic)


def test_the_orthographic_cameras_are_orthographic():
    cam = ref.ortho_look_at(EYE, TARGET, UP, 72, 56, 20.0).to_camera(arap_gs)
    assert cam.orthographic and cam.fx == cam.fy == 20.0


@pytest.mark.parametrize("kind", KINDS)
@pytest.mark.parametrize("sh_degree", [0, 1, 2, 3])
def test_random_scenes_match_reference(kind, sh_degree):
    rng = np.random.default_rng({"pinhole": 10, "orthographic": 40}[kind] + sh_degree)
    d = ref.rounded(ref.random_scene(rng, 400, sh_degree))
    cam = camera(kind, ((0.3, -0.2, 0.0), (0, 0, 4), (0, -1, 0), 72, 56, 60), (EYE, TARGET, UP, 72, 56, 20.0))
    got, want, _ = compare(d, cam, background=(0.2, 0.3, 0.4))
    assert want["alpha"].mean() > 0.3  # the scene covers much of the view


@pytest.mark.parametrize("kind", KINDS)
def test_dense_opaque_scene_matches_reference(kind):
    # many layers: pixels reach the T < 1e-4 stop and alpha hits the 0.99 clamp
    rng = np.random.default_rng({"pinhole": 3, "orthographic": 43}[kind])
    d = ref.rounded(ref.random_scene(rng, 1500, 1, spread=0.8, log_scale=(-2.5, -1.2), opacity=(2.0, 8.0)))
    cam = camera(kind, ((0, 0, 0), (0, 0, 4), UP, 64, 48, 45), ((0, 0, 0), (0, 0, 4), UP, 64, 48, 36.0))
    got, want, _ = compare(d, cam, background=(1.0, 1.0, 1.0))
    # T never drops below 1e-4 (a pixel stops first), so alpha <= 0.9999; most pixels get there
    assert want["alpha"].max() <= 0.9999 + 1e-12
    assert (want["alpha"] > 0.999).mean() > 0.5


@pytest.mark.parametrize("kind", KINDS)
def test_off_centre_principal_point_unequal_focal_lengths_and_rect_match_reference(kind):
    rng = np.random.default_rng({"pinhole": 4, "orthographic": 44}[kind])
    d = ref.rounded(ref.random_scene(rng, 300, 2))
    cam = camera(kind, ((0.0, 0.0, 0.0), (0, 0, 4), UP, 70, 50, 55), (EYE, TARGET, UP, 70, 50, 22.0))
    cam.cx, cam.cy, cam.fy = 30.3, 27.9, cam.fx * 1.1
    compare(d, cam, background=(0.0, 0.5, 1.0))
    compare(d, cam, background=(0.0, 0.5, 1.0), rect=(13, 7, 51, 40))


@pytest.mark.parametrize("kind", KINDS)
def test_sh_degree_cap_matches_reference(kind):
    rng = np.random.default_rng({"pinhole": 5, "orthographic": 45}[kind])
    d = ref.rounded(ref.random_scene(rng, 200, 3))
    cam = camera(kind, ((0.2, 0.1, 0.0), (0, 0, 4), UP, 48, 40, 60), (EYE, TARGET, UP, 48, 40, 15.0))
    for cap in (0, 1, 2):
        compare(d, cam, sh_degree=cap)


REAL_FILES = [
    ("fruit_drops/fruit_drops_minimal.ply", (0, -1, 0)),
    ("playbot/playbot_lod5.ply", (0, -1, 0)),  # y-down despite PROVENANCE.md (see test_render_images.py)
    ("lod_tiles/lod5_tile_0.ply", (0, -1, 0)),
    ("lod_tiles/lod4_tile_0.ply", (0, -1, 0)),
]


@pytest.mark.parametrize("kind", KINDS)
@pytest.mark.parametrize("relative, up", REAL_FILES)
def test_real_scenes_match_reference(kind, relative, up):
    scene = arap_gs.load_ply(data_file(relative))
    d = ref.scene_dict(scene)
    framing = ref.framing_camera if kind == "pinhole" else ref.ortho_framing_camera
    for direction in [(0, 0, 1), (1, 0.3, 0.2), (-0.4, -1, 0.5)]:
        cam = framing(d["means"], 64, 48, direction, up, fill=1.2)
        got, want, _ = compare(d, cam, background=(0.1, 0.1, 0.1), scene=scene)
        assert want["alpha"].mean() > 0.1, "the camera should see the object"
