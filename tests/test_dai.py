"""Dragging Accuracy Index against NumPy re-implementations of the paper's
equation and of the public reference implementation (GoodDrag compute_DAI.py)."""

import numpy as np
import pytest

import arap_gs

GAMMAS = (1, 5, 10, 20)


def renders(rng, n_views=2, h=60, w=80):
    return ([rng.random((h, w, 3)).astype(np.float32) for _ in range(n_views)],
            [rng.random((h, w, 3)).astype(np.float32) for _ in range(n_views)])


def paper_dai(originals, edited, handles, targets, pad_mode=None):
    """The paper's equation; pad_mode pads the images (np.pad) so every patch exists."""
    per_gamma = []
    for g in GAMMAS:
        total = 0.0
        for io, ie, hs, ts in zip(originals, edited, handles, targets):
            if pad_mode:
                io = np.pad(io.astype(np.float64), ((g, g), (g, g), (0, 0)), mode=pad_mode)
                ie = np.pad(ie.astype(np.float64), ((g, g), (g, g), (0, 0)), mode=pad_mode)
                off = g
            else:
                off = 0
            for (px, py), (qx, qy) in zip(np.floor(hs).astype(int), np.floor(ts).astype(int)):
                po = io[py + off - g:py + off + g + 1, px + off - g:px + off + g + 1].astype(np.float64)
                pe = ie[qy + off - g:qy + off + g + 1, qx + off - g:qx + off + g + 1].astype(np.float64)
                assert po.shape == pe.shape == (2 * g + 1, 2 * g + 1, 3)
                total += np.sum((po - pe) ** 2) / (2 * g + 1) ** 2
        per_gamma.append(total / len(originals))
    return float(np.mean(per_gamma)), per_gamma


def reference_dai(originals, edited, handles, targets):
    """compute_DAI.py's arithmetic: numpy slicing, sum / n / (1+2r)^2 / n per image, mean over images."""
    per_gamma = []
    for r in GAMMAS:
        values = []
        for io, ie, hs, ts in zip(originals, edited, handles, targets):
            dai = 0.0
            for (x, y), (tx, ty) in zip(hs.astype(int), ts.astype(int)):
                a = io[y - r:y + r + 1, x - r:x + r + 1].astype(np.float64)
                b = ie[ty - r:ty + r + 1, tx - r:tx + r + 1].astype(np.float64)
                dai += np.sum(np.square(a - b))
            dai /= len(hs)
            dai /= (1 + 2 * r) ** 2
            values.append(dai / len(hs))
        per_gamma.append(float(np.mean(values)))
    return float(np.mean(per_gamma)), per_gamma


def interior_points(rng, n, h=60, w=80, margin=20):
    return np.stack([rng.integers(margin, w - margin, n), rng.integers(margin, h - margin, n)], 1).astype(float)


def test_paper_equation_interior():
    rng = np.random.default_rng(0)
    originals, edited = renders(rng)
    handles = [interior_points(rng, 3) + 0.4 for _ in originals]  # sub-pixel positions: pixel = floor
    targets = [interior_points(rng, 3) + 0.9 for _ in originals]
    result = arap_gs.dai(originals, edited, handles, targets)
    expected, per_gamma = paper_dai(originals, edited, handles, targets)
    assert result["dai"] == pytest.approx(expected, rel=1e-12)
    assert result["per_gamma"] == pytest.approx(per_gamma, rel=1e-12)
    assert result["gammas"] == list(GAMMAS) and result["views_used"] == 2 and result["skipped"] == []
    # Every border mode agrees away from the border.
    for border in ("reflect", "wrap", "reference"):
        assert arap_gs.dai(originals, edited, handles, targets, border=border)["dai"] == pytest.approx(expected, rel=1e-12)


