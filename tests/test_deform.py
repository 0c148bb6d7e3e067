"""The whole edit: invariants of deform() and Deformer on synthetic and real scenes."""

import json
import os
import subprocess
import sys

import numpy as np
import pytest

import arap_gs
from conftest import ROOT, data_file
from helpers import bar_scene, covariances, quat_to_matrix, random_rotation, random_scene, rigid_transform


def matrix_to_quaternion(R):
    w = np.sqrt(max(0.0, 1 + R[0, 0] + R[1, 1] + R[2, 2])) / 2
    x = np.copysign(np.sqrt(max(0.0, 1 + R[0, 0] - R[1, 1] - R[2, 2])) / 2, R[2, 1] - R[1, 2])
    y = np.copysign(np.sqrt(max(0.0, 1 - R[0, 0] + R[1, 1] - R[2, 2])) / 2, R[0, 2] - R[2, 0])
    z = np.copysign(np.sqrt(max(0.0, 1 - R[0, 0] - R[1, 1] + R[2, 2])) / 2, R[1, 0] - R[0, 1])
    return [w, x, y, z]


def rigid_recipe(scene, R, t, interpolation="rigid", nodes=2000):
    """Two drag handles covering the two halves of the scene, both moving by p -> R p + t."""
    m = scene.means.astype(np.float64)
    lo, hi = m.min(0), m.max(0)
    c1, c2 = lo + (hi - lo) * 0.25, lo + (hi - lo) * 0.75
    q = matrix_to_quaternion(R)
    handles = []
    for c in (c1, c2):
        # T(p) = c + t' + R (p - c) = R p + t  =>  t' = R c + t - c
        handles.append({"kind": "drag", "center": c.tolist(), "radius": float(np.linalg.norm(hi - lo) * 0.15),
                        "translate": (R @ c + t - c).tolist(), "rotate": {"quaternion": q}})
    return {"nodes": nodes, "interpolation": interpolation, "free_pieces": "follow", "handles": handles}


def assert_same_geometry(a, b, pos_atol=2e-5, sh_atol=2e-5):
    np.testing.assert_allclose(a.means, b.means, atol=pos_atol)
    np.testing.assert_allclose(quat_to_matrix(a.rotations), quat_to_matrix(b.rotations), atol=2e-5)
    np.testing.assert_allclose(np.linalg.norm(a.rotations, axis=1), np.linalg.norm(b.rotations, axis=1), rtol=1e-5)
    np.testing.assert_allclose(a.log_scales, b.log_scales, atol=2e-5)
    np.testing.assert_allclose(a.f_rest, b.f_rest, atol=sh_atol)


@pytest.mark.parametrize("interpolation", ["rigid", "affine", "adaptive"])
def test_a_rigid_motion_of_every_handle_moves_every_gaussian_by_that_motion(interpolation):
    rng = np.random.default_rng(1)
    scene = random_scene(3000, degree=3, seed=1)
    R, t = random_rotation(rng), np.array([0.5, -0.2, 1.0])
    edited, report = arap_gs.deform(scene, rigid_recipe(scene, R, t, interpolation))
    expected = arap_gs.transform_scene(scene.copy(), rigid_transform(R, t))
    assert_same_geometry(edited, expected)
    np.testing.assert_array_equal(edited.f_dc, scene.f_dc)
    np.testing.assert_array_equal(edited.opacity, scene.opacity)
    assert report["energy"][-1] < 1e-12


def test_the_paper_mode_moves_every_gaussian_by_a_common_translation():
    scene = random_scene(2000, degree=2, seed=2)
    t = np.array([0.1, 0.2, -0.3])
    edited, _ = arap_gs.deform(scene, rigid_recipe(scene, np.eye(3), t, "paper"))
    np.testing.assert_allclose(edited.means, scene.means + t, atol=1e-5)
    np.testing.assert_allclose(edited.rotations, scene.rotations, atol=1e-6)


def test_rigid_motion_on_a_real_scene_with_sh3_and_unnormalised_quaternions():
    scene = arap_gs.load_ply(data_file("fruit_drops/fruit_drops_minimal.ply"))
    rng = np.random.default_rng(5)
    R, t = random_rotation(rng), np.array([0.0, 0.3, 0.0])
    edited, _ = arap_gs.deform(scene, rigid_recipe(scene, R, t))
    expected = arap_gs.transform_scene(scene.copy(), rigid_transform(R, t))
    assert_same_geometry(edited, expected, sh_atol=1e-4)
    np.testing.assert_array_equal(edited.extra("transform"), scene.extra("transform"))


