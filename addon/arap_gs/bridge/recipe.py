"""The engine's JSON recipe from an object's stored edit parameters and its handles.

All lengths in the recipe are in the splat's local frame (the file's axes).
"""

PARAMETERS = ("nodes", "k", "k_interp", "iterations", "seed", "weights", "interpolation")


def build_recipe(parameters, handles, region=None):
    """A recipe dict (see docs/recipes.md).

    parameters: dict with the :data:`PARAMETERS` keys; handles: recipe handle
    dicts (bridge.handles.handle_entry); region: (box_min, box_max) or None.
    """
    missing = [p for p in PARAMETERS if p not in parameters]
    if missing:
        raise ValueError(f"edit parameters missing: {', '.join(missing)}")
    if not handles:
        raise ValueError("the edit has no handles: add a drag handle (and anchors) first")
    if not any(h["kind"] == "drag" for h in handles):
        raise ValueError("the edit has only anchors: add a drag handle to move something")
    recipe = {key: parameters[key] for key in PARAMETERS}
    recipe["handles"] = list(handles)
    if region is not None:
        box_min, box_max = (list(map(float, corner)) for corner in region)
        recipe["region"] = {"box_min": box_min, "box_max": box_max}
    return recipe
