"""Blender 5.3's built-in splat attributes <-> Scene (arap_gs.splat_attributes), against
numpy written from Blender's documented conventions."""

import numpy as np
import pytest

import arap_gs
from arap_gs import splat_attributes as sa
from conftest import data_file


def random_scene(n=500, degree=3, seed=0):
    rng = np.random.default_rng(seed)
    m = sa.SH_PER_CHANNEL[degree]
    return arap_gs.scene_from_arrays(
        rng.normal(size=(n, 3)).astype(np.float32), rng.normal(size=(n, 3)).astype(np.float32),
        rng.normal(scale=4, size=n).astype(np.float32), rng.normal(-4, 1, size=(n, 3)).astype(np.float32),
        rng.normal(size=(n, 4)).astype(np.float32) * 3,  # not unit: the stored norm is kept by exact columns
        rng.normal(size=(n, 3 * m)).astype(np.float32) if m else None)


def converted(scene):
    m = scene.f_rest.shape[1] // 3
    return sa.to_splat_attributes(scene, sa.new_buffers(scene.count, m)), m


@pytest.mark.parametrize("degree", [0, 1, 2, 3])
def test_builtins_follow_blenders_conventions(degree):
    scene = random_scene(degree=degree)
    b, m = converted(scene)
    np.testing.assert_array_equal(b["position"], scene.means)
    q = scene.rotations.astype(np.float64)
    np.testing.assert_allclose(b["rotation"], q / np.linalg.norm(q, axis=1, keepdims=True), atol=6e-8, rtol=0)
    np.testing.assert_allclose(b["scale"], np.exp(scene.log_scales.astype(np.float64)), rtol=1.2e-7)
    np.testing.assert_array_equal(b["base"][:, :3], scene.f_dc)
    np.testing.assert_allclose(b["base"][:, 3], 1 / (1 + np.exp(-scene.opacity.astype(np.float64))), atol=6e-8)
    for k in range(m):  # radiance:sh_k = (f_rest_k, f_rest_{k+M}, f_rest_{k+2M})
        np.testing.assert_array_equal(b["sh"][k], scene.f_rest[:, [k, m + k, 2 * m + k]])
    np.testing.assert_array_equal(b["exact_rotation"], scene.rotations)
    np.testing.assert_array_equal(b["exact_log_scale"], scene.log_scales)
    np.testing.assert_array_equal(b["exact_opacity"], scene.opacity)


def test_round_trip_with_exact_columns_is_bit_exact():
    scene = random_scene()
    b, _ = converted(scene)
    back, ignored = sa.scene_from_splat_attributes(b)
    assert ignored == {"rotation": 0, "log_scale": 0, "opacity": 0}
    for field in ("means", "rotations", "log_scales", "f_dc", "opacity", "f_rest"):
        np.testing.assert_array_equal(getattr(back, field), getattr(scene, field), err_msg=field)


def test_round_trip_without_exact_columns_keeps_what_the_builtins_hold():
    scene = random_scene()
    b, _ = converted(scene)
    builtin = {k: v for k, v in b.items() if k in sa.BUILTIN}
    back, ignored = sa.scene_from_splat_attributes(builtin)
    assert ignored == {"rotation": 0, "log_scale": 0, "opacity": 0}
    np.testing.assert_array_equal(back.means, scene.means)
    np.testing.assert_array_equal(back.f_rest, scene.f_rest)
    np.testing.assert_array_equal(back.rotations, b["rotation"])  # unit: the norm is not recoverable
    np.testing.assert_allclose(back.log_scales, np.log(b["scale"].astype(np.float64)), atol=1e-6)
    alpha = np.clip(b["base"][:, 3].astype(np.float64), 1e-7, 1 - 1e-7)
    np.testing.assert_allclose(back.opacity, np.log(alpha / (1 - alpha)), atol=1e-5)
    # What is drawn is unchanged: the same alphas and scales as the built-ins.
    np.testing.assert_allclose(1 / (1 + np.exp(-back.opacity.astype(np.float64))), b["base"][:, 3], atol=1.5e-7)


def test_a_changed_builtin_wins_over_its_exact_column():
    scene = random_scene(n=50)
    b, _ = converted(scene)
    b["rotation"][3] = [0.0, 0.0, 1.0, 0.0]
    b["rotation"][7] = -b["rotation"][7]  # the same rotation: still agrees
    b["scale"][5, 1] *= 1.01
    b["base"][9, 3] = 0.25
    back, ignored = sa.scene_from_splat_attributes(b)
    assert ignored == {"rotation": 1, "log_scale": 1, "opacity": 1}
    np.testing.assert_array_equal(back.rotations[3], [0.0, 0.0, 1.0, 0.0])
    np.testing.assert_array_equal(back.rotations[7], scene.rotations[7])
    np.testing.assert_allclose(back.log_scales[5], np.log(b["scale"][5].astype(np.float64)), atol=1e-6)
    assert back.opacity[9] == pytest.approx(np.log(0.25 / 0.75), abs=1e-6)
    untouched = np.setdiff1d(np.arange(50), [3, 5, 9])
    np.testing.assert_array_equal(back.rotations[untouched], scene.rotations[untouched])
    np.testing.assert_array_equal(back.log_scales[untouched], scene.log_scales[untouched])
    np.testing.assert_array_equal(back.opacity[untouched], scene.opacity[untouched])


