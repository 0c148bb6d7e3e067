"""A session in a real Blender window (run under Xvfb by tests/test_blender.py):

    xvfb-run -a -s "-screen 0 1280x800x24" blender --factory-startup --enable-event-simulate \
        SAMPLE.blend --python tests/blender/window_session.py -- --out DIR [--module-path DIR]

Opens the ARAP-GS sidebar tab on the sample (Ctrl+Wheel over the sidebar, as a user
switches tabs), takes a screenshot, runs Deform and then Undo (Ctrl-Z) through the
window's undo stack, starts Refine (modal, worker thread) and presses Esc, runs it again
to the end, renders with F12 (the threaded render job) and saves the result.
Writes DIR/results.json; steps run from a timer because the window must be drawn first.
"""

import os
import sys
import time

import bpy
import numpy as np

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import window_file_browser  # noqa: E402
from window_steps import open_sidebar_tab, run_steps, screenshot, sidebar_region, view3d  # noqa: E402

ARGS = sys.argv[sys.argv.index("--") + 1:] if "--" in sys.argv else []
OUT = ARGS[ARGS.index("--out") + 1]
if "--module-path" in ARGS:
    sys.path.insert(0, ARGS[ARGS.index("--module-path") + 1])
RESULTS = {"steps": []}


def positions(name):
    mesh = bpy.data.objects[name].data
    co = np.empty(3 * len(mesh.vertices), dtype=np.float32)
    mesh.vertices.foreach_get("co", co)
    return co


def prepare_view():
    import addon_utils

    assert addon_utils.enable("arap_gs", default_set=True) is not None
    window, area, regions = view3d()
    space = area.spaces.active
    space.show_region_ui = True
    space.shading.type = "RENDERED"  # the splat engine draws the native renderer in the view
    for name in ("Figure", "Bar"):
        bpy.data.objects[name].arap_gs.display_quality = True
    figure = bpy.data.objects["Figure"]
    for obj in bpy.context.view_layer.objects:
        obj.select_set(obj.name in ("Figure", "Bar"))
    bpy.context.view_layer.objects.active = figure
    with bpy.context.temp_override(window=window, area=area, region=regions["WINDOW"]):
        bpy.ops.view3d.view_selected()
    for obj in bpy.context.view_layer.objects:
        obj.select_set(False)  # active but unselected: no selection outline over the splats


def sidebar_screenshot():
    RESULTS["screenshot"] = screenshot(os.path.join(OUT, "sidebar.png"))
    RESULTS["sidebar_region"] = sidebar_region()


def front_orthographic_view():
    """Numpad 1: the Front view, orthographic (auto perspective), in Rendered shading."""
    window, area, regions = view3d()
    with bpy.context.temp_override(window=window, area=area, region=regions["WINDOW"]):
        bpy.ops.view3d.view_axis(type="FRONT")


def ortho_screenshot():
    window, area, regions = view3d()
    RESULTS["ortho_screenshot"] = screenshot(os.path.join(OUT, "ortho_front.png"))
    RESULTS["ortho_is_perspective"] = bool(area.spaces.active.region_3d.is_perspective)
    RESULTS["view_region"] = [regions["WINDOW"].x, regions["WINDOW"].y, regions["WINDOW"].width,
                              regions["WINDOW"].height]
    with bpy.context.temp_override(window=window, area=area, region=regions["WINDOW"]):
        bpy.ops.view3d.view_persportho()  # back to perspective for the steps that follow


def hide_splats():
    for name in ("Figure", "Bar"):
        bpy.data.objects[name].hide_set(True)


def nothing_to_draw_screenshot():
    """Rendered shading with no visible splat: the view says why it is empty."""
    RESULTS["nothing_screenshot"] = screenshot(os.path.join(OUT, "nothing_to_draw.png"))
    for name in ("Figure", "Bar"):
        bpy.data.objects[name].hide_set(False)