def test_a_zero_edit_is_the_identity():
    scene = random_scene(2000, degree=3, seed=3)
    m = scene.means
    recipe = {"nodes": 1000, "handles": [{"kind": "anchor", "center": m[0].tolist(), "radius": 0.5},
                                         {"kind": "drag", "center": m[1].tolist(), "radius": 0.5}]}
    edited, report = arap_gs.deform(scene, recipe)
    np.testing.assert_allclose(edited.means, scene.means, atol=1e-6)
    np.testing.assert_allclose(edited.rotations, scene.rotations, atol=1e-6)
    np.testing.assert_allclose(edited.f_rest, scene.f_rest, atol=1e-6)
    np.testing.assert_array_equal(edited.log_scales, scene.log_scales)
    assert report["moved_gaussians"] == 0


def bend_recipe(scene, degrees=60.0, **extra):
    """Anchor the left end of a bar, rotate and lift its right end."""
    m = scene.means
    lo, hi = m.min(0), m.max(0)
    left = [float(lo[0] + 0.1), 0.0, 0.0]
    right = [float(hi[0] - 0.1), 0.0, 0.0]
    recipe = {"nodes": 1500, "handles": [
        {"kind": "anchor", "center": left, "radius": 0.25},
        {"kind": "drag", "center": right, "radius": 0.25, "translate": [0.0, 0.4, 0.0],
         "rotate": {"axis": [0, 0, 1], "degrees": degrees}}]}
    recipe.update(extra)
    return recipe


def test_constraints_are_met_and_the_energy_never_rises():
    scene = bar_scene(4000)
    recipe = bend_recipe(scene)
    d = arap_gs.Deformer(scene, recipe)
    report = d.solve()
    e = np.array([report["initial_energy"]] + report["energy"])
    assert (np.diff(e) <= 1e-12 * e[0]).all()
    rest, pos = d.node_rest, d.node_positions
    h = recipe["handles"][1]
    c = np.array(h["center"])
    inside = np.linalg.norm(rest - c, axis=1) <= h["radius"]
    a = np.radians(h["rotate"]["degrees"])
    R = np.array([[np.cos(a), -np.sin(a), 0], [np.sin(a), np.cos(a), 0], [0, 0, 1]])
    np.testing.assert_allclose(pos[inside], c + h["translate"] + (rest[inside] - c) @ R.T, atol=1e-12)
    anchored = np.linalg.norm(rest - np.array(recipe["handles"][0]["center"]), axis=1) <= 0.25
    np.testing.assert_array_equal(pos[anchored], rest[anchored])
    assert report["constrained_nodes"] == int(inside.sum() + anchored.sum())
    assert [h["nodes"] for h in report["handles"]] == [int(anchored.sum()), int(inside.sum())]


def test_rotating_an_end_rotates_its_gaussians_and_their_sh():
    scene = bar_scene(4000, degree=1)
    edited, _ = arap_gs.deform(scene, bend_recipe(scene, degrees=90.0))
    tip = scene.means[:, 0] > 0.9
    R_tip = quat_to_matrix(edited.rotations[tip])
    z90 = np.array([[0, -1, 0], [1, 0, 0], [0, 0, 1.0]])
    assert np.abs(R_tip - z90).max() < 0.05, "Gaussians at the dragged end turn with it"
    base = scene.means[:, 0] < -0.9
    np.testing.assert_allclose(edited.means[base], scene.means[base], atol=2e-3)


def test_gaussians_outside_the_region_are_bit_identical():
    scene = bar_scene(4000)
    region = {"box_min": [0.0, -1, -1], "box_max": [1.5, 1, 1]}
    m = scene.means
    recipe = {"nodes": 1000, "region": region, "handles": [
        {"kind": "anchor", "center": [0.1, 0, 0], "radius": 0.15},
        {"kind": "drag", "center": [0.9, 0, 0], "radius": 0.15, "translate": [0, 0.3, 0]}]}
    edited, report = arap_gs.deform(scene, recipe)
    outside = m[:, 0] < 0.0
    for name in ["means", "rotations", "log_scales", "f_rest", "f_dc", "opacity"]:
        assert getattr(edited, name)[outside].tobytes() == getattr(scene, name)[outside].tobytes()
    assert report["region"]["gaussians"] == int((~outside).sum())
    assert np.abs(edited.means[~outside] - m[~outside]).max() > 0.2


