"""Several scenes as one (arap_gs.bridge.compose.concatenate_scenes), without Blender.

f_rest is channel-major: column c * M + k holds coefficient k (of M = (degree + 1)^2 - 1) of
channel c. Concatenating scenes of different degrees pads each channel's block with zeros, so a
coefficient keeps its (channel, k) and moves to column c * M_max + k.
"""

import numpy as np
import pytest

import arap_gs
from arap_gs.bridge.compose import concatenate_scenes
from arap_gs.native import core

FIELDS = ("means", "f_dc", "opacity", "log_scales", "rotations")


def coefficients(degree):
    return (degree + 1) ** 2 - 1


def make_scene(count, degree, seed, normals=False):
    rng = np.random.default_rng(seed)
    m = coefficients(degree)
    q = rng.normal(size=(count, 4))
    scene = arap_gs.scene_from_arrays(
        means=rng.normal(size=(count, 3)), f_dc=rng.normal(size=(count, 3)), opacity=rng.normal(size=count),
        log_scales=rng.normal(size=(count, 3)) - 3, rotations=q / np.linalg.norm(q, axis=1, keepdims=True),
        f_rest=rng.normal(size=(count, 3 * m)) if m else None,
        normals=rng.normal(size=(count, 3)) if normals else None)
    return scene


def expected_f_rest(scenes):
    """The padded f_rest, coefficient by coefficient."""
    top = coefficients(max(s.sh_degree for s in scenes))
    rows = []
    for s in scenes:
        m = coefficients(s.sh_degree)
        out = np.zeros((s.count, 3 * top), np.float32)
        for c in range(3):
            for k in range(m):
                out[:, c * top + k] = s.f_rest[:, c * m + k]
        rows.append(out)
    return np.concatenate(rows)


@pytest.mark.parametrize("degrees", [(2, 0, 3, 1), (0, 1), (1, 2), (3, 0), (0, 0, 0), (1, 1, 1), (3, 3)])
def test_concatenation_stacks_in_order_and_pads_sh(degrees):
    scenes = [make_scene(count, degree, seed)
              for seed, (count, degree) in enumerate(zip((5, 3, 4, 2), degrees))]
    result = concatenate_scenes(scenes)
    assert result.count == sum(s.count for s in scenes)
    assert result.sh_degree == max(degrees)
    for field in FIELDS:
        np.testing.assert_array_equal(getattr(result, field), np.concatenate([getattr(s, field) for s in scenes]))
    assert result.f_rest.shape == (result.count, 3 * coefficients(max(degrees)))
    np.testing.assert_array_equal(result.f_rest, expected_f_rest(scenes))


def test_specific_coefficients_land_in_their_channel_blocks():
    # One Gaussian per degree; f_rest[c * M + k] = 100 * (c + 1) + k, so every value names its slot.
    scenes = []
    for degree in (0, 1, 2, 3):
        m = coefficients(degree)
        rest = np.array([100 * (c + 1) + k for c in range(3) for k in range(m)], np.float32)
        scenes.append(arap_gs.scene_from_arrays(np.zeros((1, 3)), np.zeros((1, 3)), np.zeros(1), np.zeros((1, 3)),
                                                [[1, 0, 0, 0]], rest[None] if m else None))
    f_rest = concatenate_scenes(scenes).f_rest  # degree 3: 15 coefficients per channel, 45 columns
    assert f_rest.shape == (4, 45)
    np.testing.assert_array_equal(f_rest[0], 0)  # degree 0: all padding
    # Degree 1 (M = 3): green's k = 2 was column 1 * 3 + 2 = 5, is column 1 * 15 + 2 = 17.
    assert f_rest[1, 17] == 202 and f_rest[1, 15] == 200 and f_rest[1, 30] == 300
    assert f_rest[1, 3] == 0 and f_rest[1, 18] == 0 and f_rest[1, 33] == 0  # k >= 3 padded, per channel
    np.testing.assert_array_equal(np.nonzero(f_rest[1])[0], [0, 1, 2, 15, 16, 17, 30, 31, 32])
    # Degree 2 (M = 8): blue's k = 7 was column 2 * 8 + 7 = 23, is column 2 * 15 + 7 = 37.
    assert f_rest[2, 37] == 307 and f_rest[2, 7] == 107 and f_rest[2, 8] == 0 and f_rest[2, 38] == 0
    np.testing.assert_array_equal(np.nonzero(f_rest[2])[0], [*range(0, 8), *range(15, 23), *range(30, 38)])
    # Degree 3: unchanged.
    np.testing.assert_array_equal(f_rest[3], scenes[3].f_rest[0])


def test_normals_and_extras_are_dropped():
    a, b = make_scene(3, 1, 0, normals=True), make_scene(2, 0, 1, normals=True)
    a.set_extra("semantic", np.arange(3, dtype=np.float32))
    result = concatenate_scenes([a, b])
    assert not result.has_normals and list(result.extra_names) == []


def test_inputs_are_not_modified():
    scenes = [make_scene(4, 2, 0), make_scene(3, 1, 1)]
    before = [{f: getattr(s, f).copy() for f in (*FIELDS, "f_rest")} for s in scenes]
    result = concatenate_scenes(scenes)
    result.means[:] = 0  # the result does not share memory with the inputs either
    for s, saved in zip(scenes, before):
        for field, values in saved.items():
            np.testing.assert_array_equal(getattr(s, field), values)


def test_a_single_scene_is_returned_as_is():
    scene = make_scene(3, 2, 0, normals=True)
    assert concatenate_scenes([scene]) is scene
    assert concatenate_scenes(iter([scene])) is scene  # any iterable


def test_an_iterable_of_several_scenes():
    scenes = [make_scene(2, 1, 0), make_scene(2, 3, 1)]
    result = concatenate_scenes(s for s in scenes)
    np.testing.assert_array_equal(result.f_rest, expected_f_rest(scenes))


def test_an_empty_scene_among_others():
    empty, full = core().Scene(0, 3, False), make_scene(3, 1, 0)
    result = concatenate_scenes([empty, full])
    assert result.count == 3 and result.sh_degree == 3
    np.testing.assert_array_equal(result.f_rest, expected_f_rest([empty, full]))


def test_only_empty_scenes_give_an_empty_scene():
    result = concatenate_scenes([core().Scene(0, 1, False), core().Scene(0, 2, False)])
    assert result.count == 0 and result.sh_degree == 2


def test_no_scenes_is_an_error():
    with pytest.raises(ValueError, match="concatenate_scenes: no scenes"):
        concatenate_scenes([])
    with pytest.raises(ValueError, match="concatenate_scenes: no scenes"):
        concatenate_scenes(iter(()))
