"""Smoke of bench/edit_gt's steps that need no Blender: the start splat from a mesh's surface, a
short fit, each edit moving splat and mesh by one solve, the metrics and the picture.

The mesh is a numpy stand-in for blender_mesh.py's figure (a ring-subdivided cylinder limb on a
box's top face); the "truth" images are renders of the fitted splat itself, so every metric of
the unedited splat against them is exact."""

import pathlib
import sys

import numpy as np
import pytest

import arap_gs

sys.path.insert(0, str(pathlib.Path(__file__).resolve().parents[1] / "bench" / "edit_gt"))

import edits  # noqa: E402
import measure  # noqa: E402
import scene_fit  # noqa: E402
import views  # noqa: E402
from figure import write_figure  # noqa: E402
from texture import make_texture  # noqa: E402


def stand_in_mesh(segments=24, rings=16, radius=0.28, bottom=0.28, length=1.2):
    a = 2 * np.pi * np.arange(segments) / segments
    z = bottom + length * np.arange(rings) / (rings - 1)
    side = np.stack([np.tile(radius * np.cos(a), rings), np.tile(radius * np.sin(a), rings), np.repeat(z, segments)], 1)
    base = np.array([[-0.5, -0.5, 0.3], [0.5, -0.5, 0.3], [0.5, 0.5, 0.3], [-0.5, 0.5, 0.3]])
    vertices = np.concatenate([side, base])
    tris = []
    for r in range(rings - 1):
        for s in range(segments):
            i, j = r * segments + s, r * segments + (s + 1) % segments
            tris += [[i, j, j + segments], [i, j + segments, i + segments]]
    b = len(side)
    tris += [[b, b + 1, b + 2], [b, b + 2, b + 3]]
    tris = np.array(tris)
    corner_uv = (vertices[tris][..., :2] + 0.5) * 0.5 + np.array([0.0, 0.25]) * (vertices[tris][..., 2:] > 0.31)
    part = np.r_[np.ones(len(side), int), np.zeros(4, int)]
    return {"vertices": vertices, "triangles": tris, "corner_uv": corner_uv, "part": part, "texture": "",
            "limb_bottom": np.array([0, 0, bottom]), "limb_top": np.array([0, 0, bottom + length]),
            "limb_radius": np.array(radius)}


def test_edit_gt_steps_without_blender(tmp_path):
    mesh = stand_in_mesh()
    scene = {"mesh": mesh, "texture_image": make_texture(256)}
    start = scene_fit.initial_splats(scene, 3000)
    assert start.count == 3000
    cams = views.training_views([-0.6, -0.75, 0.0], [0.6, 0.75, 2.1], size=48, azimuths=4)
    # The camera file round trip that Blender renders from: same poses read back.
    back, info = arap_gs.load_cameras(views.write_transforms(cams, str(tmp_path / "transforms.json"), "v"))
    assert info["format"] == "nerf-transforms"
    for a, b in zip(cams, back):
        np.testing.assert_allclose(a.R_wc, b.R_wc, atol=1e-12)
        np.testing.assert_allclose(a.t_wc, b.t_wc, atol=1e-12)
    targets = measure.renders_of(start, cams)
    fit, report = arap_gs.fit_splats(start, cams, targets, iterations=8, threads=1)
    assert report["iterations_run"] == 8
    truths = measure.renders_of(fit, cams)
    full = [np.ones(t.shape[:2], bool) for t in truths]
    same = measure.compare(truths, truths, full)
    assert same["psnr_mask"] == np.inf and same["grad_ratio_mask"] == 1.0 and same["ssim_image"] == pytest.approx(1)
    for name in edits.EDITS:
        rec = edits.recipe(name, mesh, nodes=256)
        deformed, vertices, moved, _ = edits.apply_edit(fit, mesh, rec)
        base = mesh["part"] == 0
        np.testing.assert_array_equal(vertices[base], mesh["vertices"][base])  # outside the region: unchanged
        assert moved[mesh["vertices"][:, 2] > 1.2].all(), name  # the limb's top moved
        handles, targets_ = edits.handle_points(rec)
        top = mesh["vertices"][:, 2] > 1.4
        if name == "stretch":
            assert vertices[top, 2].mean() > mesh["vertices"][top, 2].mean() + 0.3
        if name == "bend":
            assert vertices[top, 1].mean() < -0.3
        d = measure.dai(fit, deformed, cams[:2], handles, targets_)
        assert np.isfinite(d["dai"])
        stage1 = measure.renders_of(deformed, cams)
        m = measure.compare(stage1, truths, measure.region_masks(full, full, 1))
        assert m["psnr_mask"] < 40 and 0 < m["grad_ratio_mask"]
    write_figure(str(tmp_path / "f.png"), [("truth", truths[0]), ("stage 1", stage1[0])], full[0])
    assert (tmp_path / "f.png").exists()


def test_mask_dilation_is_a_square():
    m = np.zeros((9, 9), bool)
    m[4, 4] = True
    d = measure.dilate(m, 2)
    assert d.sum() == 25 and d[2:7, 2:7].all()


def test_the_extended_edits_move_the_limb_as_their_names_say():
    mesh = stand_in_mesh()
    splat = scene_fit.initial_splats({"mesh": mesh, "texture_image": make_texture(64)}, 3000)
    v = mesh["vertices"]
    for name, factor in (("stretch_x1.25", 1.25), ("stretch_x2", 2.0), ("compress_x0.7", 0.7)):
        rec = edits.recipe(name, mesh, nodes=256)
        lift = rec["handles"][1]["translate"][2]
        # Inside the drag handle's ball: moved with its translation (within 8 %: at 256 nodes some of
        # each vertex's 8 nodes lie outside the ball and move less).
        top = np.linalg.norm(v - rec["handles"][1]["center"], axis=1) < rec["handles"][1]["radius"]
        _, vertices, _, _ = edits.apply_edit(splat, mesh, rec)
        np.testing.assert_allclose((vertices - v)[top].mean(axis=0), [0, 0, lift], atol=0.08 * abs(lift))
        bottom, _, length, _ = edits.limb_frame(mesh)
        assert lift == pytest.approx((factor - 1) * (rec["handles"][1]["center"][2] - bottom[2] - 0.06 * length))
    bend_90 = edits.recipe("bend_90", mesh, nodes=256)
    assert bend_90["handles"][1]["rotate"]["degrees"] == 90.0
    two = edits.recipe("two_handles", mesh, nodes=256)
    assert [h["kind"] for h in two["handles"]] == ["anchor", "drag", "drag"]
    _, vertices, _, _ = edits.apply_edit(splat, mesh, two)
    middle = np.linalg.norm(v - two["handles"][2]["center"], axis=1) < two["handles"][2]["radius"]
    assert middle.any() and (vertices - v)[middle, 0].mean() > 0.8 * two["handles"][2]["translate"][0]
