"""The edit of a splat object: its stored parameters and handles as a recipe,
the one-shot deformation from the rest state, Reset, and the live solver cache.

Non-destructive: the first edit copies the rest state aside (splat_object's
``arapgs_rest_*`` attributes); every solve starts from it, so an edit can be
changed and solved again at any time, and Reset puts it back.
"""

import json
import time

from ...bridge import recipe as br
from . import handles as ah
from . import splat_object as so


def edit_parameters(obj):
    s = so.settings(obj)
    return {"nodes": s.nodes, "k": s.k, "k_interp": s.k_interp, "iterations": s.iterations, "seed": s.seed,
            "weights": s.weights, "interpolation": s.interpolation}


def region(obj):
    s = so.settings(obj)
    return (tuple(s.region_min), tuple(s.region_max)) if s.use_region else None


def recipe_of(obj):
    """(recipe dict in the splat's local frame, warnings) from the stored parameters and handles."""
    so.record(obj)
    entries, warnings = ah.recipe_handles(obj)
    return br.build_recipe(edit_parameters(obj), entries, region(obj)), warnings


def rest_scene(obj):
    """The rest state as an arap_gs.Scene (copies the rest aside first if this is the first edit)."""
    if not so.has_rest_copies(obj):
        so.ensure_rest_copies(obj)
        so.new_edit_token(obj)
    return so.scene_from_object(obj, rest=True, keep_layout=False)


def summarise(report, seconds, warnings):
    keep = ("iterations", "nodes", "edges", "constrained_nodes", "components", "moved_gaussians")
    summary = {k: report[k] for k in keep if k in report}
    summary["seconds"] = round(seconds, 3)
    summary["warnings"] = list(report.get("warnings", [])) + list(warnings)
    energy = report.get("energy")
    if isinstance(energy, list) and energy:
        summary["final_energy"] = energy[-1]
    return summary


def deform(obj, progress=None):
    """Solves the edit from the rest state and writes the result into the object.

    Returns (summary dict, full engine report). progress(stage, fraction) -> True cancels.
    """
    from ... import deform as engine_deform

    t0 = time.perf_counter()
    recipe, warnings = recipe_of(obj)
    rest = rest_scene(obj)
    edited, report = engine_deform(rest, recipe, out=rest, progress=progress)
    so.write_deformed_scene(obj, edited)
    summary = summarise(report, time.perf_counter() - t0, warnings)
    so.settings(obj).last_report = json.dumps(summary)
    return summary, report


def reset(obj):
    """Restores the rest state; returns False when there was no edit to undo."""
    restored = so.restore_rest(obj)
    if restored:
        so.new_edit_token(obj)
        so.settings(obj).last_report = ""
    _LIVE.pop(obj.name, None)
    return restored


# --- live mode -------------------------------------------------------------------------------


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
        from ... import Deformer

        self.parameters = (edit_parameters(obj), region(obj), live_nodes, live_iterations)
        self.rest = rest_scene(obj)
        self.token = so.settings(obj).edit_token  # after rest_scene, which may make a new one
        self.recipe = recipe
        self.live = Deformer(self.rest, live_recipe(recipe, live_nodes, live_iterations))
        self.out = self.rest.copy()

    def matches(self, obj, live_nodes, live_iterations):
        return (self.token == so.settings(obj).edit_token
                and self.parameters == (edit_parameters(obj), region(obj), live_nodes, live_iterations))

    def step(self, obj, handles, full):
        """Solves for ``handles``; writes positions (coarse solve) or, when ``full``, every attribute."""
        from ... import Deformer

        if full:
            recipe = dict(self.recipe, handles=handles)
            solver = Deformer(self.rest, recipe)
        else:
            solver = self.live
        solver.solve(handles)
        solver.apply(self.out, positions_only=not full)
        so.write_deformed_scene(obj, self.out, positions_only=not full)
        return solver


_LIVE = {}
LIVE_NODES, LIVE_ITERATIONS = 4096, 4


def _live_settings():
    from ..properties import preferences

    prefs = preferences()
    if prefs is None:
        return LIVE_NODES, LIVE_ITERATIONS
    return prefs.live_nodes, prefs.live_iterations


def live_solver(obj):
    """The cached live solvers of ``obj``, rebuilt when the rest state or the parameters changed."""
    live_nodes, live_iterations = _live_settings()
    solver = _LIVE.get(obj.name)
    recipe, _ = recipe_of(obj)
    if solver is None or not solver.matches(obj, live_nodes, live_iterations):
        solver = LiveSolver(obj, recipe, live_nodes, live_iterations)
        _LIVE[obj.name] = solver
    return solver, recipe["handles"]


def live_step(obj, full=False):
    """One live update of ``obj`` from its handles' current poses. Returns seconds taken."""
    t0 = time.perf_counter()
    solver, handles = live_solver(obj)
    deformer = solver.step(obj, handles, full)
    if full:
        so.settings(obj).last_report = json.dumps(summarise(deformer.report(), time.perf_counter() - t0, []))
    return time.perf_counter() - t0


def drop_live(obj_name=None):
    if obj_name is None:
        _LIVE.clear()
    else:
        _LIVE.pop(obj_name, None)
