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


class LiveSolver:
    """A Deformer kept between handle moves, valid for one edit token and parameter set."""

    def __init__(self, obj, recipe):
        from ... import Deformer

        self.token = so.settings(obj).edit_token
        self.parameters = (edit_parameters(obj), region(obj))
        self.rest = rest_scene(obj)
        self.token = so.settings(obj).edit_token  # rest_scene may have made a new one
        self.deformer = Deformer(self.rest, recipe)
        self.out = self.rest.copy()
        self.last_handles = None

    def matches(self, obj):
        return self.token == so.settings(obj).edit_token and self.parameters == (edit_parameters(obj), region(obj))

    def step(self, obj, handles, full):
        """Solves for ``handles`` and writes positions (or, when ``full``, every deformed attribute)."""
        if handles != self.last_handles:
            self.deformer.solve(handles)
            self.last_handles = handles
        self.deformer.apply(self.out, positions_only=not full)
        so.write_deformed_scene(obj, self.out, positions_only=not full)


_LIVE = {}


def live_solver(obj):
    """The cached live solver of ``obj``, rebuilt when the rest state or the parameters changed."""
    solver = _LIVE.get(obj.name)
    recipe, _ = recipe_of(obj)
    if solver is None or not solver.matches(obj):
        solver = LiveSolver(obj, recipe)
        _LIVE[obj.name] = solver
    return solver, recipe["handles"]


def live_step(obj, full=False):
    """One live update of ``obj`` from its handles' current poses. Returns seconds taken."""
    t0 = time.perf_counter()
    solver, handles = live_solver(obj)
    solver.step(obj, handles, full)
    if full:
        so.settings(obj).last_report = json.dumps(summarise(solver.deformer.report(), time.perf_counter() - t0, []))
    return time.perf_counter() - t0


def drop_live(obj_name=None):
    if obj_name is None:
        _LIVE.clear()
    else:
        _LIVE.pop(obj_name, None)
