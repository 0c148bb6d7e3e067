"""The colour overlay of Solid shading (pure logic, no Blender): where it draws, its colours, its
disc sizes and when its cached batch is stale."""

import numpy as np

from arap_gs.bridge import colour_overlay as co
from arap_gs.bridge import display as disp


def test_the_overlay_draws_in_solid_and_where_eevee_draws_no_points():
    for quality in (False, True):
        assert co.draws_overlay("SOLID", quality)
        assert not co.draws_overlay("WIREFRAME", quality, True, False)
    # Material Preview and Rendered: only the Points display, only where EEVEE draws the view and
    # draws no points.
    for shading in ("MATERIAL", "RENDERED"):
        assert co.draws_overlay(shading, False, eevee_draws_view=True, eevee_draws_points=False)
        assert not co.draws_overlay(shading, True, eevee_draws_view=True, eevee_draws_points=False)
        assert not co.draws_overlay(shading, False, eevee_draws_view=False, eevee_draws_points=False)
        assert not co.draws_overlay(shading, False, eevee_draws_view=True, eevee_draws_points=True)
    assert [co.eevee_draws_point_clouds(v) for v in ((3, 4, 1), (4, 1, 1), (4, 2, 0), (5, 0, 1))] == \
        [False, False, True, True]


def test_which_views_eevee_draws():
    """Material Preview is EEVEE's unless Gaussian Splat is the engine; Rendered is the engine's own."""
    for eevee in ("BLENDER_EEVEE", "BLENDER_EEVEE_NEXT"):
        assert co.eevee_draws("MATERIAL", eevee) and co.eevee_draws("RENDERED", eevee)
    assert co.eevee_draws("MATERIAL", "CYCLES") and not co.eevee_draws("RENDERED", "CYCLES")
    assert not co.eevee_draws("MATERIAL", "ARAPGS_SPLAT") and not co.eevee_draws("RENDERED", "ARAPGS_SPLAT")
    assert not co.eevee_draws("RENDERED", "BLENDER_WORKBENCH") and not co.eevee_draws("SOLID", "BLENDER_EEVEE")


def test_the_screen_shows_the_sh_band0_colour_in_either_kind_of_framebuffer():
    f_dc = np.array([[-3.0, 0.0, 0.4], [1.2, -0.5, 5.0], [-0.2, 0.3, -1.0]])
    expected = np.clip(0.5 + disp.SH_C0 * f_dc, 0.0, 1.0)  # what the rasterizer (and F12) draws
    linear = disp.display_color(f_dc, np.zeros(3))[:, :3]  # arapgs_color, what the batch holds
    # An sRGB framebuffer stores the linear value and shows its sRGB encoding.
    shown_srgb_target = disp.linear_to_srgb(co.framebuffer_colour(linear, srgb_target=True))
    shown_plain = co.framebuffer_colour(linear, srgb_target=False)
    np.testing.assert_allclose(shown_srgb_target, expected, atol=2e-6)
    np.testing.assert_allclose(shown_plain, expected, atol=2e-6)


def test_discs_cover_the_display_they_are_drawn_over():
    log_scales = np.log([[0.02, 0.02, 0.004], [0.1, 0.01, 0.01]])
    derived = disp.display_attributes(np.zeros((2, 3)), np.zeros(2), log_scales, np.tile([1.0, 0, 0, 0], (2, 1)))
    points = co.disc_radii(radius=derived[disp.RADIUS])
    np.testing.assert_allclose(points, np.exp(log_scales.mean(axis=1)), rtol=1e-6)  # the point's own radius
    quality = co.disc_radii(scale=derived[disp.SCALE], quality=True, splat_size=1.5)
    np.testing.assert_allclose(quality, [0.02 * 2 * 1.5, 0.1 * 2 * 1.5], rtol=1e-6)  # the shard's longest half-axis


def test_a_gaussian_with_no_finite_size_draws_nothing():
    r = co.disc_radii(radius=np.array([0.1, np.inf, np.nan], dtype=np.float32))
    assert r.tolist() == [np.float32(0.1), 0.0, 0.0]


def test_pixel_size_follows_the_projection_and_is_bounded():
    # 90 degree field of view (P11 = 1), 1000 px tall: a radius-0.01 sphere at depth 1 is 10 px across.
    assert co.pixel_size(0.01, 1.0, 1000, 1.0) == 10.0
    assert co.pixel_size(0.01, 1.0, 1000, 2.0) == 5.0        # twice as far: half the size
    assert co.pixel_size(1e-6, 1.0, 1000, 1.0) == 1.0        # never under a pixel
    assert co.pixel_size(10.0, 1.0, 1000, 1.0) == co.DISC_LIMIT_PX


def test_a_cached_batch_lasts_until_its_geometry_or_what_it_holds_changes():
    cache = co.BatchCache()
    assert cache.get("Figure", ("mesh", 10, False)) is None
    cache.put("Figure", ("mesh", 10, False), "FigureMesh", "batch")
    cache.put("Bar", ("bar", 5, False), "BarMesh", "bar batch")
    assert cache.get("Figure", ("mesh", 10, False)) == "batch"           # a redraw, a moved object
    assert cache.get("Figure", ("mesh", 10, True)) is None               # the display switched to Quality
    assert cache.get("Figure", ("other mesh", 10, False)) is None        # another mesh
    cache.geometry_changed(["FigureMesh"])                               # a live step wrote positions
    assert cache.get("Figure", ("mesh", 10, False)) is None
    assert cache.get("Bar", ("bar", 5, False)) == "bar batch"            # the other splat keeps its batch
    cache.put("Figure", ("mesh", 10, False), "FigureMesh", "new batch")
    assert cache.get("Figure", ("mesh", 10, False)) == "new batch"
    cache.geometry_changed(["Figure"])                                   # reported by the object's name
    assert cache.get("Figure", ("mesh", 10, False)) is None


def test_undo_marks_every_batch_and_a_new_file_forgets_them():
    cache = co.BatchCache()
    cache.put("Figure", ("mesh", 10, False), "FigureMesh", "batch")
    cache.put("Bar", ("bar", 5, False), "BarMesh", "bar batch")
    cache.all_changed()
    assert cache.get("Figure", ("mesh", 10, False)) is None and cache.get("Bar", ("bar", 5, False)) is None
    cache.put("Bar", ("bar", 5, False), "BarMesh", "bar batch")
    cache.keep_only(["Bar"])                                            # Figure deleted
    assert len(cache) == 1
    cache.forget()
    assert len(cache) == 0 and cache.get("Bar", ("bar", 5, False)) is None
