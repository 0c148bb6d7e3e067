"""Handle empties as recipe handles (arap_gs.bridge.handles), without Blender.

References: scipy's Rotation for quaternions, scipy.linalg.sqrtm for the polar factor, and the
drag's own matrix ``current @ inv(rest) @ p`` for what a recipe handle does to points.
"""

import json

import numpy as np
import pytest
import scipy.linalg
from scipy.spatial.transform import Rotation

from arap_gs.bridge import handles as bh


def pose(translation=(0.0, 0.0, 0.0), rotation=None, scale=(1.0, 1.0, 1.0)):
    """A Blender-style local matrix T @ R @ diag(scale) (R a scipy Rotation or None)."""
    m = np.eye(4)
    linear = np.diag(np.asarray(scale, dtype=np.float64))
    if rotation is not None:
        linear = rotation.as_matrix() @ linear
    m[:3, :3] = linear
    m[:3, 3] = translation
    return m


def wxyz(rotation):
    """scipy's quaternion (x, y, z, w) as (w, x, y, z) with w >= 0 (any sign when w == 0)."""
    x, y, z, w = rotation.as_quat()
    q = np.array([w, x, y, z])
    return -q if w < 0 else q


def shepperd_case(R):
    """Which of Shepperd's four candidates is largest: 0 trace, 1..3 the diagonal entries."""
    return int(np.argmax([np.trace(R), R[0, 0], R[1, 1], R[2, 2]]))


# ---------------------------------------------------------------- rest_radius


def test_rest_radius_is_display_size_times_the_mean_rest_scale():
    rot = Rotation.from_rotvec([0.3, -1.1, 0.7])
    assert bh.rest_radius(0.5, pose((4, 5, 6), rot, (1.0, 2.0, 3.0))) == pytest.approx(0.5 * 2.0, rel=1e-12)
    assert bh.rest_radius(2.0, pose((-1, 0, 9), rot, (0.25, 0.25, 0.25))) == pytest.approx(0.5, rel=1e-12)
    assert bh.rest_radius(1.5, np.eye(4)) == pytest.approx(1.5, rel=1e-12)
    assert isinstance(bh.rest_radius(1, np.eye(4)), float)


# ---------------------------------------------------------------- matrix_to_quaternion


def test_quaternion_matches_scipy_for_random_rotations():
    rotations = Rotation.random(500, random_state=1)
    cases = set()
    for rot in rotations:
        R = rot.as_matrix()
        cases.add(shepperd_case(R))
        q = bh.matrix_to_quaternion(R)
        assert q[0] >= 0
        assert np.linalg.norm(q) == pytest.approx(1.0, abs=1e-12)
        np.testing.assert_allclose(q, wxyz(rot), atol=1e-12)
    assert cases == {0, 1, 2, 3}  # random rotations reach every branch


@pytest.mark.parametrize("rotvec, case", [
    ([0.2, -0.1, 0.3], 0),                     # small angle: the trace is largest
    ([np.pi - 1e-3, 0.0, 0.0], 1),             # close to a half turn about x: R[0, 0]
    ([0.0, np.pi - 1e-3, 0.0], 2),             # ... about y: R[1, 1]
    ([0.0, 0.0, np.pi - 1e-3], 3),             # ... about z: R[2, 2]
    ([0.3, 0.2, 0.1], 0),
    (2.9 * np.array([0.9, 0.3, 0.3]) / np.linalg.norm([0.9, 0.3, 0.3]), 1),
    (2.9 * np.array([0.2, -0.95, 0.2]) / np.linalg.norm([0.2, -0.95, 0.2]), 2),
    (2.9 * np.array([-0.3, 0.1, 0.9]) / np.linalg.norm([-0.3, 0.1, 0.9]), 3),
])
def test_each_shepperd_case_matches_scipy(rotvec, case):
    rot = Rotation.from_rotvec(rotvec)
    R = rot.as_matrix()
    assert shepperd_case(R) == case  # the input exercises the intended branch
    np.testing.assert_allclose(bh.matrix_to_quaternion(R), wxyz(rot), atol=1e-12)