def deform_and_undo():
    window, area, regions = view3d()
    rest = positions("Figure")
    drag = bpy.data.objects["Figure.drag"]
    drag.location.z += 0.15
    bpy.context.view_layer.objects.active = bpy.data.objects["Figure"]
    with bpy.context.temp_override(window=window, area=area, region=regions["WINDOW"]):
        bpy.ops.ed.undo_push(message="move handle")  # what the transform tool pushes
        # undo=True: push an undo step as a click on the button does (script calls do not by default).
        assert bpy.ops.arap_gs.deform("EXEC_DEFAULT", True) == {"FINISHED"}
        deformed = positions("Figure")
        bpy.ops.ed.undo()
    undone = positions("Figure")
    RESULTS["deform_moved"] = float(np.abs(deformed - rest).max())
    RESULTS["undo_max_difference"] = float(np.abs(undone - rest).max())
    RESULTS["undo_handle_z"] = float(bpy.data.objects["Figure.drag"].location.z)


def f_dc(name):
    mesh = bpy.data.objects[name].data
    values = np.empty(len(mesh.vertices), dtype=np.float32)
    mesh.attributes["f_dc_0"].data.foreach_get("value", values)
    return values


def start_refine_then_escape():
    """Deform, start Refine (modal, worker thread), then press Esc while it runs."""
    window, area, regions = view3d()
    prefs = bpy.context.preferences.addons["arap_gs"].preferences
    prefs.prior, prefs.refine_iterations, prefs.refine_size, prefs.refine_orbit = "none", 3000, 64, 4
    bpy.context.view_layer.objects.active = bpy.data.objects["Figure"]
    with bpy.context.temp_override(window=window, area=area, region=regions["WINDOW"]):
        assert bpy.ops.arap_gs.deform() == {"FINISHED"}
        RESULTS["f_dc_before_refine"] = float(f_dc("Figure").sum())
        RESULTS["refine_invoke"] = list(bpy.ops.arap_gs.refine("INVOKE_DEFAULT", cameras="ORBIT"))


def refine_progress_screenshot():
    """While Refine runs: the status bar's progress bar and status line, and the sidebar's bar, once
    the status bar has drawn some progress."""
    from arap_gs.blender.refine_progress import BAR_UNITS, LAST_DRAWN
    from arap_gs.blender.ui_state import REFINE_PROGRESS

    from arap_gs.blender.ui_state import REFINE_STATES

    drawn = LAST_DRAWN.get("Figure", 0.0)
    if drawn < 0.05:
        if time.monotonic() - RESULTS.setdefault("refine_wait", time.monotonic()) > 60:
            raise RuntimeError(f"no progress drawn in 60 s: {LAST_DRAWN}, {REFINE_PROGRESS}, {REFINE_STATES}")
        return False  # the renders and the first iterations first
    window = bpy.context.window_manager.windows[0]
    bottom = min(a.y for a in window.screen.areas)  # the status bar (a global area) lies below the screen's
    RESULTS["refine_progress"] = {"drawn_fraction": drawn, "status": REFINE_PROGRESS["Figure"][1],
                                  "bar_px": BAR_UNITS * 20 * bpy.context.preferences.system.ui_scale,
                                  "status_bar": [0, 0, window.width, bottom], "sidebar": sidebar_region(),
                                  "screenshot": screenshot(os.path.join(OUT, "refine_progress.png"))}
    return True


def press_escape():
    window, area, regions = view3d()
    from arap_gs.blender.ui_state import REFINE_STATES as STATES

    RESULTS["state_before_escape"] = STATES.get("Figure")
    window.event_simulate(type="ESC", value="PRESS")


def check_escape_restored():
    from arap_gs.blender.ui_state import REFINE_STATES as STATES

    RESULTS["state_after_escape"] = STATES.get("Figure")
    RESULTS["f_dc_after_escape"] = float(f_dc("Figure").sum())


def start_refine_to_the_end():
    window, area, regions = view3d()
    bpy.context.preferences.addons["arap_gs"].preferences.refine_iterations = 6
    with bpy.context.temp_override(window=window, area=area, region=regions["WINDOW"]):
        RESULTS["refine_invoke_2"] = list(bpy.ops.arap_gs.refine("INVOKE_DEFAULT", cameras="ORBIT"))
    RESULTS["refine_started"] = time.monotonic()


