"""The edit of a splat object: its stored parameters and handles as a recipe,
the one-shot deformation from the rest state, and Reset (live mode: blender/live.py).

Non-destructive: the first edit copies the rest state aside (splat_object's rest
datablock); every solve starts from it, so an edit can be changed and solved again
at any time, and Reset puts it back.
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


def recipe_of(obj, depsgraph=None):
    """(recipe dict in the splat's local frame, warnings) from the stored parameters and handles
    (the handles as evaluated in ``depsgraph`` when given: a render job's frame)."""
    so.record(obj)
    entries, warnings = ah.recipe_handles(obj, depsgraph)
    return br.build_recipe(edit_parameters(obj), entries, region(obj)), warnings


def rest_scene(obj, warnings=None):
    """The rest state as an arap_gs.Scene (copies the rest aside first if this is the first edit)."""
    if not so.has_rest_copies(obj):
        so.ensure_rest_copies(obj)
        so.new_edit_token(obj)
    return so.scene_from_object(obj, rest=True, keep_layout=False, warnings=warnings)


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
    rest = rest_scene(obj, warnings)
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
    return restored