def test_reference_normalisation_divides_by_handles_twice():
    rng = np.random.default_rng(1)
    originals, edited = renders(rng, n_views=3)
    handles = [interior_points(rng, n) for n in (1, 2, 4)]
    targets = [interior_points(rng, n) for n in (1, 2, 4)]
    ours = arap_gs.dai(originals, edited, handles, targets, normalisation="reference", border="reference")
    expected, per_gamma = reference_dai(originals, edited, handles, targets)
    assert ours["dai"] == pytest.approx(expected, rel=1e-12)
    assert ours["per_gamma"] == pytest.approx(per_gamma, rel=1e-12)
    paper = arap_gs.dai(originals, edited, handles, targets)
    assert paper["dai"] > ours["dai"]


def test_a_translated_render_with_matching_targets_scores_zero():
    rng = np.random.default_rng(2)
    original = rng.random((60, 80, 3)).astype(np.float32)
    edited = np.roll(original, (3, -7), axis=(0, 1))
    handles = [interior_points(rng, 4, margin=25)]
    targets = [handles[0] + [-7, 3]]
    assert arap_gs.dai([original], [edited], handles, targets)["dai"] == 0.0
    assert arap_gs.dai([original], [edited], handles, handles)["dai"] > 0.1


def clip_reference(io, ie, p, q, g):
    h, w = io.shape[:2]
    dx = [d for d in range(-g, g + 1) if 0 <= p[0] + d < w and 0 <= q[0] + d < w]
    dy = [d for d in range(-g, g + 1) if 0 <= p[1] + d < h and 0 <= q[1] + d < h]
    a = io[np.add.outer(p[1] + np.array(dy), 0 * np.array(dx)), np.add.outer(0 * np.array(dy), p[0] + np.array(dx))]
    b = ie[np.add.outer(q[1] + np.array(dy), 0 * np.array(dx)), np.add.outer(0 * np.array(dy), q[0] + np.array(dx))]
    return np.sum((a.astype(np.float64) - b) ** 2) / (len(dx) * len(dy))


def test_border_modes_at_the_edge():
    rng = np.random.default_rng(3)
    originals, edited = renders(rng, n_views=1)
    handles = [np.array([[2.0, 3.0], [78.0, 1.0], [40.0, 59.0]])]
    targets = [np.array([[5.0, 0.0], [70.0, 58.0], [0.0, 30.0]])]
    clip = arap_gs.dai(originals, edited, handles, targets, border="clip")
    expected = np.mean([sum(clip_reference(originals[0], edited[0], p.astype(int), q.astype(int), g)
                            for p, q in zip(handles[0], targets[0])) for g in GAMMAS])
    assert clip["dai"] == pytest.approx(expected, rel=1e-12)
    for border, mode in (("reflect", "reflect"), ("wrap", "wrap")):
        got = arap_gs.dai(originals, edited, handles, targets, border=border)
        assert got["dai"] == pytest.approx(paper_dai(originals, edited, handles, targets, mode)[0], rel=1e-12), border
    assert len({clip["dai"], arap_gs.dai(originals, edited, handles, targets, border="reflect")["dai"],
                arap_gs.dai(originals, edited, handles, targets, border="wrap")["dai"]}) == 3


def test_reference_border_reproduces_numpy_slicing():
    rng = np.random.default_rng(4)
    originals, edited = renders(rng, n_views=1)
    # Near the bottom/right edge both slices are cut the same way; near the
    # top/left a negative start gives empty slices on both sides.
    handles = [np.array([[75.0, 57.0], [1.0, 2.0]])]
    targets = [np.array([[75.0, 57.0], [1.0, 2.0]])]
    got = arap_gs.dai(originals, edited, handles, targets, border="reference", normalisation="reference")
    assert got["dai"] == pytest.approx(reference_dai(originals, edited, handles, targets)[0], rel=1e-12)
    # Patches of different shapes fail in NumPy and here.
    bad_h, bad_t = [np.array([[40.0, 30.0]])], [np.array([[78.0, 30.0]])]
    with pytest.raises(ValueError, match="could not be broadcast"):
        reference_dai(originals, edited, bad_h, bad_t)
    with pytest.raises(ValueError, match=r"cannot be broadcast together, as in the reference implementation"):
        arap_gs.dai(originals, edited, bad_h, bad_t, border="reference")


