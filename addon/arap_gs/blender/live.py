"""Live mode: the splat follows its handles while they move.

A ``depsgraph_update_post`` handler only records which splat objects had a
handle moved (it sees transform updates; it never solves). A timer then does
the work on the main thread: every ``live_interval`` seconds it re-solves the
node positions with a cached coarse Deformer (:class:`LiveSolver`: the
preferences' live nodes and iterations; the factorisation is reused while the
handles' kind, centre and radius stay the same) and writes positions only;
once no handle has moved for ``settle_delay`` seconds or a few of the drag's own
cycles, whichever is longer (bridge/live_release.py: a slow redraw is not a release)
the edit is solved with its own parameters, as Deform does, in a worker thread
(:class:`ReleaseJob`; seconds for a million Gaussians), and a later tick writes
every deformed attribute (positions, rotations, scales, SH). A handle that moves
again meanwhile cancels the job and live steps go on, so moving a handle never
waits for more than one step.

Timers never run in background mode: tests call :func:`record_updates` (or
``view_layer.update()``, which runs the handler) and :func:`tick` directly.
"""

import json
import threading
import time

import bpy
from bpy.app.handlers import persistent

from ..bridge.callback_forwarding import forward
from ..bridge import live_status
from ..bridge.live_preview import LIVE_ITERATIONS, LIVE_NODES, live_recipe  # noqa: F401 (also live.*)
from ..bridge.live_release import ReleaseClock
from ..bridge.live_status import StepRate
from . import live_watch, ui_state
from .adapter import edit
from .adapter import splat_object as so
from .preferences import preferences

_DEFAULT_INTERVAL, _DEFAULT_SETTLE = 0.05, 0.3


class LiveSolver:
    """The live Deformer kept between handle moves, valid for one edit token and parameter set.

    While a handle moves, a coarse Deformer (the live preferences' nodes and
    iterations) re-solves the node positions, keeping its factorisation while
    the handles' kinds, centres and radii stay the same. On release the edit is
    solved afresh with its own parameters from the same rest scene: an engine
    solve continues from the previous one (warm start), and after a drag that
    history would make the result differ from Deform's; a fresh solve gives
    exactly what Deform gives.
    """

    def __init__(self, obj, recipe, live_nodes, live_iterations):
        from .. import Deformer

        self.parameters = (edit.edit_parameters(obj), edit.region(obj), live_nodes, live_iterations)
        self.rest = edit.rest_scene(obj)
        self.token = so.settings(obj).edit_token  # after rest_scene, which may make a new one
        self.recipe = recipe
        self.live = Deformer(self.rest, live_recipe(recipe, live_nodes, live_iterations))
        self.out = self.rest.copy()
        self._release_out = None
        self.timings = {}

    def release_out(self):
        """The scene release jobs write into (made once: a copy of a large scene takes a while)."""
        if self._release_out is None:
            self._release_out = self.rest.copy()
        return self._release_out

    def matches(self, obj, live_nodes, live_iterations):
        return (self.token == so.settings(obj).edit_token
                and self.parameters == (edit.edit_parameters(obj), edit.region(obj), live_nodes, live_iterations))

    def step(self, obj, handles, full):
        """Solves for ``handles``; writes positions (coarse solve) or, when ``full``, every attribute.

        ``timings`` then holds the seconds of each stage (precompute, solve, apply, write).
        """
        from .. import Deformer

        t0 = time.perf_counter()
        solver = Deformer(self.rest, dict(self.recipe, handles=handles)) if full else self.live
        t1 = time.perf_counter()
        solver.solve(handles)
        t2 = time.perf_counter()
        solver.apply(self.out, part="all" if full else "positions")
        t3 = time.perf_counter()
        so.write_deformed_scene(obj, self.out, positions_only=not full)
        t4 = time.perf_counter()
        self.timings = {"precompute": t1 - t0, "solve": t2 - t1, "apply": t3 - t2, "write": t4 - t3}
        return solver