def test_saturated_alpha_and_zero_scale_are_clamped_to_finite_values():
    scene = random_scene(n=4, degree=0)
    b, _ = converted(scene)
    b = {k: v for k, v in b.items() if k in sa.BUILTIN}
    b["base"][:, 3] = [0.0, 1.0, 0.5, 1e-9]
    b["scale"][0] = 0.0
    b["rotation"][1] = 0.0
    back, _ = sa.scene_from_splat_attributes(b)
    assert np.isfinite(back.opacity).all() and np.isfinite(back.log_scales).all()
    np.testing.assert_allclose(back.opacity, [np.log(1e-7 / (1 - 1e-7)), np.log((1 - 1e-7) / 1e-7), 0.0,
                                              np.log(1e-7 / (1 - 1e-7))], atol=1e-4)
    assert back.log_scales[0, 0] == pytest.approx(np.log(np.finfo(np.float32).tiny), rel=1e-6)


def test_zero_quaternion_is_drawn_as_identity():
    scene = random_scene(n=3, degree=0)
    rotations = scene.rotations.copy()
    rotations[1] = 0.0
    scene.rotations = rotations
    b, _ = converted(scene)
    np.testing.assert_array_equal(b["rotation"][1], [1.0, 0.0, 0.0, 0.0])
    back, ignored = sa.scene_from_splat_attributes(b)
    assert ignored["rotation"] == 0 and np.array_equal(back.rotations[1], [0.0, 0.0, 0.0, 0.0])


def test_real_capture_round_trip():
    scene = arap_gs.load_ply(data_file("fruit_drops/fruit_drops_minimal.ply"))
    b, m = converted(scene)
    assert m == 15
    back, ignored = sa.scene_from_splat_attributes(b, has_normals=True)
    assert sum(ignored.values()) == 0
    for field in ("means", "rotations", "log_scales", "f_dc", "opacity", "f_rest"):
        np.testing.assert_array_equal(getattr(back, field), getattr(scene, field), err_msg=field)


def test_bad_buffers_are_named():
    scene = random_scene(n=10, degree=1)
    with pytest.raises(ValueError, match=r"rotation: expected shape \(10, 4\), got \(10, 3\)"):
        sa.to_splat_attributes(scene, {"rotation": np.empty((10, 3), np.float32)})
    with pytest.raises(ValueError, match="sh: expected shape"):
        sa.to_splat_attributes(scene, {"sh": np.empty((8, 10, 3), np.float32)})
    with pytest.raises(ValueError, match="position: expected float32, got float64"):
        sa.to_splat_attributes(scene, {"position": np.empty((10, 3))})
    with pytest.raises(ValueError, match="C-contiguous"):
        sa.to_splat_attributes(scene, {"position": np.empty((3, 10), np.float32).T})
    with pytest.raises(ValueError, match="unknown attributes"):
        sa.to_splat_attributes(scene, {"radius": np.empty(10, np.float32)})
    with pytest.raises(ValueError, match="degree 4 is not supported"):
        sa.sh_degree_of(24)
    b, _ = converted(scene)
    with pytest.raises(ValueError, match="missing base"):
        sa.scene_from_splat_attributes({k: v for k, v in b.items() if k != "base"})
    arrays = dict(b)
    arrays.pop("rotation")
    core = arap_gs.native.core()
    with pytest.raises(ValueError, match="needs its built-in"):
        core.blender_splats_to_scene(scene, exact_rotation=b["exact_rotation"])
    readonly = np.empty((10, 3), np.float32)
    readonly.flags.writeable = False
    with pytest.raises(ValueError, match="read-only"):
        sa.to_splat_attributes(scene, {"position": readonly})