def test_points_outside_are_an_error_or_skipped():
    rng = np.random.default_rng(5)
    originals, edited = renders(rng, n_views=2)
    handles = [np.array([[30.0, 25.0], [80.0, 5.0]]), np.array([[-0.5, 4.0]])]
    targets = [np.array([[32.0, 28.0], [30.0, 30.0]]), np.array([[3.0, 4.0]])]
    with pytest.raises(ValueError, match=r"view 0 handle 1: handle at \(80.0+, 5.0+\), outside the 80x60 image"):
        arap_gs.dai(originals, edited, handles, targets)
    got = arap_gs.dai(originals, edited, handles, targets, outside="skip")
    assert [(s["view"], s["handle"]) for s in got["skipped"]] == [(0, 1), (1, 0)]
    assert got["handles_used"] == [1, 0] and got["views_used"] == 1
    kept = paper_dai(originals[:1], edited[:1], [handles[0][:1]], [targets[0][:1]])[0]
    assert got["dai"] == pytest.approx(kept, rel=1e-12)
    with pytest.raises(ValueError, match="every handle was skipped"):
        arap_gs.dai(originals[1:], edited[1:], handles[1:], targets[1:], outside="skip")


def test_world_points_are_projected_through_the_cameras():
    rng = np.random.default_rng(6)
    originals, edited = renders(rng, n_views=2)
    cameras = [arap_gs.look_at(eye, (0, 0, 0), up=(0, 0, 1), width=80, height=60, fov_x_deg=60)
               for eye in ((0, -3, 0.5), (3, 0, 0.2))]
    handles = np.array([[0.1, 0.0, 0.2], [-0.2, 0.1, 0.0]])
    targets = handles + [0.05, 0.0, 0.1]
    got = arap_gs.dai(originals, edited, handles, targets, cameras=cameras)
    pix = [[c.project(p)[:, :2] for c in cameras] for p in (handles, targets)]
    assert got["dai"] == pytest.approx(arap_gs.dai(originals, edited, pix[0], pix[1])["dai"], rel=1e-12)
    behind = np.array([[0.0, -4.0, 0.5]])  # behind the first camera
    with pytest.raises(ValueError, match=r"view 0 handle 0: handle not in front of the camera"):
        arap_gs.dai(originals, edited, behind, behind, cameras=cameras)
    with pytest.raises(ValueError, match=r"with cameras, handles must be an \(n, 3\) array"):
        arap_gs.dai(originals, edited, handles[:, :2], targets, cameras=cameras)


def test_dai_arguments_are_validated():
    rng = np.random.default_rng(7)
    originals, edited = renders(rng, n_views=1)
    h = [np.array([[10.0, 10.0]])]
    with pytest.raises(ValueError, match=r"border must be one of 'clip', 'reflect', 'wrap', 'reference', got 'mirror'"):
        arap_gs.dai(originals, edited, h, h, border="mirror")
    with pytest.raises(ValueError, match=r"normalisation must be one of 'paper', 'reference'"):
        arap_gs.dai(originals, edited, h, h, normalisation="gooddrag")
    with pytest.raises(ValueError, match=r"outside must be one of 'error', 'skip'"):
        arap_gs.dai(originals, edited, h, h, outside="ignore")
    with pytest.raises(ValueError, match=r"view 0: 1 handles but 2 targets"):
        arap_gs.dai(originals, edited, h, [np.array([[1.0, 1.0], [2.0, 2.0]])])
    with pytest.raises(ValueError, match=r"original and edited renders differ in size"):
        arap_gs.dai(originals, [edited[0][:50]], h, h)
    with pytest.raises(ValueError, match=r"handles\[0\]: expected an array of shape \(N, 2\)"):
        arap_gs.dai(originals, edited, [np.zeros((1, 3))], h)
    with pytest.raises(ValueError, match=r"gammas must be >= 0"):
        arap_gs.dai(originals, edited, h, h, gammas=(1, -2))