@pytest.mark.parametrize("angle", [np.pi - 1e-4, np.pi - 1e-7, np.pi - 1e-10])
@pytest.mark.parametrize("axis", [[1, 0, 0], [0, 1, 0], [0, 0, 1], [1, -2, 0.5], [-0.3, 0.4, 2.0]])
def test_small_w_near_a_half_turn(angle, axis):
    axis = np.asarray(axis, dtype=np.float64) / np.linalg.norm(axis)
    rot = Rotation.from_rotvec(angle * axis)
    q = bh.matrix_to_quaternion(rot.as_matrix())
    expected = wxyz(rot)
    assert 0 < expected[0] < 1e-4
    assert q[0] >= 0
    np.testing.assert_allclose(q, expected, atol=1e-12)


@pytest.mark.parametrize("axis", [[1, 0, 0], [0, 1, 0], [0, 0, 1], [1, 1, 0], [0.2, -0.5, 0.8]])
def test_half_turn_has_w_zero_and_the_right_axis(axis):
    axis = np.asarray(axis, dtype=np.float64) / np.linalg.norm(axis)
    R = Rotation.from_rotvec(np.pi * axis).as_matrix()
    q = bh.matrix_to_quaternion(R)
    assert abs(q[0]) < 1e-12
    # w == 0: q and -q are both w >= 0; either is the rotation.
    assert abs(np.dot(q[1:], axis)) == pytest.approx(1.0, abs=1e-12)


def test_negative_w_is_flipped_to_the_same_rotation():
    q_neg = np.array([-0.6, 0.48, 0.0, 0.64])  # w x y z, unit, w < 0
    rot = Rotation.from_quat([q_neg[1], q_neg[2], q_neg[3], q_neg[0]])
    q = bh.matrix_to_quaternion(rot.as_matrix())
    np.testing.assert_allclose(q, -q_neg, atol=1e-12)


def test_identity():
    np.testing.assert_allclose(bh.matrix_to_quaternion(np.eye(3)), [1, 0, 0, 0], atol=0)


# ---------------------------------------------------------------- polar


def test_polar_factors_random_matrices():
    rng = np.random.default_rng(2)
    for _ in range(100):
        A = rng.normal(size=(3, 3))
        if np.linalg.det(A) < 0:
            A[0] = -A[0]
        R, P = bh.polar(A)
        np.testing.assert_allclose(R @ R.T, np.eye(3), atol=1e-12)
        assert np.linalg.det(R) == pytest.approx(1.0, abs=1e-12)
        np.testing.assert_allclose(P, P.T, atol=1e-12)
        assert np.linalg.eigvalsh(P).min() >= -1e-12
        np.testing.assert_allclose(R @ P, A, atol=1e-12)
        # The unique symmetric factor: P = sqrt(A^T A).
        np.testing.assert_allclose(P, scipy.linalg.sqrtm(A.T @ A).real, atol=1e-9)


def test_polar_of_rotation_times_axis_scale():
    rot = Rotation.from_rotvec([0.4, 1.2, -0.3]).as_matrix()
    R, P = bh.polar(rot @ np.diag([0.5, 2.0, 3.0]))
    np.testing.assert_allclose(R, rot, atol=1e-12)
    np.testing.assert_allclose(P, np.diag([0.5, 2.0, 3.0]), atol=1e-12)


@pytest.mark.parametrize("linear", [
    np.diag([-1.0, 1.0, 1.0]),
    np.diag([2.0, 0.5, -3.0]),
    Rotation.from_rotvec([0.3, 0.2, 0.1]).as_matrix() @ np.diag([1.0, -1.0, 1.0]),
])
def test_polar_rejects_a_mirror(linear):
    with pytest.raises(ValueError, match=r"a handle is mirrored \(negative scale\); ARAP handles cannot mirror"):
        bh.polar(linear)


def test_polar_of_a_flattened_matrix_is_not_a_mirror():
    # det = 0 is not a mirror; the documented result (R a rotation, P PSD, R @ P = A) exists.
    failures = 0
    for seed in range(20):
        A = Rotation.random(random_state=seed).as_matrix() @ np.diag([1.0, 0.5, 0.0])
        try:
            R, P = bh.polar(A)
        except ValueError:
            failures += 1
            continue
        assert np.linalg.det(R) == pytest.approx(1.0, abs=1e-12)
        np.testing.assert_allclose(R @ P, A, atol=1e-12)
    assert failures == 0


# ---------------------------------------------------------------- drag_parameters

REST_CENTER = np.array([0.4, -1.2, 2.5])
REST_SCALE = np.array([0.5, 1.5, 3.0])  # non-uniform, along the splat's axes (as placed handles are)


