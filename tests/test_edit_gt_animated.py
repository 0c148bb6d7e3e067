"""Smoke of bench/edit_gt/animated.py's steps that need no Blender, on the numpy stand-in figure of
tests/test_edit_gt_bench.py: frames solved by one FrameSolver with the mesh moved by the same solve,
linear blend skinning of the same splat (checked against arap_gs.transform_scene where it must be a
rigid motion), the coherence measures on sequences whose answer is known, the strip picture."""

import pathlib
import sys

import numpy as np
import pytest

import arap_gs

sys.path.insert(0, str(pathlib.Path(__file__).resolve().parents[1] / "bench" / "edit_gt"))

import animated  # noqa: E402
import coherence  # noqa: E402
import scene_fit  # noqa: E402
import skinning  # noqa: E402
import views  # noqa: E402
from frame_strip import write_strip  # noqa: E402
from test_edit_gt_bench import stand_in_mesh  # noqa: E402
from texture import make_texture  # noqa: E402


def covariances(scene):
    R = skinning.quaternion_matrices(scene.rotations)
    s2 = np.exp(2.0 * scene.log_scales.astype(np.float64))
    return np.einsum("nij,nj,nkj->nik", R, s2, R)


def random_scene(n, sh_degree, seed=0):
    rng = np.random.default_rng(seed)
    s = arap_gs.Scene(n, sh_degree)
    s.means = rng.normal(size=(n, 3))
    s.rotations = rng.normal(size=(n, 4))
    s.log_scales = rng.uniform(-3, -1, size=(n, 3))
    s.opacity = rng.normal(size=n)
    s.f_dc = rng.normal(size=(n, 3))
    s.f_rest = rng.normal(size=(n, 3 * ((sh_degree + 1) ** 2 - 1)))
    return s


def test_skinning_by_one_bone_is_that_bone_s_rigid_motion():
    scene = random_scene(300, 3)
    rows = np.arange(0, 300, 2)  # every other row skinned, the rest left as it is
    rec = {"handles": [{"kind": "anchor", "center": [0, 0, 0], "radius": 0.1},
                       {"kind": "drag", "center": [0.2, -0.1, 0.5], "radius": 0.3, "translate": [0.3, 0.1, -0.2],
                        "rotate": {"axis": [1, 2, 0.5], "degrees": 70.0}}]}
    A, b = skinning.bone_transforms(rec)
    one_hot = np.tile([0.0, 1.0], (len(rows), 1))
    skinned = skinning.skin_scene(scene, rows, one_hot, A, b)
    m = np.eye(4)
    m[:3, :3], m[:3, 3] = A[1], b[1]
    reference = arap_gs.transform_scene(scene.copy(), m)  # the engine's rigid transform of a scene
    np.testing.assert_allclose(skinned.means[rows], reference.means[rows], atol=2e-6)
    np.testing.assert_allclose(covariances(skinned)[rows], covariances(reference)[rows], atol=2e-6)
    np.testing.assert_allclose(skinned.f_rest[rows], reference.f_rest[rows], atol=2e-5)
    others = np.setdiff1d(np.arange(300), rows)
    for field in ("means", "rotations", "log_scales", "f_rest", "f_dc", "opacity"):
        np.testing.assert_array_equal(getattr(skinned, field)[others], getattr(scene, field)[others])
    # Half-and-half blend of a 180-degree turn: the blended matrix is singular, the Gaussian flat.
    half = {"handles": [rec["handles"][0], dict(rec["handles"][1], translate=[0, 0, 0],
                                                rotate={"axis": [0, 0, 1], "degrees": 180.0})]}
    A, b = skinning.bone_transforms(half)
    flat = skinning.skin_scene(scene, rows, np.full((len(rows), 2), 0.5), A, b)
    assert np.all(np.sort(flat.log_scales[rows], axis=1)[:, :2] < np.log(1e-5))


def test_quaternion_round_trip():
    q = np.random.default_rng(1).normal(size=(500, 4))
    R = skinning.quaternion_matrices(q)
    np.testing.assert_allclose(np.einsum("nji,njk->nik", R, R), np.broadcast_to(np.eye(3), R.shape), atol=1e-12)
    np.testing.assert_allclose(skinning.quaternion_matrices(skinning.matrix_quaternions(R)), R, atol=1e-12)


