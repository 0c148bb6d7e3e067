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
        self.started = None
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
