"""Pure logic behind live mode and the sidebar: when a drag counts as released
(bridge/live_release.py) and how labels are broken into lines (bridge/line_breaks.py)."""

import pytest

from arap_gs.bridge.line_breaks import STATUS_CHARS, fit_lines, status_line
from arap_gs.bridge.live_release import MAX_CYCLE, RELEASE_CYCLES, ReleaseClock

SETTLE = 0.3


def drag(clock, start, gap, moves):
    """A drag whose moves (and the timer's ticks after each) come every ``gap`` seconds."""
    t = start
    for _ in range(moves):
        clock.moved(t)
        clock.ticked(t + 0.01)
        t += gap
    return t - gap


def test_nothing_moved_is_released():
    assert ReleaseClock().released(0.0, SETTLE)


@pytest.mark.parametrize("gap", [0.016, 0.05, 0.1])
def test_a_fast_redrawing_drag_is_released_after_the_settle_delay(gap):
    clock = ReleaseClock()
    last = drag(clock, 10.0, gap, 8)
    assert not clock.released(last + SETTLE - 0.01, SETTLE)
    assert clock.released(last + SETTLE, SETTLE)


@pytest.mark.parametrize("gap", [0.28, 0.35, 0.4])
def test_a_slow_redrawing_drag_is_not_released_between_its_moves(gap):
    """Solid view of a large splat redraws in 0.28-0.4 s: longer than the settle delay."""
    clock = ReleaseClock()
    last = drag(clock, 10.0, gap, 8)
    assert gap * 1.5 > SETTLE  # the quiet time below: a fixed settle delay takes it for a release
    assert not clock.released(last + gap * 1.5, SETTLE)  # a late move is still the drag
    assert clock.released(last + RELEASE_CYCLES * gap + 1e-9, SETTLE)


def test_a_long_pause_is_a_release_however_slow_the_view():
    clock = ReleaseClock()
    last = drag(clock, 10.0, 0.9, 6)
    assert clock.quiet_needed(SETTLE) == pytest.approx(RELEASE_CYCLES * 0.9)
    assert clock.released(last + RELEASE_CYCLES * MAX_CYCLE, SETTLE)
    clock.moved(last + 5.0)  # gaps over MAX_CYCLE are pauses: not part of the rhythm
    assert clock.quiet_needed(SETTLE) == pytest.approx(RELEASE_CYCLES * 0.9)


def test_the_first_move_of_a_drag_uses_the_timer_rhythm():
    clock = ReleaseClock()
    for i in range(5):
        clock.ticked(1.0 + 0.4 * i)  # the main loop runs every 0.4 s
    clock.moved(3.0)
    assert clock.cycle() == pytest.approx(0.4)
    assert not clock.released(3.5, SETTLE)


def test_a_drag_keeps_its_rhythm_through_a_late_move():
    """A cancelled release (the handle moved again) does not reset the rhythm: the drag goes on."""
    clock = ReleaseClock()
    last = drag(clock, 10.0, 0.4, 5)
    clock.moved(last + 0.9)  # a late move, after a release had started
    assert clock.cycle() == pytest.approx(0.4)
    assert not clock.released(last + 0.9 + 0.5, SETTLE)


def width_of(text):
    return 7 * len(text)


@pytest.mark.parametrize("text", [
    "No handles yet: place the 3D cursor and add one",
    "biker.decorated_with_a_long_name: 152,416 Gaussians",
    "134,962 Gaussians moved",
    "refinement needs libtorch: apt-get install libtorch2.5 libopenimageio2.4 (Debian packages)",
    "a_single_word_much_longer_than_the_line_itself_to_be_cut",
    "",
])
@pytest.mark.parametrize("width", [70, 150, 260])
def test_lines_fit_and_keep_every_character(text, width):
    lines = fit_lines(text, width, width_of)
    assert all(width_of(line) <= width for line in lines)
    assert "".join(lines).replace(" ", "") == text.replace(" ", "")
    assert " ".join(lines).split() == text.split() or any(width_of(w) > width for w in text.split())


def test_lines_use_the_width():
    lines = fit_lines("aa bb cc dd ee ff", 7 * 5, width_of)
    assert lines == ["aa bb", "cc dd", "ee ff"]
    assert fit_lines("one\ntwo", 700, width_of) == ["one", "two"]


@pytest.mark.parametrize("message", [
    "Refined biker in 212.4 s",
    "Refine: the image prior ESRGAN (medium) needs esrgan-medium/models/x2/model.json, which none of these "
    "folders holds: /home/artist/models; /opt/addons/arap_gs/models. In Blender: Edit > Preferences > Add-ons",
    "A first sentence that is short. And then a second one that makes the whole message far too long for "
    "the status bar of a window",
    "x" * 300,
])
def test_a_status_line_fits_and_points_to_the_whole_message(message):
    line = status_line(message)
    assert len(line) <= STATUS_CHARS
    if len(message) <= STATUS_CHARS:
        assert line == message
    else:
        assert line.endswith("(details: Info editor)")
        assert message.startswith(line.split("\u2026")[0].replace(" (details: Info editor)", ""))