def test_translation_only():
    translate, q, scale, warnings = bh.drag_parameters(pose(REST_CENTER, None, REST_SCALE),
                                                       pose(REST_CENTER + [1, -2, 0.5], None, REST_SCALE))
    np.testing.assert_allclose(translate, [1, -2, 0.5], atol=1e-12)
    np.testing.assert_allclose(q, [1, 0, 0, 0], atol=1e-12)
    np.testing.assert_allclose(scale, [1, 1, 1], atol=1e-12)
    assert warnings == []


def test_rotation_of_an_unrotated_rest():
    rot = Rotation.from_rotvec([0.7, -0.2, 1.1])
    translate, q, scale, warnings = bh.drag_parameters(pose(REST_CENTER, None, REST_SCALE),
                                                       pose(REST_CENTER, rot, REST_SCALE))
    np.testing.assert_allclose(translate, 0, atol=1e-12)
    np.testing.assert_allclose(q, wxyz(rot), atol=1e-12)
    np.testing.assert_allclose(scale, [1, 1, 1], atol=1e-12)
    assert warnings == []


def test_scale_along_the_axes():
    s = np.array([2.0, 0.25, 1.5])
    translate, q, scale, warnings = bh.drag_parameters(pose(REST_CENTER, None, REST_SCALE),
                                                       pose(REST_CENTER, None, REST_SCALE * s))
    np.testing.assert_allclose(q, [1, 0, 0, 0], atol=1e-12)
    np.testing.assert_allclose(scale, s, atol=1e-12)
    assert warnings == []


def test_translation_rotation_and_scale_together():
    rot, s, d = Rotation.from_rotvec([-0.4, 0.9, 0.3]), np.array([1.2, 0.6, 2.2]), np.array([0.3, 0.1, -0.8])
    translate, q, scale, warnings = bh.drag_parameters(pose(REST_CENTER, None, REST_SCALE),
                                                       pose(REST_CENTER + d, rot, REST_SCALE * s))
    np.testing.assert_allclose(translate, d, atol=1e-12)
    np.testing.assert_allclose(q, wxyz(rot), atol=1e-12)
    np.testing.assert_allclose(scale, s, atol=1e-12)
    assert warnings == []


def test_rotated_rest_with_uniform_scale_is_exact_and_silent():
    rest_rot, rot = Rotation.from_rotvec([0.5, 0.5, -0.2]), Rotation.from_rotvec([0.1, -0.7, 0.4])
    rest = pose(REST_CENTER, rest_rot, (0.8, 0.8, 0.8))
    current = pose(REST_CENTER, rot * rest_rot, (1.6, 1.6, 1.6))  # rotated and scaled by 2 in the empty's axes
    _, q, scale, warnings = bh.drag_parameters(rest, current)
    np.testing.assert_allclose(q, wxyz(rot), atol=1e-12)
    np.testing.assert_allclose(scale, [2, 2, 2], atol=1e-12)
    assert warnings == []


def test_skewed_scale_is_approximated_with_a_warning():
    # A rotated rest scaled non-uniformly along its own axes: the drag's linear part is
    # R0 diag(s) R0^T, symmetric but not diagonal in the splat's axes.
    rest_rot = Rotation.from_rotvec([0.0, 0.0, np.pi / 4])
    s = np.array([2.0, 1.0, 1.0])
    _, q, scale, warnings = bh.drag_parameters(pose(REST_CENTER, rest_rot, (1, 1, 1)),
                                               pose(REST_CENTER, rest_rot, s))
    assert warnings == ["the handle's scale is not along the splat's axes; it is approximated by its diagonal"]
    np.testing.assert_allclose(q, [1, 0, 0, 0], atol=1e-12)
    R0 = rest_rot.as_matrix()
    np.testing.assert_allclose(scale, np.diag(R0 @ np.diag(s) @ R0.T), atol=1e-12)  # [1.5, 1.5, 1]


@pytest.mark.parametrize("angle, warns", [(1e-6, False), (1e-3, True)])
def test_skew_warning_threshold(angle, warns):
    # Scale (2, 1, 1) in axes turned by `angle` about z: the off-diagonal of P is about angle,
    # against SKEW_TOLERANCE * max(scale) = 2e-4.
    rest_rot = Rotation.from_rotvec([0.0, 0.0, angle])
    *_, warnings = bh.drag_parameters(pose(REST_CENTER, rest_rot, (1, 1, 1)), pose(REST_CENTER, rest_rot, (2, 1, 1)))
    assert bool(warnings) == warns


