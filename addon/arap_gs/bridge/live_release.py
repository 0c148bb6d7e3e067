"""When a live drag counts as released, measured in the drag's own rhythm.

Blender reports a handle's motion once per pass of its main loop, and a pass
lasts as long as the redraw: a few milliseconds in Rendered shading from the
camera, a third of a second in Solid view of a large point cloud. A fixed
"no motion for 0.3 s" rule therefore takes every step of a slow-redrawing drag
for a release. Here the quiet time that means "released" is the settle delay
or a few of the drag's own cycles, whichever is longer. A cycle is the typical
gap between the handle's recent moves, or between the live timer's recent
ticks when the handle has no history yet (the first move of a drag); both are
capped, so a pause of several seconds is a release however slow the view is.
"""

from collections import deque
from statistics import median

RELEASE_CYCLES = 2.5   # quiet cycles that make a release
MAX_CYCLE = 3.0        # s: a longer gap is a pause, not a drag's rhythm
HISTORY = 5            # recent gaps the rhythm is taken from


class ReleaseClock:
    """The moves and ticks of one splat's live drag; says when the drag has come to rest."""

    def __init__(self):
        self.last_move = None
        self.last_tick = None
        self._move_gaps = deque(maxlen=HISTORY)
        self._tick_gaps = deque(maxlen=HISTORY)

    def moved(self, now):
        """A handle of the splat moved at ``now`` (seconds, monotonic)."""
        if self.last_move is not None and 0 <= now - self.last_move <= MAX_CYCLE:
            self._move_gaps.append(now - self.last_move)
        self.last_move = now

    def ticked(self, now):
        """The live timer ran at ``now``."""
        if self.last_tick is not None and 0 <= now - self.last_tick <= MAX_CYCLE:
            self._tick_gaps.append(now - self.last_tick)
        self.last_tick = now

    def cycle(self):
        """Seconds of one cycle of this drag (0 when nothing is known yet)."""
        gaps = self._move_gaps or self._tick_gaps
        return median(gaps) if gaps else 0.0

    def quiet_needed(self, settle):
        """Seconds without a move after which the drag is released."""
        return max(settle, RELEASE_CYCLES * self.cycle())

    def released(self, now, settle):
        """True when no handle has moved for long enough (always, when none ever moved)."""
        if self.last_move is None:
            return True
        return now - self.last_move >= self.quiet_needed(settle)
