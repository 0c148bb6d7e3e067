"""Refinement through orthographic cameras: a short run on the stretched cylinder of
tests/refine_scenes.py improves the masked PSNR, changes only the moved rows, and takes the scene extent
from the moved Gaussians, since an orthographic camera's position along its axis says nothing. (The
parts, the reduced-resolution camera and the rasterizer's autograd function, are checked for both
camera kinds in tests/test_refine_parts.py.)"""

import numpy as np
import pytest

import arap_gs
from refine_scenes import object_on_ground, orbit, stretched

ATTRIBUTES = ("means", "log_scales", "rotations", "opacity", "f_dc", "f_rest")
BACK = 3.0  # world units each orbit camera is moved back: the whole 3 x 3 ground lies in front


def orthographic_views(deformed, original, count=6, size=64):
    """The orbit cameras around the edit made orthographic: same poses, moved back along their axes,
    the moved Gaussians' box (before and after) filling the view 1/1.15."""
    cams = orbit(deformed, original, count=count, size=size)
    moved = arap_gs.moved_mask(deformed, original)
    points = np.concatenate([original.means[moved], deformed.means[moved]]).astype(np.float64)
    half = 0.5 * np.linalg.norm(points.max(axis=0) - points.min(axis=0))
    for c in cams:
        c.orthographic = True
        c.fx = c.fy = 0.5 * size / (1.15 * half)
        c.t_wc = np.asarray(c.t_wc) + [0.0, 0.0, BACK]
    return cams


@pytest.fixture(scope="module")
def edit():
    original = object_on_ground()
    deformed = stretched(original)
    return original, deformed, orthographic_views(deformed, original)


def test_orthographic_views_see_the_edit(edit):
    original, deformed, cams = edit
    moved = np.nonzero(arap_gs.moved_mask(deformed, original))[0]
    for cam in cams:
        assert cam.orthographic
        alpha = arap_gs.render(deformed, cam, subset=moved)["alpha"]
        assert 0.05 < (alpha > 0.5).mean() < 0.9  # the edit fills part of every view, not all of it


def test_refinement_through_orthographic_cameras_improves_the_moved_gaussians(edit):
    original, deformed, cams = edit
    out, report = arap_gs.refine(deformed, original, cams, iterations=20, prior="esrgan", keep_images=True,
                                 threads=1)
    moved = arap_gs.moved_mask(deformed, original)
    assert report["iterations_run"] == 20 and report["views_used"] == len(cams)
    start, end = report["evaluations"][0], report["evaluations"][-1]
    assert end["psnr_masked"] > start["psnr_masked"] + 0.5, report["evaluations"]
    assert all(np.isfinite(getattr(out, n)).all() for n in ATTRIBUTES)
    assert all(np.array_equal(getattr(out, n)[~moved], getattr(deformed, n)[~moved]) for n in ATTRIBUTES)
    assert all(not np.array_equal(getattr(out, n)[moved], getattr(deformed, n)[moved])
               for n in ("means", "opacity", "f_dc"))
    assert all(view["camera"].orthographic for view in report["images"])
    # The extent scaling the position learning rate: no pinhole, so the moved rows' diagonal (deformed).
    m = deformed.means[moved].astype(np.float64)
    assert report["scene_extent"] == pytest.approx(np.linalg.norm(m.max(axis=0) - m.min(axis=0)), rel=1e-9)


def test_orthographic_cameras_do_not_count_towards_the_extent(edit):
    # With pinholes too, the extent is 3DGS's 1.1 x the pinholes' largest distance from their mean centre.
    original, deformed, ortho = edit
    pinholes = orbit(deformed, original, count=6, size=64)
    _, report = arap_gs.refine(deformed, original, pinholes + ortho, iterations=1, prior="none", threads=1)
    centres = np.array([c.center for c in pinholes])
    expected = 1.1 * np.linalg.norm(centres - centres.mean(axis=0), axis=1).max()
    assert report["scene_extent"] == pytest.approx(expected, rel=1e-9)