class ReleaseJob:
    """The full solve on release, in a worker thread: a fresh Deformer with the edit's own
    parameters from the live solver's rest scene, its result in a scene of its own (the
    live steps keep theirs). The engine releases the GIL while it works; ``cancel`` stops
    it at the engine's next progress report."""

    def __init__(self, solver, handles, moved):
        self.solver, self.handles, self.moved = solver, handles, moved
        self.out = solver.release_out()  # one job per object at a time: the buffer is free
        self.error, self.deformer = None, None
        self._cancel = threading.Event()
        self._thread = threading.Thread(target=self._run, name="arap_gs live release", daemon=True)
        self._thread.start()

    def _run(self):
        from .. import Deformer

        try:
            t0 = time.perf_counter()
            deformer = Deformer(self.solver.rest, dict(self.solver.recipe, handles=self.handles),
                                progress=lambda stage, fraction: self._cancel.is_set())
            deformer.solve(self.handles)
            deformer.apply(self.out, part="all")
            self.seconds = time.perf_counter() - t0
            self.deformer = deformer
        except Exception as exc:  # handed to the main thread, which reports it
            self.error = exc

    @property
    def done(self):
        return not self._thread.is_alive()

    def cancel(self):
        self._cancel.set()

    def wait(self, timeout=None):
        self._thread.join(timeout)
        return self.done


# splat object name -> its LiveSolver
_SOLVERS = {}
# splat object name -> {"clock": its ReleaseClock (the time of the last handle move, the drag's rhythm),
#                        "solved": time of the last live solve, "job": a ReleaseJob in progress}
_pending = {}


def _entry(name):
    return _pending.setdefault(name, {"solved": -1.0, "clock": ReleaseClock()})


def last_move(name):
    """Time (time.monotonic) of the last recorded handle move of ``name``; None before the first."""
    entry = _pending.get(name)
    return None if entry is None else entry["clock"].last_move


def _live_settings():
    prefs = preferences()
    if prefs is None:
        return LIVE_NODES, LIVE_ITERATIONS
    return prefs.live_nodes, prefs.live_iterations


def _timings():
    prefs = preferences()
    if prefs is None:
        return _DEFAULT_INTERVAL, _DEFAULT_SETTLE
    return prefs.live_interval, prefs.settle_delay


def live_solver(obj):
    """The cached live solver of ``obj`` and the handles now, rebuilt when the rest or the parameters changed."""
    live_nodes, live_iterations = _live_settings()
    solver = _SOLVERS.get(obj.name)
    recipe, _ = edit.recipe_of(obj)
    if solver is None or not solver.matches(obj, live_nodes, live_iterations):
        solver = LiveSolver(obj, recipe, live_nodes, live_iterations)
        _SOLVERS[obj.name] = solver
    return solver, recipe["handles"]


def live_step(obj, full=False):
    """One live update of ``obj`` from its handles' current poses. Returns seconds taken."""
    t0 = time.perf_counter()
    solver, handles = live_solver(obj)
    deformer = solver.step(obj, handles, full)
    if full:
        so.settings(obj).last_report = json.dumps(edit.summarise(deformer.report(), time.perf_counter() - t0, []))
    return time.perf_counter() - t0


def forget_moves(name):
    """Forgets the handle moves recorded for ``name`` and not yet solved (Reset has just put the splat
    back at rest: a pending live step would deform it again). The next move starts a drag afresh."""
    _pending.pop(name, None)


def drop(obj_name=None):
    """Forgets the cached solver of one object (or of all), cancelling a release in progress."""
    names = list(_pending) if obj_name is None else [obj_name]
    for name in names:
        job = _pending.get(name, {}).pop("job", None)
        if job is not None:
            job.cancel()
    if obj_name is None:
        _SOLVERS.clear()
    else:
        _SOLVERS.pop(obj_name, None)


# --- the handler and the timer ---------------------------------------------------------------


def _moved_splat(update):
    if not update.is_updated_transform or not isinstance(update.id, bpy.types.Object):
        return None
    obj = update.id.original
    handle = getattr(obj, "arap_gs_handle", None)
    if handle is None or not handle.is_handle or handle.splat is None:
        return None
    splat = handle.splat
    return splat if so.is_splat(splat) and so.settings(splat).live else None