def test_the_same_recipe_gives_the_same_bytes_for_any_thread_count(tmp_path):
    scene_path = tmp_path / "bar.ply"
    scene = bar_scene(3000, degree=3)
    arap_gs.save_ply(scene, scene_path)
    recipe_path = tmp_path / "edit.json"
    recipe_path.write_text(json.dumps(bend_recipe(scene)))
    outputs = []
    for threads in ["2", "2", "1"]:
        out = tmp_path / f"out{len(outputs)}.ply"
        env = dict(os.environ, OMP_NUM_THREADS=threads, PYTHONPATH=str(ROOT / "addon"))
        subprocess.run([sys.executable, "-m", "arap_gs", "deform", str(scene_path), "--recipe", str(recipe_path),
                        "-o", str(out)], check=True, env=env, capture_output=True)
        outputs.append(out.read_bytes())
    assert outputs[0] == outputs[1] == outputs[2]


def test_disconnected_pieces_are_pinned_or_follow_and_reported():
    a = bar_scene(2000, seed=1)
    far = bar_scene(500, seed=2).means + np.array([3.0, 0.0, 0.0])  # nearest to the drag handle
    scene = arap_gs.scene_from_arrays(
        means=np.concatenate([a.means, far]), f_dc=np.zeros((2500, 3)), opacity=np.zeros(2500),
        log_scales=np.full((2500, 3), -4.0), rotations=np.tile([1.0, 0, 0, 0], (2500, 1)))
    recipe = {"nodes": 1200, "handles": [
        {"kind": "anchor", "center": [-0.9, 0, 0], "radius": 0.2},
        {"kind": "drag", "center": [0.9, 0, 0], "radius": 0.2, "translate": [0, 0.5, 0]}]}
    edited, report = arap_gs.deform(scene, recipe)
    assert report["graph"]["pieces"] == 2 and report["pieces"]["pinned"] == 1
    assert any("have no handle" in w for w in report["warnings"])
    np.testing.assert_allclose(edited.means[2000:], scene.means[2000:], atol=1e-6)
    recipe["free_pieces"] = "follow"
    edited, report = arap_gs.deform(scene, recipe)
    assert report["pieces"]["following"] == 1
    np.testing.assert_allclose(edited.means[2000:], scene.means[2000:] + [0, 0.5, 0], atol=1e-5)


def test_a_handle_without_nodes_takes_the_nearest_one():
    scene = bar_scene(2000)
    recipe = {"nodes": 500, "handles": [{"kind": "anchor", "center": [-0.9, 0, 0], "radius": 0.2},
                                        {"kind": "drag", "center": [0.95, 0.5, 0], "radius": 0.01,
                                         "translate": [0, 0.1, 0]}]}
    report = arap_gs.Deformer(scene, recipe).solve()
    assert report["handles"][1]["nodes"] == 1
    assert any("handle 1 (radius 0.010000) contains no node" in w for w in report["warnings"])


def test_a_resolve_with_moved_handles_reuses_the_factorisation():
    scene = bar_scene(3000)
    recipe = bend_recipe(scene, degrees=20.0)
    d = arap_gs.Deformer(scene, recipe)
    assert d.solve()["refactorised"] is True
    handles = recipe["handles"]
    handles[1]["rotate"]["degrees"] = 35.0
    second = d.solve(handles)
    assert second["refactorised"] is False and second["start"] == "previous"
    handles[1]["radius"] = 0.3
    assert d.solve(handles)["refactorised"] is True
    out = scene.copy()
    d.apply(out, positions_only=True)
    np.testing.assert_array_equal(out.rotations, scene.rotations)
    assert np.abs(out.means - scene.means).max() > 0.1


@pytest.mark.parametrize("interpolation", ["rigid", "affine", "adaptive", "paper"])
def test_apply_parts_write_what_they_say(interpolation):
    """'positions' writes means; 'pose' means, rotations and log-scales as 'all' does, SH untouched."""
    scene = bar_scene(3000)
    recipe = dict(bend_recipe(scene, degrees=40.0), interpolation=interpolation)
    d = arap_gs.Deformer(scene, recipe)
    d.solve()
    full, pose, positions = scene.copy(), scene.copy(), scene.copy()
    d.apply(full)
    d.apply(pose, part="pose")
    d.apply(positions, part="positions")
    for field in ("means", "rotations", "log_scales"):
        np.testing.assert_array_equal(getattr(pose, field), getattr(full, field), err_msg=field)
    np.testing.assert_array_equal(pose.f_rest, scene.f_rest)
    assert np.abs(full.f_rest - scene.f_rest).max() > 1e-3  # the bend does rotate the SH
    np.testing.assert_array_equal(positions.means, full.means)
    for field in ("rotations", "log_scales", "f_rest"):
        np.testing.assert_array_equal(getattr(positions, field), getattr(scene, field), err_msg=field)
    with pytest.raises(ValueError, match="part must be 'all', 'pose' or 'positions'"):
        d.apply(full, part="colours")