def wait_refined():
    changed = float(f_dc("Figure").sum()) != RESULTS["f_dc_before_refine"]
    if not changed and time.monotonic() - RESULTS["refine_started"] < 90:
        return False
    from arap_gs.blender.ui_state import REFINE_STATES as STATES

    RESULTS["f_dc_after_refine"] = float(f_dc("Figure").sum())
    RESULTS["state_after_refine"] = STATES.get("Figure")
    return True


def refine_with_a_missing_model():
    """Refine with a prior whose model no folder holds: refused at once, a short line in the status
    bar and the whole message, in lines, in Blender's report popup."""
    window, area, regions = view3d()
    prefs = bpy.context.preferences.addons["arap_gs"].preferences
    empty = os.path.join(OUT, "no_models")
    os.makedirs(empty, exist_ok=True)
    prefs.prior, prefs.model_cache = "esrgan:medium", empty
    x, y = regions["WINDOW"].x + 300, regions["WINDOW"].y + 300
    window.event_simulate(type="MOUSEMOVE", value="NOTHING", x=x, y=y)
    with bpy.context.temp_override(window=window, area=area, region=regions["WINDOW"]):
        try:  # an operator called from Python raises its error reports
            bpy.ops.arap_gs.refine("INVOKE_DEFAULT", cameras="ORBIT")
            RESULTS["missing_model_reports"] = None
        except RuntimeError as exc:
            RESULTS["missing_model_reports"] = str(exc)


def refine_by_a_key_with_a_missing_model():
    """The same through the event system (a key mapped to Refine, as a click on the button is): its
    reports go to the window, whose status bar shows the last one."""
    window, area, regions = view3d()
    window.event_simulate(type="ESC", value="PRESS", x=300, y=300)  # closes the first popup
    window.event_simulate(type="ESC", value="RELEASE", x=300, y=300)
    keymap = bpy.context.window_manager.keyconfigs.addon.keymaps.new("3D View", space_type="VIEW_3D")
    item = keymap.keymap_items.new("arap_gs.refine", "F5", "PRESS", ctrl=True, shift=True)
    item.properties.cameras = "ORBIT"
    x, y = regions["WINDOW"].x + 300, regions["WINDOW"].y + 300
    window.event_simulate(type="F5", value="PRESS", x=x, y=y, ctrl=True, shift=True)
    window.event_simulate(type="F5", value="RELEASE", x=x, y=y, ctrl=True, shift=True)


def missing_model_screenshot():
    """Blender's report popup with the whole message in lines."""
    RESULTS["missing_model_screenshot"] = screenshot(os.path.join(OUT, "missing_model.png"))
    prefs = bpy.context.preferences.addons["arap_gs"].preferences
    prefs.property_unset("prior")
    prefs.property_unset("model_cache")
    window = bpy.context.window_manager.windows[0]
    window.event_simulate(type="ESC", value="PRESS", x=300, y=300)  # closes the popup
    window.event_simulate(type="ESC", value="RELEASE", x=300, y=300)


def start_f12():
    window, area, regions = view3d()
    bpy.context.scene.render.resolution_percentage = 50
    with bpy.context.temp_override(window=window, area=area, region=regions["WINDOW"]):
        RESULTS["f12_invoke"] = list(bpy.ops.render.render("INVOKE_DEFAULT"))


def finish_f12():
    if bpy.app.is_job_running("RENDER"):
        return False
    path = os.path.join(OUT, "f12.png")
    bpy.data.images["Render Result"].save_render(filepath=path)
    RESULTS["f12"] = path
    return True


STEPS = [(1.0, prepare_view), (1.0, open_sidebar_tab), (8.0, sidebar_screenshot), (0.5, front_orthographic_view),
         (4.0, ortho_screenshot), (0.5, hide_splats), (2.0, nothing_to_draw_screenshot), (2.0, deform_and_undo),
         (0.5, start_refine_then_escape), (0.5, refine_progress_screenshot), (0.2, press_escape),
         (1.0, check_escape_restored), (0.5, start_refine_to_the_end), (0.5, wait_refined),
         (0.2, refine_with_a_missing_model), (0.3, refine_by_a_key_with_a_missing_model),
         (0.8, missing_model_screenshot), (0.5, start_f12),
         (0.5, finish_f12)] + window_file_browser.make_steps(RESULTS, OUT)


run_steps(STEPS, RESULTS, OUT)
