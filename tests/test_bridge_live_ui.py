"""Pure logic behind live mode and the sidebar: when a drag counts as released
(bridge/live_release.py), what the Live indicator says (bridge/live_status.py) and how labels and
status-bar messages are broken into lines (bridge/line_breaks.py)."""

import pytest

from arap_gs.bridge.line_breaks import STATUS_CHARS, fit_lines, report_lines, status_line
from arap_gs.bridge.live_release import MAX_CYCLE, RELEASE_CYCLES, ReleaseClock
from arap_gs.bridge.live_status import StepRate, rate_text, status_text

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


# --- the Live indicator's text (bridge/live_status.py)


def rate_of(times):
    rate = StepRate()
    for t in times:
        rate.step(t)
    return rate


@pytest.mark.parametrize("gap, expected", [(1 / 30, "30 steps/s"), (0.4, "2.5 steps/s"), (2.0, "0.5 steps/s"),
                                           (2.1, "0.48 steps/s")])
def test_the_rate_reads_right_however_slow_the_steps(gap, expected):
    """A view that redraws every 2 s once read "0 steps/s" (the rate counted steps of the last 2 s)."""
    times = [10.0 + gap * i for i in range(12)]
    assert rate_text(rate_of(times).per_second(times[-1] + 0.01)) == expected


def test_one_step_has_no_rate_and_old_steps_do_not_count():
    assert rate_of([5.0]).per_second(5.1) is None and rate_text(None) == ""
    assert status_text("live", None, 5.1, rate_of([5.0])) == "following"
    old_and_new = rate_of([0.0, 1.0, 30.0, 31.0])  # a pause of half a minute: only the recent steps
    assert old_and_new.per_second(31.0) == pytest.approx(1.0)


def test_up_to_date_only_once_the_handle_is_released():
    rate = rate_of([1.0, 1.5, 2.0])
    assert status_text("full", True, 10.0, rate) == "held still: solved in full"
    assert status_text("releasing", True, 10.0, rate) == "held still: solving in full"
    assert status_text("full", False, 10.0, rate) == "up to date"
    assert status_text("releasing", False, 10.0, rate) == "solving the release"
    assert status_text("full", None, 10.0, rate) == "up to date"  # no window: nobody holds a handle
    assert status_text("failed", False, 10.0, rate, message="no nodes") == "failed: no nodes"


def test_a_slow_drag_reads_following_throughout():
    """At 500k in Solid shading a pass of Blender's loop takes about 2 s: the release rule may start a
    full solve between two moves, which the next move cancels. The indicator said solving, following,
    up to date by turns; while the handle is held and moving at its own rhythm it says following."""
    rate, cycle, texts = StepRate(), 2.0, []
    for i in range(8):
        t = 100.0 + cycle * i
        rate.step(t)
        texts.append(status_text("live", True, t, rate, cycle))
        texts.append(status_text("releasing" if i % 2 else "full", True, t + 1.9, rate, cycle))  # between moves
    assert all(text.startswith("following") for text in texts), texts
    assert texts[-1] == "following (0.5 steps/s)"
    # A drag's first move starts a release (it has no rhythm yet) before its first live step.
    assert status_text("releasing", True, 200.1, rate, cycle, last_move=200.0).startswith("following")
    # Held still long after the last move: what the handle rests at is solved, but it is not released.
    assert status_text("full", True, 100.0 + 7 * cycle + 3 * cycle + 0.1, rate, cycle) == "held still: solved in full"


@pytest.mark.parametrize("message", [
    "short.",
    "A sentence. Another one. " * 12,
    "Refine: the image prior ESRGAN (medium) needs esrgan-medium/models/x2/model.json.\nIn Blender: " + "word " * 20,
    "/a/very/long/path/" * 12 + "scene.ply is the file 'scene' was imported from; choose another name. Or not.",
])
def test_report_lines_break_between_sentences_only(message):
    lines = report_lines(message, limit=150)
    assert " ".join(lines).split() == message.split()
    sentences = [s for part in message.split("\n") for s in part.split(". ")]
    for sentence in sentences:  # each sentence on one line, whole (a path in it stays searchable)
        assert any(sentence.strip() in line for line in lines), sentence
    assert all(len(line) <= 150 or ". " not in line for line in lines)  # longer only as one sentence
