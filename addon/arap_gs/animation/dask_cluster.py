"""Frames as tasks of an existing Dask distributed cluster (``--scheduler tcp://HOST:PORT``).

Each frame is one task, :func:`frame_jobs.run_frame_task`; a worker process keeps the rest scene
and the edit's precompute between its tasks. Outputs are written by the workers, atomically, to
the run's folder, which every worker must see at the same path (a shared file system). When a
worker dies, the scheduler gives its unfinished frames to the others; a frame half-written by
the dead worker is a temporary file that never counts. Dask itself is imported only here, and
only when a scheduler is given.
"""

import asyncio
import re
import uuid

from ..native import Cancelled
from .frame_jobs import run_frame_task

DEFAULT_CONNECT_TIMEOUT = 10.0
_ADDRESS = re.compile(r"^(tcp|tls)://(\[[0-9A-Fa-f:.]+\]|[A-Za-z0-9_.-]+)(:\d{1,5})?$")


def check_address(address, name="scheduler"):
    """``address`` if it reads as a Dask scheduler address, else ValueError naming it."""
    if not isinstance(address, str) or not _ADDRESS.match(address):
        raise ValueError(f"{name}: expected a Dask scheduler address tcp://HOST:PORT, got {address!r}")
    return address


def connect(address, timeout=DEFAULT_CONNECT_TIMEOUT):
    """A ``distributed.Client`` of the scheduler at ``address``.

    ImportError when Dask distributed is not installed; ConnectionError (an OSError) naming the
    address when no scheduler answers there within ``timeout`` seconds.
    """
    check_address(address)
    try:
        from distributed import Client
    except ImportError:
        raise ImportError("--scheduler needs Dask distributed in this Python (Debian: apt install "
                          "python3-distributed; elsewhere: pip install distributed)") from None
    try:
        return Client(address, timeout=timeout, set_as_default=False)
    except (OSError, TimeoutError) as exc:
        raise ConnectionError(f"{address}: no Dask scheduler answered within {timeout:g} s ({exc})") from None


def run_frames(client, job, recipes, on_done):
    """Runs one task per frame; ``recipes``: [(frame, recipe JSON)] in the order to start them.

    ``on_done(result)`` is called as each frame finishes (in the order they finish); returning True
    cancels the frames not yet done and raises ``arap_gs.Cancelled``. A task's error is raised as
    the task raised it (ValueError for a scene that is not the run's, ...); a frame whose task
    killed workers again and again, or a scheduler lost mid-run, is an OSError naming the frame.
    """
    from distributed import as_completed

    token = uuid.uuid4().hex[:12]
    futures = {}
    for order, (frame, recipe_json) in enumerate(recipes):
        future = client.submit(run_frame_task, job, frame, recipe_json, key=f"arap_gs-frame-{token}-{frame}",
                               pure=False, priority=-order)
        futures[future.key] = (frame, future)
    pending = dict(futures)
    try:
        for future in as_completed([f for _, f in futures.values()], loop=client.loop):
            frame, _ = pending.pop(future.key)
            result = _result_of(future, frame, client)
            if on_done(result):
                raise Cancelled()
    finally:
        if pending:
            client.cancel([f for _, f in pending.values()])


def _result_of(future, frame, client):
    try:
        return future.result()
    except (ValueError, OSError, RuntimeError, ImportError):
        raise  # the task's own error (the engine's, or a failed write), as it would be here
    except (Exception, asyncio.CancelledError) as exc:  # Dask's own: KilledWorker, a cancelled future, lost comms
        kind = type(exc).__name__
        if kind == "KilledWorker":
            raise OSError(f"frame {frame}: the workers that ran it died ({exc}); "
                          "see the workers' logs (memory?)") from None
        raise OSError(f"frame {frame}: lost on the Dask cluster at {client.scheduler.address} ({kind}: {exc})") from None


def worker_count(client):
    """Workers the scheduler knows now."""
    return len(client.scheduler_info().get("workers", {}))