@pytest.mark.parametrize("degree", [1, 2, 3])
def test_sh_planes_in_groups_are_the_whole_conversion(degree):
    scene = random_scene(degree=degree)
    whole, m = converted(scene)
    groups = [(first, min(m, first + 2)) for first in range(0, m, 2)]  # groups of two, the last maybe one
    target = sa.new_scene(scene.count, degree, False)
    target.f_rest = np.zeros_like(scene.f_rest)
    for first, end in groups:
        part = np.empty((end - first, scene.count, 3), np.float32)
        sa.to_splat_attributes(scene, {"sh": part}, sh_first=first)
        np.testing.assert_array_equal(part, whole["sh"][first:end])
        sa.fill_scene_from_splat_attributes(target, {"sh": part}, sh_first=first)
    np.testing.assert_array_equal(target.f_rest, scene.f_rest)


def test_attributes_filled_one_at_a_time_are_the_whole_conversion():
    scene = random_scene()
    b, m = converted(scene)
    b["exact_opacity"][:7] += 0.5  # stale exact values: the built-in's are used and counted
    whole, ignored_whole = sa.scene_from_splat_attributes(b)
    target = sa.new_scene(scene.count, 3, False)
    ignored = {"rotation": 0, "log_scale": 0, "opacity": 0}
    for names in (("position",), ("rotation", "exact_rotation"), ("scale", "exact_log_scale"),
                  ("base", "exact_opacity"), ("sh",)):
        for key, value in sa.fill_scene_from_splat_attributes(target, {n: b[n] for n in names}).items():
            ignored[key] += value
    assert ignored == ignored_whole and ignored["opacity"] == 7
    for field in ("means", "rotations", "log_scales", "f_dc", "opacity", "f_rest"):
        np.testing.assert_array_equal(getattr(target, field), getattr(whole, field), err_msg=field)


def test_sh_plane_ranges_are_checked():
    scene = random_scene(n=10, degree=3)
    with pytest.raises(ValueError, match=r"sh: expected shape \(5, 10, 3\)"):
        sa.to_splat_attributes(scene, {"sh": np.empty((6, 10, 3), np.float32)}, sh_first=10)
    with pytest.raises(ValueError, match="sh_first: expected 0..15, got 16"):
        sa.to_splat_attributes(scene, {"sh": np.empty((1, 10, 3), np.float32)}, sh_first=16)
    with pytest.raises(ValueError, match=r"sh: expected shape \(15, 10, 3\)"):  # without sh_first: every plane
        sa.to_splat_attributes(scene, {"sh": np.empty((5, 10, 3), np.float32)})


@pytest.mark.parametrize("field, first, count", [("f_rest", 3, 7), ("f_rest", 0, 45), ("rotations", 1, 3),
                                                 ("opacity", 0, 1), ("means", 0, 3), ("normals", 2, 1)])
def test_scene_columns_as_rows_are_the_transposed_columns(field, first, count):
    rng = np.random.default_rng(3)
    n = 2500  # more than one block of Gaussians
    scene = arap_gs.scene_from_arrays(*(rng.normal(size=s).astype(np.float32) for s in
                                        ((n, 3), (n, 3), (n,), (n, 3), (n, 4), (n, 45))),
                                      normals=rng.normal(size=(n, 3)).astype(np.float32))
    core = arap_gs.native.core()
    columns = np.asarray(getattr(scene, field)).reshape(n, -1)
    rows = np.empty((count, n), np.float32)
    core.scene_columns_to_rows(scene, field, first, rows)
    np.testing.assert_array_equal(rows, columns[:, first:first + count].T)
    before = columns.copy()
    new_rows = rng.normal(size=(count, n)).astype(np.float32)
    core.rows_to_scene_columns(scene, field, first, new_rows)
    after = np.asarray(getattr(scene, field)).reshape(n, -1)
    np.testing.assert_array_equal(after[:, first:first + count], new_rows.T)
    untouched = np.ones(after.shape[1], bool)
    untouched[first:first + count] = False
    np.testing.assert_array_equal(after[:, untouched], before[:, untouched])


def test_scene_column_rows_are_checked():
    scene = random_scene(n=10, degree=3)
    core = arap_gs.native.core()
    with pytest.raises(ValueError, match=r"components 40 \.\. 46 of an attribute with 45"):
        core.scene_columns_to_rows(scene, "f_rest", 40, np.empty((7, 10), np.float32))
    with pytest.raises(ValueError, match="the scene has no normals"):
        core.scene_columns_to_rows(scene, "normals", 0, np.empty((3, 10), np.float32))
    with pytest.raises(ValueError, match="attribute: expected means, .* got 'colour'"):
        core.rows_to_scene_columns(scene, "colour", 0, np.empty((1, 10), np.float32))
    with pytest.raises(ValueError, match=r"rows: expected shape \(2, 10\), got \(2, 9\)"):
        core.rows_to_scene_columns(scene, "f_dc", 0, np.empty((2, 9), np.float32))
    with pytest.raises(ValueError, match="rows: expected float32"):
        core.rows_to_scene_columns(scene, "f_dc", 0, np.empty((2, 10)))
