"""Runs over a track's frames: :func:`animate` (a numbered splat file per frame) and :func:`bake` (a bake
cache), in this process or as tasks of a Dask cluster, resumable, every output written atomically.

Both go through :class:`frame_jobs.FrameWorker` for every frame, wherever it runs, so the CLI's
``animate``, the add-on's bake and a distributed run give the same bytes for a frame.
"""

import glob
import os
import threading
import time

from ..native import Cancelled
from .bake_cache import REST_SCENE, BakeCache, frame_file_name, frame_key
from .dask_cluster import DEFAULT_CONNECT_TIMEOUT, check_address, connect, run_frames, worker_count
from .frame_jobs import BAKE, FILES, FrameJob, FrameWorker, load_checked_scene
from .output_pattern import check_pattern, frame_path
from .scene_hash import scene_sha256
from .track import Track


def animate(scene, track, output, frames=None, scheduler=None, overwrite=False, progress=None, cancel=None,
            check_scene=True, ascii=False, spz_version=4, connect_timeout=DEFAULT_CONNECT_TIMEOUT,
            max_gaussians=None):
    """Writes every frame of ``track`` (or ``frames``, a list of its frame numbers) as a splat file.

    ``scene``: the rest scene (a path, or a Scene for a run in this process); ``track``: a Track or
    a path; ``output``: a pattern such as ``frames/walk_####.ply`` (output_pattern.py; any format
    save_splats writes). A frame whose file exists is skipped unless ``overwrite`` (a file appears
    only once complete, so an existing one is whole). ``scheduler``: ``tcp://HOST:PORT`` of a Dask
    cluster whose workers see ``scene`` and the output folder at the same paths. ``progress(event)``
    after each frame (a dict: frame, done, total, skipped, seconds_left, ...) may return True to stop;
    so may setting ``cancel`` (a threading.Event), also in the middle of a frame: the frames done stay,
    and ``arap_gs.Cancelled`` is raised. ``check_scene``: refuse a scene whose SHA-256 is not the
    track's. ``max_gaussians``: as for load_splats, where the scene is read (here and on the workers).
    Returns the run's report (a dict).
    """
    run = _Run(scene, track, frames, check_scene, scheduler, max_gaussians)
    pattern = check_pattern(output)
    scene_path = _scene_path_for_workers(run, scheduler, "animate")
    job = FrameJob(FILES, scene_path, run.sha256, run.track.edit_json, pattern, bool(ascii), int(spz_version),
                   max_gaussians)
    _refuse_overwriting_the_scene(run, pattern)
    todo = [f for f in run.frames if overwrite or not os.path.exists(frame_path(pattern, f))]
    report = run.execute(job, todo, scheduler, progress, cancel, connect_timeout)
    _remove_temporaries([(frame_path(pattern, f), ".tmp-*") for f in run.frames])  # save_splats' temporaries
    report["output"] = pattern
    return report


def bake(scene, track, folder, frames=None, scheduler=None, progress=None, cancel=None, check_scene=True,
         connect_timeout=DEFAULT_CONNECT_TIMEOUT, max_gaussians=None):
    """Bakes every frame of ``track`` (or ``frames``) into the bake cache ``folder`` (bake_cache.py).

    Frames already baked for this track are kept (a bake resumes); a cache made for another rest
    scene, edit or engine is replaced. With ``scheduler`` and an in-memory ``scene``, the scene is
    first written to ``folder/rest.ply`` for the workers. Other arguments as :func:`animate`.
    """
    run = _Run(scene, track, frames, check_scene, scheduler, max_gaussians)
    cache = BakeCache(folder)
    cache.prepare(run.track, run.scene.count, run.scene.sh_degree)
    if scheduler is not None and run.scene_path is None:
        run.scene_path = _stage_rest_scene(run, cache.folder)
    scene_path = _scene_path_for_workers(run, scheduler, "bake")
    job = FrameJob(BAKE, scene_path, run.sha256, run.track.edit_json, cache.folder, max_gaussians=max_gaussians)
    todo = [f for f in run.frames
            if not cache.is_complete(f, frame_key(run.sha256, run.track.recipe_json(f)))]
    report = run.execute(job, todo, scheduler, progress, cancel, connect_timeout)
    _remove_temporaries([(os.path.join(cache.folder, frame_file_name(f)), ".*.tmp") for f in run.frames])
    report["bake"] = cache.folder
    report["bytes"] = cache.size_bytes()
    return report


class BakeSession:
    """A bake made one frame at a time, for a caller that keeps its own loop (the add-on's modal
    Bake operator, a render job baking the frame it needs): the cache is prepared and the edit
    precomputed once, then :meth:`bake_frame` makes any frame, exactly as :func:`bake` does
    (the same FrameWorker). ``todo`` lists the frames not yet complete for the track.
    """

    def __init__(self, scene, track, folder, check_scene=True, progress=None):
        self._run = _Run(scene, track, None, check_scene, None, None)
        self.track = self._run.track
        self.cache = BakeCache(folder)
        self.cache.prepare(self.track, self._run.scene.count, self._run.scene.sh_degree)
        self._job = FrameJob(BAKE, self._run.scene_path, self._run.sha256, self.track.edit_json, self.cache.folder)
        self._worker = FrameWorker(self._job, self._run.scene, progress)

    @property
    def todo(self):
        return [f for f in self._run.frames if not self.cache.is_complete(f, self._key(f))]

    def bake_frame(self, frame):
        """Solves and writes ``frame`` (atomically); returns what was done (frame, path, solve_s, write_s)."""
        self.track.index(frame)
        return self._worker.run(self._job, int(frame), self.track.recipe_json(frame))

    def _key(self, frame):
        return frame_key(self._run.sha256, self.track.recipe_json(frame))