# ---------------------------------------------------------------- handle_entry


def test_anchor_entry():
    rest = pose(REST_CENTER, None, REST_SCALE)
    moved = pose(REST_CENTER + 5, Rotation.from_rotvec([1, 0, 0]), (3, 3, 3))  # an anchor's motion is ignored
    entry, warnings = bh.handle_entry("anchor", rest, moved, 0.75)
    assert entry == {"kind": "anchor", "center": REST_CENTER.tolist(), "radius": 0.75} and warnings == []
    named, _ = bh.handle_entry("anchor", rest, moved, 1, name="feet")
    assert named == {"kind": "anchor", "center": REST_CENTER.tolist(), "radius": 1.0, "name": "feet"}
    assert type(named["radius"]) is float


def test_drag_entry_holds_the_drag_parameters():
    rot, s, d = Rotation.from_rotvec([0.2, 0.4, -0.6]), np.array([1.1, 0.9, 1.3]), np.array([0.0, 0.5, 0.2])
    rest, current = pose(REST_CENTER, None, REST_SCALE), pose(REST_CENTER + d, rot, REST_SCALE * s)
    entry, warnings = bh.handle_entry("drag", rest, current, 0.4, name="head")
    assert set(entry) == {"kind", "center", "radius", "name", "translate", "rotate", "scale"}
    assert entry["kind"] == "drag" and entry["name"] == "head" and entry["radius"] == 0.4 and warnings == []
    np.testing.assert_allclose(entry["center"], REST_CENTER, atol=0)
    np.testing.assert_allclose(entry["translate"], d, atol=1e-12)
    np.testing.assert_allclose(entry["rotate"]["quaternion"], wxyz(rot), atol=1e-12)
    np.testing.assert_allclose(entry["scale"], s, atol=1e-12)
    assert json.loads(json.dumps(entry)) == entry  # plain lists and floats, as a recipe holds


def test_drag_entry_passes_the_skew_warning_on():
    rest_rot = Rotation.from_rotvec([0.3, 0.0, 0.6])
    _, warnings = bh.handle_entry("drag", pose(REST_CENTER, rest_rot), pose(REST_CENTER, rest_rot, (1, 3, 1)), 1.0)
    assert len(warnings) == 1 and "not along the splat's axes" in warnings[0]


def test_bad_kind_is_an_error():
    with pytest.raises(ValueError, match=r"handle kind: expected 'drag' or 'anchor', got 'pin'"):
        bh.handle_entry("pin", np.eye(4), np.eye(4), 1.0)


# ---------------------------------------------------------------- apply_entry against the matrix


def test_apply_entry_equals_the_drag_matrix_for_unrotated_rest_poses():
    rng = np.random.default_rng(3)
    for _ in range(50):
        rest = pose(rng.uniform(-3, 3, 3), None, rng.uniform(0.2, 3.0, 3))  # no rotation, non-uniform scale
        current = pose(rng.uniform(-3, 3, 3), Rotation.random(random_state=rng.integers(1 << 30)),
                       rng.uniform(0.2, 3.0, 3))
        entry, warnings = bh.handle_entry("drag", rest, current, 1.0)
        assert warnings == []
        points = rng.uniform(-4, 4, (64, 3))
        homogeneous = np.c_[points, np.ones(len(points))]
        expected = (current @ np.linalg.inv(rest) @ homogeneous.T).T[:, :3]
        np.testing.assert_allclose(bh.apply_entry(entry, points), expected, rtol=1e-10, atol=1e-10)


def test_apply_entry_keeps_anchored_points():
    points = np.random.default_rng(4).normal(size=(10, 3))
    entry, _ = bh.handle_entry("anchor", pose((1, 2, 3)), pose((9, 9, 9)), 1.0)
    moved = bh.apply_entry(entry, points)
    np.testing.assert_array_equal(moved, points)
    assert moved is not points


def test_affine_inverse_is_numpys_inverse():
    rng = np.random.default_rng(3)
    for _ in range(20):
        m = np.eye(4)
        m[:3, :3] = rng.normal(size=(3, 3))
        m[:3, 3] = rng.normal(size=3) * 5
        np.testing.assert_allclose(bh.affine_inverse(m), np.linalg.inv(m), rtol=1e-9, atol=1e-9)
        np.testing.assert_allclose(bh.affine_inverse(m) @ m, np.eye(4), atol=1e-9)