_handle_poses = {}  # handle object name -> its world matrix when a move of it was last recorded


def _pose_changed(handle):
    """Whether the handle's pose differs from the one last recorded (a grab's confirmation, say, sends
    a transform update of a handle that no longer moves: no move, and no new drag)."""
    pose = tuple(tuple(row) for row in handle.matrix_world)
    if _handle_poses.get(handle.name) == pose:
        return False
    _handle_poses[handle.name] = pose
    return True


def record_updates(depsgraph, now=None):
    """Notes the live splat objects whose handles moved in this depsgraph update."""
    now = time.monotonic() if now is None else now
    for update in depsgraph.updates:
        splat = _moved_splat(update)
        if splat is not None and _pose_changed(update.id.original):
            _entry(splat.name)["clock"].moved(now)
            live_watch.moved(_status(splat.name), now)


@persistent
def on_depsgraph_update(scene, depsgraph):
    record_updates(depsgraph)


def _finish_release(obj, entry):
    """Writes a finished release job's result; "full", or None when it no longer applies."""
    job = entry.pop("job")
    if job.error is not None:
        if isinstance(job.error, _cancelled_type()):
            return None
        raise job.error
    solver = _SOLVERS.get(obj.name)
    moved_again = job.moved != entry["clock"].last_move
    if moved_again or solver is not job.solver or not solver.matches(obj, *_live_settings()):
        return None  # moved again, or the edit changed: the live steps go on
    so.write_deformed_scene(obj, job.out)
    so.settings(obj).last_report = json.dumps(edit.summarise(job.deformer.report(), job.seconds, []))
    return "full"


def _cancelled_type():
    from .. import Cancelled

    return Cancelled


def _step(obj, entry, now, interval, settle):
    """What one tick does for one object: "live", "releasing", "full" or None (nothing due)."""
    job, clock = entry.get("job"), entry["clock"]
    if job is not None:
        current = job.moved == clock.last_move
        if not current:
            job.cancel()  # the handle moved again: this release is out of date
        if not job.done:
            return "releasing" if current else _live_if_due(obj, entry, now, interval)
        if _finish_release(obj, entry) == "full":
            _pending.pop(obj.name, None)  # the next drag starts a rhythm of its own
            return "full"
    if clock.released(now, settle):
        solver, handles = live_solver(obj)
        entry["job"] = ReleaseJob(solver, handles, clock.last_move)
        return "releasing"
    return _live_if_due(obj, entry, now, interval)


def _live_if_due(obj, entry, now, interval):
    if now - entry["solved"] < interval:
        return None
    live_step(obj, full=False)
    entry["solved"] = now
    return "live"


def tick(now=None):
    """One timer step: live solves for moved handles, release solves for resting ones.

    Returns what happened, per object: "live" (a live step), "releasing" (the full solve
    runs in its worker), "full" (its result was written) or an error message.
    """
    now = time.monotonic() if now is None else now
    interval, settle = _timings()
    live_watch.ensure_running()
    done = {}
    for name, entry in list(_pending.items()):
        obj = bpy.data.objects.get(name)
        if obj is None or not so.is_splat(obj) or not so.settings(obj).live:
            drop(name)
            _pending.pop(name, None)
            continue
        if ui_state.refining(name):
            continue  # Refine writes its result back at its end; the handles' moves wait for it
        entry["clock"].ticked(now)
        try:
            what = _step(obj, entry, now, interval, settle)
        except (ValueError, RuntimeError, ImportError) as exc:
            drop(name)
            _pending.pop(name, None)
            done[name] = str(exc)
            _set_status(name, "failed", now, str(exc))
            print(f"ARAP-GS live update of {name!r} failed: {exc}")
            continue
        if what is not None:
            done[name] = what
            _set_status(name, what, now)
    _redraw_if_the_indicator_changed(now)
    return done


_shown = {}  # splat object name -> the indicator's text last asked to be drawn