def test_affine_mode_stretches_covariances_rigid_mode_keeps_sizes():
    scene = bar_scene(4000, length=2.0)
    recipe = {"nodes": 1500, "handles": [
        {"kind": "drag", "center": [-0.9, 0, 0], "radius": 0.2, "translate": [-0.5, 0, 0]},
        {"kind": "drag", "center": [0.9, 0, 0], "radius": 0.2, "translate": [0.5, 0, 0]}]}
    middle = np.abs(scene.means[:, 0]) < 0.3
    rigid, _ = arap_gs.deform(scene, dict(recipe, interpolation="rigid"))
    np.testing.assert_allclose(rigid.log_scales, scene.log_scales, atol=1e-6)
    recipe["interpolation"] = "affine"
    affine, _ = arap_gs.deform(scene, recipe)
    stretch = np.sqrt(covariances(affine)[middle, 0, 0] / covariances(scene)[middle, 0, 0])
    gap = np.ptp(affine.means[middle, 0]) / np.ptp(scene.means[middle, 0])
    assert 1.2 < np.median(stretch) and abs(np.median(stretch) - gap) < 0.1, (np.median(stretch), gap)
    assert np.abs(covariances(affine)[middle, 1, 1] / covariances(scene)[middle, 1, 1] - 1).max() < 0.2


def test_progress_is_reported_and_cancellation_leaves_the_scene_untouched():
    scene = bar_scene(2000)
    before = scene.means.copy()
    stages = []
    arap_gs.deform(scene, bend_recipe(scene), progress=lambda s, f: stages.append(s))
    assert {"graph", "binding", "factorisation", "solve", "interpolation"} <= set(stages)
    with pytest.raises(arap_gs.Cancelled):
        arap_gs.deform(scene, bend_recipe(scene), out=scene, progress=lambda s, f: s == "solve")
    np.testing.assert_array_equal(scene.means, before)


@pytest.mark.parametrize("recipe, message", [
    ({"nodez": 3}, "recipe: unknown key 'nodez'"),
    ({"nodes": 1}, r"recipe.nodes: must be in 2..2147483648, got 1"),
    ({"k": 2.5}, "recipe.k: must be an integer"),
    ({"weights": "cot"}, "recipe.weights: must be one of gaussian, uniform"),
    ({"interpolation": "linear"}, "recipe.interpolation: must be one of adaptive, affine, paper, rigid"),
    ({"temperature": 0}, "recipe.temperature: must be > 0"),
    ({"region": {"box_min": [0, 0, 0]}}, "recipe.region: needs 'box_min' and 'box_max'"),
    ({"region": {"box_min": [1, 0, 0], "box_max": [0, 1, 1]}}, "box_min must be <= box_max"),
    ({"handles": {}}, "recipe.handles: must be an array"),
    ({"handles": [{"center": [0, 0, 0], "radius": 1}]}, r"recipe.handles\[0\]: needs 'kind'"),
    ({"handles": [{"kind": "pull", "center": [0, 0, 0], "radius": 1}]}, r"handles\[0\].kind: must be one of anchor, drag"),
    ({"handles": [{"kind": "drag", "center": [0, 0], "radius": 1}]}, r"handles\[0\].center: must be an array of 3 numbers"),
    ({"handles": [{"kind": "drag", "center": [0, 0, 0], "radius": -1}]}, r"handles\[0\].radius: must be >= 0"),
    ({"handles": [{"kind": "anchor", "center": [0, 0, 0], "radius": 1, "translate": [1, 0, 0]}]}, "an anchor keeps its nodes fixed"),
    ({"handles": [{"kind": "drag", "center": [0, 0, 0], "radius": 1, "rotate": {"axis": [0, 0, 0], "degrees": 3}}]}, r"rotate.axis: must not be zero"),
    ({"handles": [{"kind": "drag", "center": [0, 0, 0], "radius": 1, "rotate": {"degrees": 3}}]}, "needs 'axis' and 'degrees'"),
    ({"handles": [{"kind": "drag", "center": [0, 0, 0], "radius": 1, "scale": [1, 0, 1]}]}, "scale: must be positive"),
    ({"handles": [{"kind": "drag", "center": [0, 0, 0], "radius": 1, "translate": [1, "a", 0]}]}, r"translate\[1\]: must be a number"),
])
def test_recipe_errors_name_the_key(recipe, message):
    with pytest.raises(ValueError, match=message):
        arap_gs.validate_recipe(recipe)


