"""One frame's work, the same code in this process and on a Dask worker: solve it, write it atomically.

A :class:`FrameJob` says what a run makes (splat files under a numbered pattern, or a bake
cache's frames), from which rest scene and edit. :class:`FrameWorker` holds the scene and its
:class:`FrameSolver` and does one frame at a time. A local run makes one worker around the scene
it loaded; a Dask worker process keeps one per process (:func:`run_frame_task`), so it loads
the scene and precomputes the edit once for all the frames it is given.
"""

import dataclasses
import os
import socket
import threading
import time

from ..native import core
from .bake_cache import BakeCache, frame_file_name, frame_key
from .frame_solver import FrameSolver
from .output_pattern import frame_path
from .scene_hash import scene_sha256

FILES, BAKE = "files", "bake"


@dataclasses.dataclass(frozen=True)
class FrameJob:
    """What a run makes. Paths are absolute: a worker on another machine sees the same shared folder."""

    kind: str              # FILES: a splat file per frame under ``target``; BAKE: frames of the cache ``target``
    scene_path: str        # the rest scene a worker loads (None for a run in this process only)
    scene_sha256: str      # its hash (scene_hash.py), checked by each worker against what it loads
    edit_json: str         # the edit, canonical JSON (Track.edit_json)
    target: str            # the output pattern (output_pattern.py) or the bake folder
    ascii: bool = False    # FILES, PLY: ASCII
    spz_version: int = 4   # FILES, SPZ
    max_gaussians: int = None  # the scene reader's memory rule override (load_splats)


class FrameWorker:
    """A rest scene and its frame solver; :meth:`run` makes one frame (one at a time: a lock)."""

    def __init__(self, job, scene, progress=None):
        self.key = (job.scene_path, job.scene_sha256, job.edit_json)
        self.scene = scene
        self.solver = FrameSolver(scene, core().parse_recipe(job.edit_json, "edit"), progress)
        self._out = None
        self._lock = threading.Lock()

    def run(self, job, frame, recipe_json):
        """Solves ``frame`` (its recipe's canonical JSON) and writes it; returns what was done."""
        with self._lock:
            t0 = time.perf_counter()
            if self._out is None:
                self._out = self.scene.copy()  # one buffer for every frame: apply writes every field it owns
            out = self.solver.deform(core().parse_recipe(recipe_json, f"frame {frame}"), out=self._out)
            t1 = time.perf_counter()
            if job.kind == FILES:
                path = frame_path(job.target, frame)
                from ..scene import save_splats

                save_splats(out, path, ascii=job.ascii, spz_version=job.spz_version)
            else:
                path = os.path.join(job.target, frame_file_name(frame))
                BakeCache(job.target).write_frame(frame, frame_key(job.scene_sha256, recipe_json), out,
                                                  self.solver.rows)
            return {"frame": frame, "path": path, "solve_s": t1 - t0, "write_s": time.perf_counter() - t1,
                    "worker": f"{socket.gethostname()}:{os.getpid()}"}


# A Dask worker process's FrameWorker: the scene of the last job it ran, loaded once.
_WORKER = None
_WORKER_LOCK = threading.Lock()


def worker_for(job):
    """This process's FrameWorker for ``job``'s scene and edit, made (the scene loaded) on first use."""
    global _WORKER
    with _WORKER_LOCK:
        key = (job.scene_path, job.scene_sha256, job.edit_json)
        if _WORKER is None or _WORKER.key != key:
            _WORKER = None  # the previous scene is freed before the next one loads
            _WORKER = FrameWorker(job, load_checked_scene(job.scene_path, job.scene_sha256, job.max_gaussians))
        return _WORKER


def load_checked_scene(path, expected_sha256, max_gaussians=None):
    """Loads the rest scene at ``path``; ValueError when it is not the scene the run was made for."""
    from ..scene import load_splats

    scene = load_splats(path, max_gaussians=max_gaussians)
    found = scene_sha256(scene)
    if found != expected_sha256:
        raise ValueError(f"{path}: on {socket.gethostname()} this scene's SHA-256 is {found}, the run's rest scene "
                         f"has {expected_sha256}: every worker must read the same rest scene")
    return scene


def run_frame_task(job, frame, recipe_json):
    """The task a Dask worker runs for one frame."""
    return worker_for(job).run(job, frame, recipe_json)