def select_frames(track_frames, start=None, end=None, step=1):
    """The track's frames from ``start`` to ``end`` (inclusive; None: no bound) every ``step`` frames
    counted from ``start`` (or from the first frame), ascending."""
    if step < 1:
        raise ValueError(f"step: must be >= 1, got {step}")
    chosen = sorted(f for f in track_frames if (start is None or f >= start) and (end is None or f <= end))
    origin = start if start is not None else (chosen[0] if chosen else 0)
    return [f for f in chosen if (f - origin) % step == 0]


class _Run:
    """The parts every run shares: the track, the rest scene (checked against it), the frames chosen."""

    def __init__(self, scene, track, frames, check_scene, scheduler, max_gaussians):
        if scheduler is not None:
            check_address(scheduler)
        self.track = track if isinstance(track, Track) else Track.load(track)
        if isinstance(scene, (str, os.PathLike)):
            from ..scene import load_splats

            self.scene_path = os.path.abspath(os.fspath(scene))
            self.scene = load_splats(self.scene_path, max_gaussians=max_gaussians)
        else:
            self.scene_path = None
            self.scene = scene
        self.sha256 = scene_sha256(self.scene)
        where = self.scene_path or "scene"
        if check_scene and self.sha256 != self.track.scene_sha256:
            raise ValueError(f"{where}: its SHA-256 is {self.sha256}, the track {self.track.source} was made for a rest "
                             f"scene with {self.track.scene_sha256}: it animates another scene")
        if check_scene and self.track.scene_count not in (None, self.scene.count):
            raise ValueError(f"{where}: has {self.scene.count} Gaussians, the track's rest scene "
                             f"{self.track.scene_count}")
        chosen = self.track.frames if frames is None else list(frames)
        for frame in chosen:
            self.track.index(frame)  # ValueError naming the track when it has no such frame
        self.frames = sorted(set(int(f) for f in chosen))
        if not self.frames:
            raise ValueError(f"{self.track.source}: no frame to make (the frames chosen are none of the track's)")

    def execute(self, job, todo, scheduler, progress, cancel, connect_timeout):
        t0 = time.perf_counter()
        cancel = cancel or threading.Event()
        report = {"frames": [], "skipped": [f for f in self.frames if f not in set(todo)],
                  "scene_sha256": self.sha256, "track": self.track.source, "scheduler": scheduler}
        done = [0]

        def on_done(result):
            report["frames"].append(result)
            done[0] += 1
            elapsed = time.perf_counter() - t0
            event = dict(result, done=done[0], total=len(todo), skipped=len(report["skipped"]),
                         seconds_left=elapsed / done[0] * (len(todo) - done[0]))
            stop = progress(event) if progress else False
            if stop:
                cancel.set()
            return bool(stop) or cancel.is_set()

        if todo and scheduler is None:
            self._execute_here(job, todo, on_done, cancel, report)
        elif todo:
            client = connect(scheduler, connect_timeout)
            try:
                report["workers"] = worker_count(client)
                run_frames(client, job, [(f, self.track.recipe_json(f)) for f in todo], on_done)
            finally:
                client.close()
        report["frames"].sort(key=lambda r: r["frame"])
        report["seconds"] = time.perf_counter() - t0
        report["frames_per_s"] = len(todo) / report["seconds"] if todo and report["seconds"] > 0 else None
        return report

    def _execute_here(self, job, todo, on_done, cancel, report):
        t = time.perf_counter()
        worker = FrameWorker(job, self.scene, progress=lambda stage, fraction: cancel.is_set())
        report["precompute_s"] = time.perf_counter() - t
        for frame in todo:
            if on_done(worker.run(job, frame, self.track.recipe_json(frame))):
                raise Cancelled()


def _scene_path_for_workers(run, scheduler, command):
    if scheduler is None:
        return run.scene_path
    if run.scene_path is None:
        raise ValueError(f"{command} with a scheduler: the rest scene must be a file the workers can read "
                         "(pass its path)")
    return run.scene_path


def _stage_rest_scene(run, folder):
    """``folder/rest.ply`` holding the run's rest scene (written unless it holds it already)."""
    from ..scene import save_splats

    path = os.path.join(folder, REST_SCENE)
    if os.path.exists(path):
        try:
            load_checked_scene(path, run.sha256)
            return path
        except ValueError:
            pass
    save_splats(run.scene, path)
    load_checked_scene(path, run.sha256)  # the workers will check it too; fail here first
    return path


def _refuse_overwriting_the_scene(run, pattern):
    if run.scene_path is None:
        return
    for frame in run.frames:
        path = frame_path(pattern, frame)
        if os.path.exists(path) and os.path.samefile(path, run.scene_path):
            raise ValueError(f"{pattern}: frame {frame} would overwrite the rest scene {run.scene_path}; "
                             "choose another output name")


def _remove_temporaries(outputs):
    """Removes what killed writers left beside these outputs: (path, glob of the temporary's tail).

    Called once every frame of a run is done; a temporary never counts as an output anyway.
    """
    for path, tail in outputs:
        for leftover in glob.glob(glob.escape(path) + tail):
            try:
                os.remove(leftover)
            except OSError:
                pass