def test_recipe_files_and_defaults(tmp_path):
    full = arap_gs.validate_recipe({})
    assert (full["nodes"], full["k"], full["k_interp"], full["iterations"]) == (16384, 32, 8, 16)
    assert (full["weights"], full["interpolation"], full["seed"]) == ("gaussian", "adaptive", 0)
    path = tmp_path / "r.json"
    path.write_text("{not json")
    with pytest.raises(ValueError, match="r.json: not valid JSON"):
        arap_gs.load_recipe(path)
    with pytest.raises(ValueError, match="missing.json: recipe not found"):
        arap_gs.load_recipe(tmp_path / "missing.json")
    with pytest.raises(ValueError, match="recipe: cannot be written as JSON"):
        arap_gs.validate_recipe({"nodes": float("nan")})


@pytest.mark.parametrize("rotate", [{"axis": [0.3, 1.0, -0.2], "degrees": 35.0},
                                    {"quaternion": [0.9537169501352666, 7.9e-17, -0.30070580144833514, -3.9e-16]},
                                    {"quaternion": [2.0, 0.1, -0.4, 0.3]}])
def test_a_spelled_out_recipe_deforms_exactly_like_its_source(tmp_path, rotate):
    """validate_recipe / load_recipe are idempotent, and their output edits bit for bit like the input."""
    scene = bar_scene(2000)
    recipe = bend_recipe(scene, degrees=30.0)
    recipe["handles"][1]["rotate"] = rotate
    spelled = arap_gs.validate_recipe(recipe)
    assert arap_gs.validate_recipe(spelled) == spelled
    path = tmp_path / "r.json"
    path.write_text(json.dumps(recipe))
    assert arap_gs.load_recipe(path) == spelled
    direct, _ = arap_gs.deform(scene, recipe)
    for other in (spelled, arap_gs.load_recipe(path)):
        again, _ = arap_gs.deform(scene, other)
        for field in ("means", "rotations", "f_rest"):
            np.testing.assert_array_equal(getattr(again, field), getattr(direct, field), err_msg=field)


def test_scene_and_output_errors():
    scene = bar_scene(100)
    with pytest.raises(ValueError, match="the edit region contains 0 Gaussians"):
        arap_gs.deform(scene, {"region": {"box_min": [5, 5, 5], "box_max": [6, 6, 6]}})
    broken = scene.copy()
    m = broken.means
    m[3, 1] = np.nan
    with pytest.raises(ValueError, match="1 position values in the edit region are NaN or Inf"):
        arap_gs.deform(broken, {"nodes": 50})
    d = arap_gs.Deformer(scene, {"nodes": 50})
    d.solve()
    with pytest.raises(ValueError, match="apply: output scene has 10 Gaussians"):
        d.apply(bar_scene(10))


def test_transform_scene_similarity_general_and_mirror():
    rng = np.random.default_rng(9)
    scene = random_scene(200, degree=2, seed=9)
    R = random_rotation(rng)
    M = rigid_transform(2.0 * R, [1, 2, 3])
    out = arap_gs.transform_scene(scene.copy(), M)
    np.testing.assert_allclose(out.means, scene.means @ (2 * R).T + [1, 2, 3], rtol=1e-5, atol=1e-5)
    np.testing.assert_allclose(out.log_scales, scene.log_scales + np.log(2.0), atol=1e-5)
    A = np.diag([2.0, 1.0, 0.5]) @ R
    out = arap_gs.transform_scene(scene.copy(), rigid_transform(A, [0, 0, 0]))
    np.testing.assert_allclose(covariances(out), A @ covariances(scene) @ A.T, rtol=1e-4, atol=1e-12)
    with pytest.raises(ValueError, match="mirrors"):
        arap_gs.transform_scene(scene, rigid_transform(np.diag([-1.0, 1, 1]), [0, 0, 0]))
    with pytest.raises(ValueError, match="singular"):
        arap_gs.transform_scene(scene, rigid_transform(np.zeros((3, 3)), [0, 0, 0]))
    bad = np.eye(4)
    bad[3, 0] = 1
    with pytest.raises(ValueError, match="last row must be"):
        arap_gs.transform_scene(scene, bad)
