"""A refinement running in a worker thread, polled from Blender's main thread.

The worker only calls :func:`arap_gs.refine` on Scenes and Cameras prepared on the
main thread (it never touches Blender data); the engine releases the GIL while
it computes and calls ``progress`` from the worker, which records the state and
returns the cancel flag. The main thread polls :meth:`RefineJob.poll` (a modal
operator's timer, or a loop in a script) and writes the result back only when
the job finished without being cancelled — so Esc leaves the object as it was.
"""

import threading
import time


class RefineJob:
    def __init__(self, deformed, original, cameras, images=None, listener=None, **options):
        """Arguments as arap_gs.refine (deformed, original: Scenes; cameras: list or dataset path).

        ``listener(iteration, iterations, loss, seconds_left)`` is also told of progress
        (from the worker thread); returning True cancels, like :meth:`cancel`.
        """
        self._args = (deformed, original, cameras, images)
        self._listener = listener
        self._options = options
        self._cancel = threading.Event()
        self.iteration, self.iterations, self.loss, self.seconds_left = 0, 0, None, None
        self.result, self.report, self.error = None, None, None
        self.started, self.ended = None, None  # time.monotonic() at start() and when the worker ended
        self._thread = threading.Thread(target=self._run, name="arap_gs refine", daemon=True)

    def start(self):
        self.started = time.monotonic()
        self._thread.start()
        return self

    def _progress(self, iteration, iterations, loss, seconds_left):
        self.iteration, self.iterations, self.loss, self.seconds_left = iteration, iterations, loss, seconds_left
        if self._listener is not None and self._listener(iteration, iterations, loss, seconds_left):
            self._cancel.set()
        return self._cancel.is_set()

    def _run(self):
        from .. import refine

        try:
            self.result, self.report = refine(*self._args, progress=self._progress, **self._options)
        except Exception as exc:  # handed to the main thread, which reports it
            self.error = exc
        finally:
            self.ended = time.monotonic()

    def cancel(self):
        self._cancel.set()

    @property
    def cancelled(self):
        return self._cancel.is_set()

    @property
    def done(self):
        return self.started is not None and not self._thread.is_alive()

    def wait(self, timeout=None):
        self._thread.join(timeout)
        return self.done

    def wall_seconds(self):
        """Seconds from start() to the end of the worker (or to now while it runs): the time the artist
        waited. (The report's ``seconds`` hold the engine's stages and their ``total`` side by side, so
        their sum, which Refine once reported, counted the time about twice.)"""
        if self.started is None:
            return 0.0
        return (self.ended if self.ended is not None else time.monotonic()) - self.started

    def summary(self, name):
        """The report of a finished job, e.g. "Refined biker in 212.4 s (1,234 Gaussians, 800 iterations)"."""
        report = self.report or {}
        trained = report.get("trainable", report.get("moved"))
        details = [f"{trained:,} Gaussians" if isinstance(trained, int) else None,
                   f"{self.iterations:,} iterations" if self.iterations else None]
        details = ", ".join(d for d in details if d)
        return f"Refined {name} in {self.wall_seconds():.1f} s" + (f" ({details})" if details else "")

    def fraction(self):
        return self.iteration / self.iterations if self.iterations else 0.0

    def status(self):
        """One line for the status bar."""
        if not self.iterations:
            return "ARAP-GS refine: preparing supervision (renders, prior)..."
        text = f"ARAP-GS refine: iteration {self.iteration}/{self.iterations}"
        if self.loss is not None:
            text += f", loss {self.loss:.4f}"
        if self.seconds_left is not None:
            text += f", about {self.seconds_left:.0f} s left"
        return text + " (Esc cancels)"

    def poll(self):
        """'running', 'finished', 'cancelled' or 'failed' (then ``error`` says why)."""
        if not self.done:
            return "running"
        if self.error is not None:
            return "failed"
        if self.cancelled or (self.report or {}).get("cancelled"):
            return "cancelled"
        return "finished"
