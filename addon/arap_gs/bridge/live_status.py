"""What the Live indicator says (pure logic): the rate of live steps and the state of a drag.

The indicator once misled: "following (0 steps/s)" while the splat moved (the rate was counted
over the last 2 s, and a view that redraws every second or two has fewer than two steps in that
time), "up to date" while the artist still held the handle (the full solve runs once the handle
rests, held or not), and at a slow redraw it flipped between solving, following and up to date.
Here:

- the rate (:class:`StepRate`) is counted over the last :data:`RATE_STEPS` steps of the last
  :data:`RATE_SECONDS`, so one step every two seconds reads "0.5 steps/s";
- "up to date" is said only once the handle is known to be released (``held`` False: the Blender
  side sees the grab end, blender/live_watch.py); while it is held, a solved rest reads "held
  still: solved in full", and a release is "up to date" only after that;
- while a drag goes on (a move or a live step within :data:`FOLLOW_CYCLES` of its own cycles, at
  least :data:`FOLLOW_SECONDS`), the indicator keeps saying "following", even when the release rule
  has started a full solve between two slow moves (or at the drag's first move).
"""

from collections import deque

RATE_STEPS = 8        # live steps the rate is counted over
RATE_SECONDS = 20.0   # ... none older than this
FOLLOW_CYCLES = 3.0   # a drag is still on for this many of its cycles after its last live step
FOLLOW_SECONDS = 1.0  # ... and at least this long


class StepRate:
    """The times of recent live steps, and the rate they make."""

    def __init__(self):
        self._steps = deque(maxlen=RATE_STEPS)

    def step(self, now):
        self._steps.append(now)

    def last(self):
        return self._steps[-1] if self._steps else None

    def per_second(self, now):
        """Steps per second over the recent steps (None with fewer than two recent ones)."""
        recent = [t for t in self._steps if now - t <= RATE_SECONDS]
        if len(recent) < 2 or recent[-1] <= recent[0]:
            return None
        return (len(recent) - 1) / (recent[-1] - recent[0])


def rate_text(per_second):
    """"12 steps/s", "1.5 steps/s", "0.48 steps/s" (two digits below 10); "" when not known yet."""
    if per_second is None:
        return ""
    return f"{per_second:.0f} steps/s" if per_second >= 10 else f"{per_second:.2g} steps/s"


def following(last_activity, now, cycle):
    """Whether a drag is still going on: its last move or live step lies within a few of its cycles."""
    return last_activity is not None and now - last_activity <= max(FOLLOW_SECONDS, FOLLOW_CYCLES * cycle)


def status_text(state, held, now, rate, cycle=0.0, message="", last_move=None):
    """The indicator's text for one splat.

    ``state``: what live mode last did ("starting", "live", "releasing", "full", "failed");
    ``held``: the handle is held (a grab goes on), False when released, None when not known (no
    window: scripts and background mode, where a move is never held); ``rate``: its StepRate;
    ``cycle``: seconds of one cycle of the drag (bridge.live_release.ReleaseClock.cycle);
    ``last_move``: when a handle last moved (a drag's first move comes before its first live step)."""
    if state == "failed":
        return f"failed: {message}" if message else "failed"
    if state == "starting":
        return "first solve"
    rate_now = rate_text(rate.per_second(now))
    follow = "following" + (f" ({rate_now})" if rate_now else "")
    activity = max((t for t in (rate.last(), last_move) if t is not None), default=None)
    if state == "live" or (held and following(activity, now, cycle)):
        return follow
    if held:
        return "held still: solving in full" if state == "releasing" else "held still: solved in full"
    return "solving the release" if state == "releasing" else "up to date"
