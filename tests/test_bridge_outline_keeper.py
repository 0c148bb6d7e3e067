"""The selection outline where a view shows a selected splat's colours (pure logic, no Blender)."""

from arap_gs.bridge.outline_keeper import OutlineKeeper, hides_outline


def test_the_outline_goes_where_a_selected_splat_shows_its_colours():
    for shading in ("RENDERED", "MATERIAL"):  # any engine's Rendered view, and Material Preview
        assert hides_outline(shading, selected_splat_shown=True)
        assert not hides_outline(shading, selected_splat_shown=False)  # other objects keep their outline
    for shading in ("SOLID", "WIREFRAME"):
        assert not hides_outline(shading, selected_splat_shown=True)


def test_rendered_shading_switches_the_outline_off_and_leaving_it_restores_it():
    k = OutlineKeeper()
    assert k.decide("view", False, True) is None            # Solid: nothing to do
    assert k.decide("view", True, True) is False            # enters Rendered: off
    assert k.decide("view", True, False) is None            # stays off, nothing more to do
    assert k.decide("view", False, False) is True           # leaves Rendered: back on
    assert k.decide("view", False, True) is None


def test_an_outline_that_was_off_stays_off():
    k = OutlineKeeper()
    assert k.decide("view", True, False) is None
    assert k.decide("view", False, False) is None           # not ours to switch on


def test_the_artist_switching_it_on_in_rendered_shading_is_not_fought():
    k = OutlineKeeper()
    assert k.decide("view", True, True) is False
    assert k.decide("view", True, True) is None             # the artist turned it on again
    assert k.decide("view", True, True) is None
    assert k.decide("view", False, True) is None            # leaving: nothing to restore
    assert k.decide("view", True, True) is False            # a new visit to Rendered starts afresh


def test_views_are_independent_and_a_new_file_forgets():
    k = OutlineKeeper()
    assert k.decide("a", True, True) is False
    assert k.decide("b", False, True) is None
    assert k.decide("b", True, True) is False
    k.forget()
    assert k.decide("a", False, False) is None              # a view of the old file: not restored