def test_animated_steps_without_blender(tmp_path):
    mesh = stand_in_mesh()
    fit = scene_fit.initial_splats({"mesh": mesh, "texture_image": make_texture(128)}, 1500)
    cams = views.held_out_views([-0.6, -0.75, 0.0], [0.6, 0.75, 2.1], size=32, count=2)
    for name in animated.FINAL_DEGREES:
        degrees = animated.frame_degrees(animated.FINAL_DEGREES[name], 4)
        assert degrees[1] == 0 and degrees[4] == animated.FINAL_DEGREES[name]
        recipes = animated.frame_recipes(name, mesh, 128, degrees)
        ours = animated.solve_frames(fit, mesh, recipes, cams)
        rows = ours["rows"]
        # Frame 3 is arap_gs.deform of its recipe, and the mesh followed the same solve.
        reference, _ = arap_gs.deform(fit, recipes[3])
        np.testing.assert_array_equal(ours["means"][2], reference.means[rows].astype(np.float64))
        np.testing.assert_allclose(ours["means"][0], fit.means[rows], atol=1e-5)  # 0 degrees: the rest
        lbs = animated.skin_frames(fit, mesh, recipes, rows, cams)
        np.testing.assert_allclose(lbs["means"][0], fit.means[rows], atol=1e-6)
        base = mesh["part"] == 0
        for vertices in ours["vertices"] + lbs["vertices"]:
            np.testing.assert_array_equal(vertices[base], mesh["vertices"][base])  # outside the region
        handle, count = animated.handle_motion(fit, recipes, rows)
        assert count > 0
        top = mesh["vertices"][:, 2] > 1.4
        A, b = skinning.bone_transforms(recipes[4])
        goal = mesh["vertices"][top] @ A[1].T + b[1]  # the handle's transform of the limb's top
        still = np.linalg.norm(mesh["vertices"][top] - goal, axis=1).mean()  # had the top not moved
        for who in (ours, lbs):
            assert np.linalg.norm(who["vertices"][-1][top] - goal, axis=1).mean() < 0.2 * still, name
        if name == "bend":
            assert ours["vertices"][-1][top, 1].mean() < -0.4
        rings = animated.limb_rings(mesh)
        assert len(rings) == 16 and animated.waist(rings, mesh["vertices"], mesh["vertices"]) == 1.0
        if name == "twist":  # LBS's half-and-half blend of a 180-degree turn collapses the joint
            assert animated.waist(rings, mesh["vertices"], lbs["vertices"][-1]) < 0.05
            assert animated.waist(rings, mesh["vertices"], ours["vertices"][-1]) > 0.3
        jumps = coherence.jump_ratios(ours["means"], handle)
        assert len(jumps["ratio"]) == 3 and 0 < max(jumps["ratio"]) < 3, jumps  # no popping in 30-degree steps
        if name == "bend":  # the sub-frame sweep: its steps, and the same frames' jump where they coincide
            sweep = animated.sweep_jumps(fit, mesh, name, {"frames": 4, "substeps": 1, "nodes": 128})
            assert sweep["steps"] == 3 and sweep["recipe"]["iterations"] == 30
            np.testing.assert_allclose(sweep["ratio"], jumps["ratio"], rtol=1e-12)
        joint = animated.joint_vertices(mesh, lbs["rig"], skinning.in_box(mesh["vertices"], recipes[1]["region"]))
        assert joint.any() and not joint[base].any()
        along = mesh["vertices"][joint, 2] - lbs["rig"]["joint"][2]
        assert np.abs(along).max() <= 0.28 + 1e-9
    # The measures on known answers: a sequence against itself, and a pop.
    renders = ours["renders"]
    full = [[np.ones(im.shape[:2], bool) for im in frame] for frame in renders]
    same = coherence.change_ratios(renders, renders, full)
    assert same["ratio"] == [1.0, 1.0, 1.0]
    rows_ = animated.per_frame(renders, renders, full, full)
    assert all(r["psnr_region"] == np.inf and r["ssim_joint"] == pytest.approx(1) for r in rows_)
    steps = [np.zeros((5, 3)) + [0, 0, 0.1 * f] for f in range(4)]
    popped = [p.copy() for p in steps]
    popped[2][3] += [0.5, 0, 0]  # one Gaussian jumps 0.5 at frame 3 and back
    ratios = coherence.jump_ratios(popped, steps)["ratio"]
    np.testing.assert_allclose(ratios, [1.0, np.hypot(0.5, 0.1) / 0.1, np.hypot(0.5, 0.1) / 0.1])
    assert coherence.summary(ratios)["max"] == pytest.approx(np.hypot(0.5, 0.1) / 0.1)
    rest = [[np.zeros(im.shape[:2] + (2,), bool) for im in renders[0]]]
    masks = [[np.stack([m, m], -1) for m in frame] for frame in full]
    region, joint_masks = animated.masks_of(masks, rest[0], 1)
    assert region[0][0].all() and joint_masks[0][0].all()
    shape = write_strip(str(tmp_path / "strip.png"), [renders[0], renders[1]])
    assert shape == (2 * 32 + 3, 2 * 32 + 3, 3)
    np.testing.assert_allclose(arap_gs.read_image(str(tmp_path / "strip.png"))[:32, :32],
                               np.clip(renders[0][0], 0, 1), atol=1 / 255)
