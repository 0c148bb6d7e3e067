"""The Bake operator's worker: a prepared bake (arap_gs.animation.BakeSession) run a frame at a time in a
thread, so the interface stays responsive, polled by the operator's timer. No bpy: the session was made
on the main thread (it read the handles of every frame there); the thread only solves and writes files.

A frame is written whole or not at all (the cache writes each through a temporary name), so a bake
cancelled with Esc, killed or crashed keeps every frame it finished and no half-written one; baking
again resumes with the frames still missing.
"""

import threading
import time

from .timeline import format_duration, time_left


class BakeJob:
    def __init__(self, session, frames=None):
        self.session = session
        self.frames = list(session.todo if frames is None else frames)
        self.done = 0
        self.error = None
        self.state = "running"
        self._cancel = threading.Event()
        self._started = None
        self._elapsed = 0.0
        self._thread = threading.Thread(target=self._run, name="arap_gs bake", daemon=True)

    def start(self):
        self._started = time.perf_counter()
        self._thread.start()
        return self

    def _run(self):
        try:
            for frame in self.frames:
                if self._cancel.is_set():
                    self.state = "cancelled"
                    return
                self.session.bake_frame(frame)
                self.done += 1
            self.state = "finished"
        except Exception as exc:  # noqa: BLE001 - handed to the operator, which reports it
            self.error, self.state = exc, "failed"
        finally:
            self._elapsed = time.perf_counter() - self._started

    def cancel(self):
        """Stops after the frame being solved (that frame is still written whole)."""
        self._cancel.set()

    def wait(self, timeout=None):
        self._thread.join(timeout)
        return not self._thread.is_alive()

    def poll(self):
        """'running', 'finished', 'cancelled' or 'failed'."""
        return "running" if self._thread.is_alive() else self.state

    @property
    def elapsed(self):
        return time.perf_counter() - self._started if self._thread.is_alive() else self._elapsed

    def fraction(self):
        return 1.0 if not self.frames else self.done / len(self.frames)

    def status(self):
        """The status line: 'Baking frame 12 of 48, 1 min 05 s left'."""
        total = len(self.frames)
        left = format_duration(time_left(self.done, total, self.elapsed))
        return f"Baking frame {min(self.done + 1, total)} of {total}, {left} left (Esc cancels)"

    def summary(self, name):
        kept = len(self.session.track.frames) - len(self.frames)
        text = f"Baked {self.done} frames of {name} in {self.elapsed:.1f} s"
        return text + (f" ({kept} were baked already)" if kept else "")