def _redraw_if_the_indicator_changed(now):
    """The indicator's text also changes with time alone (a drag at rest, a handle released), when
    nothing else redraws the view: the 3D views are redrawn when it does."""
    texts = {name: status_text(name, now) for name in ui_state.LIVE_OBJECTS}
    if texts == _shown:
        return
    _shown.clear()
    _shown.update(texts)
    for window in bpy.context.window_manager.windows:
        for area in window.screen.areas:
            if area.type == "VIEW_3D":
                area.tag_redraw()


def _status(name):
    """The live status of ``name`` (ui_state.LIVE_STATUS): what the panel and the view's indicator show."""
    return ui_state.LIVE_STATUS.setdefault(name, {"state": "", "rate": StepRate(), "message": "", "cycle": 0.0})


def _set_status(name, what, now, message=""):
    status = _status(name)
    status["state"], status["message"] = what, message
    if what == "live":
        status["rate"].step(now)
        entry = _pending.get(name)
        if entry is not None:
            status["cycle"] = entry["clock"].cycle()


def status_text(name, now=None):
    """What live mode is doing for ``name``, e.g. "following (1.5 steps/s)" (bridge/live_status.py)."""
    status = _status(name)
    return live_status.status_text(status["state"] or "full", live_watch.held(status),
                                   time.monotonic() if now is None else now, status["rate"], status["cycle"],
                                   status["message"], status.get("last_move"))


def finish_release(obj):
    """Before Refine takes the splat: a release solve in progress is waited for and written (the
    splat then holds the full solve, not a live step's approximation), and the drag's pending
    state is forgotten, so no release of a drag from before lands on the refined splat."""
    entry = _pending.pop(obj.name, None)
    if entry is None or entry.get("job") is None:
        return
    entry["job"].wait()
    _finish_release(obj, entry)


def wait_for_releases(timeout=None):
    """Waits for every release job in progress (scripts and tests; the timer never waits)."""
    for entry in list(_pending.values()):
        job = entry.get("job")
        if job is not None:
            job.wait(timeout)


def _timer():
    tick()
    return _timings()[0]


def is_enabled(obj):
    return obj.name in ui_state.LIVE_OBJECTS


def set_enabled(obj, enabled):
    """Switches an object's Live mode: a first full solve, or dropping the cache.

    Live is a mode of the session, kept in ui_state rather than in the .blend, so
    Undo and Redo never switch it (the edit token undone with the data tells the
    cached solver whether it still applies).
    """
    if enabled == is_enabled(obj):
        return
    if enabled:
        ui_state.LIVE_OBJECTS.add(obj.name)
        _pending.pop(obj.name, None)
        _entry(obj.name)
        _set_status(obj.name, "starting", time.monotonic())
    else:
        ui_state.LIVE_OBJECTS.discard(obj.name)
        ui_state.LIVE_STATUS.pop(obj.name, None)
        drop(obj.name)
        _pending.pop(obj.name, None)


@persistent
def on_load_post(*_args):
    """A file was opened: nothing of the previous one is live."""
    drop()
    _pending.clear()
    _handle_poses.clear()
    ui_state.LIVE_OBJECTS.clear()
    ui_state.LIVE_STATUS.clear()


# What Blender holds: the timer by name (bridge/callback_forwarding.py).
_TIMER = forward(__name__, "_timer", 0)


def register():
    if on_depsgraph_update not in bpy.app.handlers.depsgraph_update_post:
        bpy.app.handlers.depsgraph_update_post.append(on_depsgraph_update)
    if on_load_post not in bpy.app.handlers.load_post:
        bpy.app.handlers.load_post.append(on_load_post)
    if not bpy.app.timers.is_registered(_TIMER):
        bpy.app.timers.register(_TIMER, first_interval=0.1, persistent=True)


def unregister():
    if on_depsgraph_update in bpy.app.handlers.depsgraph_update_post:
        bpy.app.handlers.depsgraph_update_post.remove(on_depsgraph_update)
    if on_load_post in bpy.app.handlers.load_post:
        bpy.app.handlers.load_post.remove(on_load_post)
    if bpy.app.timers.is_registered(_TIMER):
        bpy.app.timers.unregister(_TIMER)
    on_load_post()
