"""Running a scripted session in a real Blender window: steps from a timer (the window
must be drawn between them), results into DIR/results.json, then Blender quits."""

import json
import os
import time
import traceback

import bpy


def view3d():
    """(window, the largest 3D view area, its regions by type)."""
    window = bpy.context.window_manager.windows[0]
    area = max((a for a in window.screen.areas if a.type == "VIEW_3D"), key=lambda a: a.width * a.height)
    return window, area, {r.type: r for r in area.regions}


def enable_addon(**preferences):
    """Enables the installed add-on and sets the named preferences of it."""
    import addon_utils

    assert addon_utils.enable("arap_gs", default_set=True) is not None
    prefs = bpy.context.preferences.addons["arap_gs"].preferences
    for name, value in preferences.items():
        setattr(prefs, name, value)
    return prefs


def slow_refine(iterations=3000):
    """Refine preferences that keep a refinement running for seconds, with no prior to load."""
    return {"prior": "none", "refine_iterations": iterations, "refine_size": 96, "refine_orbit": 6}


def in_view(function, active):
    """``function()`` with the largest 3D view as context and the object ``active`` active."""
    bpy.context.view_layer.objects.active = bpy.data.objects[active]
    window, area, regions = view3d()
    with bpy.context.temp_override(window=window, area=area, region=regions["WINDOW"]):
        return function()


def deform_figure_and_save(out):
    """The sample's Figure deformed (its drag handle raised, Deform with an undo step, as a click
    makes) and the session saved as a copy into OUT/deformed.blend; returns that path."""
    bpy.data.objects["Figure.drag"].location.z += 0.15
    assert in_view(lambda: bpy.ops.arap_gs.deform("EXEC_DEFAULT", True), "Figure") == {"FINISHED"}
    path = os.path.join(out, "deformed.blend")
    bpy.ops.wm.save_as_mainfile(filepath=path, copy=True)
    return path


def start_refine(name):
    """Refine of ``name`` started as the button does (modal, a worker thread); what invoke returned."""
    return list(in_view(lambda: bpy.ops.arap_gs.refine("INVOKE_DEFAULT", cameras="ORBIT"), name))


def screenshot(path):
    window, area, _ = view3d()
    with bpy.context.temp_override(window=window, area=area):
        bpy.ops.screen.screenshot(filepath=path)
    return path


def sidebar_region():
    """[x, y, width, height] of the 3D view's sidebar in window pixels (to crop screenshots)."""
    ui = view3d()[2]["UI"]
    return [ui.x, ui.y, ui.width, ui.height]


def open_sidebar_tab(steps=3):
    """Ctrl+Wheel over the sidebar steps through its tabs: Item, Tool, View, ARAP-GS."""
    window, area, regions = view3d()
    ui = regions["UI"]
    x, y = ui.x + ui.width // 2, ui.y + ui.height // 2
    window.event_simulate(type="MOUSEMOVE", value="NOTHING", x=x, y=y)
    for _ in range(steps):
        window.event_simulate(type="WHEELDOWNMOUSE", value="PRESS", x=x, y=y, ctrl=True)


def run_steps(steps, results, out, persistent=False):
    """Runs ``steps`` [(delay before, function)] in order from a timer; a function returning
    False is called again a little later (it waits for something). Any exception ends the run
    with ``results["error"]``. ``persistent``: the timer outlives opening another file (a step
    that opens one)."""
    os.makedirs(out, exist_ok=True)
    results.setdefault("steps", [])
    state = {"i": 0, "t": time.monotonic()}

    def finish():
        with open(os.path.join(out, "results.json"), "w") as f:
            json.dump(results, f, indent=2)
        bpy.ops.wm.quit_blender()
        return None

    def tick():
        delay, step = steps[state["i"]]
        if time.monotonic() - state["t"] < delay:
            return 0.1
        try:
            done = step()
        except Exception:  # recorded for the outer test, then the window closes
            results["error"] = f"{step.__name__}: {traceback.format_exc()}"
            return finish()
        if done is False:
            return 0.05
        results["steps"].append(step.__name__)
        # seconds from the previous step's end to this one's: what each step costs a test run
        results.setdefault("step_seconds", {})[step.__name__] = round(time.monotonic() - state["t"], 2)
        state["i"] += 1
        state["t"] = time.monotonic()
        return finish() if state["i"] == len(steps) else 0.1

    bpy.app.timers.register(tick, first_interval=0.5, persistent=persistent)
