"""Live mode: the splat follows its handles while they move.

A ``depsgraph_update_post`` handler only records which splat objects had a
handle moved (it sees transform updates; it never solves). A timer then does
the work on the main thread: every ``live_interval`` seconds it re-solves the
node positions with a cached coarse Deformer (:class:`LiveSolver`: the
preferences' live nodes and iterations; the factorisation is reused while the
handles' kind, centre and radius stay the same) and writes positions only;
once no handle has moved for ``settle_delay`` seconds (the handle was released)
the edit is solved with its own parameters, as Deform does, and every deformed
attribute (positions, rotations, scales, SH) is written.

Timers never run in background mode: tests call :func:`record_updates` (or
``view_layer.update()``, which runs the handler) and :func:`tick` directly.
"""

import json
import time

import bpy
from bpy.app.handlers import persistent

from .adapter import edit
from .adapter import splat_object as so
from .preferences import preferences

LIVE_NODES, LIVE_ITERATIONS = 4096, 4
_DEFAULT_INTERVAL, _DEFAULT_SETTLE = 0.05, 0.3


def live_recipe(recipe, live_nodes, live_iterations):
    """The recipe a live preview solves: at most ``live_nodes`` nodes and ``live_iterations`` iterations."""
    coarse = dict(recipe)
    coarse["nodes"] = min(int(recipe["nodes"]), int(live_nodes))
    coarse["iterations"] = min(int(recipe["iterations"]), int(live_iterations))
    return coarse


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
        self.timings = {}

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


# splat object name -> its LiveSolver
_SOLVERS = {}
# splat object name -> {"moved": time of the last handle move, "solved": time of the last live solve}
_pending = {}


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


def drop(obj_name=None):
    """Forgets the cached solver of one object (or of all)."""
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


def record_updates(depsgraph, now=None):
    """Notes the live splat objects whose handles moved in this depsgraph update."""
    now = time.monotonic() if now is None else now
    for update in depsgraph.updates:
        splat = _moved_splat(update)
        if splat is not None:
            entry = _pending.setdefault(splat.name, {"moved": now, "solved": -1.0})
            entry["moved"] = now


@persistent
def on_depsgraph_update(scene, depsgraph):
    record_updates(depsgraph)


def tick(now=None):
    """One timer step: live solves for moved handles, full updates for released ones.

    Returns what happened, per object: "live", "full" or an error message.
    """
    now = time.monotonic() if now is None else now
    interval, settle = _timings()
    done = {}
    for name, entry in list(_pending.items()):
        obj = bpy.data.objects.get(name)
        if obj is None or not so.is_splat(obj) or not so.settings(obj).live:
            _pending.pop(name, None)
            continue
        try:
            if now - entry["moved"] >= settle:
                live_step(obj, full=True)
                _pending.pop(name, None)
                done[name] = "full"
            elif now - entry["solved"] >= interval:
                live_step(obj, full=False)
                entry["solved"] = now
                done[name] = "live"
        except (ValueError, RuntimeError, ImportError) as exc:
            _pending.pop(name, None)
            done[name] = str(exc)
            print(f"ARAP-GS live update of {name!r} failed: {exc}")
    return done


def _timer():
    tick()
    return _timings()[0]


def set_enabled(obj, enabled):
    """Called when an object's Live option changes: a first full solve, or dropping the cache."""
    if enabled:
        _pending[obj.name] = {"moved": -1e9, "solved": -1.0}
    else:
        _pending.pop(obj.name, None)
        drop(obj.name)


def register():
    if on_depsgraph_update not in bpy.app.handlers.depsgraph_update_post:
        bpy.app.handlers.depsgraph_update_post.append(on_depsgraph_update)
    if not bpy.app.timers.is_registered(_timer):
        bpy.app.timers.register(_timer, first_interval=0.1, persistent=True)


def unregister():
    if on_depsgraph_update in bpy.app.handlers.depsgraph_update_post:
        bpy.app.handlers.depsgraph_update_post.remove(on_depsgraph_update)
    if bpy.app.timers.is_registered(_timer):
        bpy.app.timers.unregister(_timer)
    _pending.clear()
    drop()
