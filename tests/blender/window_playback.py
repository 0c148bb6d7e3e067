"""Playing an animated splat in a real Blender window (run under Xvfb by tests/test_blender.py):

    xvfb-run -a -s "-screen 0 1280x800x24" blender --factory-startup --enable-event-simulate \
        blend_samples/figure_nod.blend --python tests/blender/window_playback.py -- --out DIR

The nodding Figure's timeline is played (screen.animation_play, as the Play button does): every frame
shown while it plays must be coarse, and frames must advance; playback is stopped where it is, and the
frame must then become exact by itself (the settle timer), equal bit for bit to arap_gs.deform of that
frame's recipe. Then Bake Animation runs as the button runs it (modal, a worker thread: the window keeps
drawing meanwhile), and playing again must show baked frames only. Screenshots of the view with the
Animation panel while it plays and after the bake. Writes DIR/results.json.
"""

import os
import sys
import time

import bpy
import numpy as np

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
from window_steps import enable_addon, in_view, open_sidebar_tab, run_steps, screenshot, view3d  # noqa: E402

ARGS = sys.argv[sys.argv.index("--") + 1:] if "--" in sys.argv else []
OUT = ARGS[ARGS.index("--out") + 1]
RESULTS = {"steps": []}
SEEN = []  # (frame, how it was shown) after each frame change
FIELDS = ("means", "rotations", "log_scales", "f_rest")


def record(scene, depsgraph=None):
    from arap_gs.blender.ui_state import FRAME_SHOWN

    shown = FRAME_SHOWN.get("Figure")
    if shown is not None and shown[0] == scene.frame_current:
        SEEN.append((scene.frame_current, shown[1], time.monotonic(), shown[2]))


def setup():
    enable_addon()
    bpy.data.objects["Figure"].arap_gs.bake_folder = os.path.join(OUT, "bake")
    bpy.app.handlers.frame_change_post.append(record)  # after the add-on's own handler
    scene = bpy.context.scene
    scene.sync_mode = "NONE"  # play every frame: each one is shown, none skipped
    bpy.context.view_layer.objects.active = bpy.data.objects["Figure"]
    bpy.data.objects["Figure"].select_set(True)
    window, area, regions = view3d()
    area.spaces[0].show_region_ui = True
    area.spaces[0].shading.type = "SOLID"
    with bpy.context.temp_override(window=window, area=area, region=regions["WINDOW"]):
        bpy.ops.view3d.view_selected()
    return True


def sidebar_tab():
    open_sidebar_tab()
    return True


def scroll_to_animation_panel():
    """The wheel over the sidebar scrolls it down to the Animation panel (below Deform)."""
    window, area, regions = view3d()
    ui = regions["UI"]
    x, y = ui.x + ui.width // 2, ui.y + ui.height // 2
    for _ in range(24):
        window.event_simulate(type="WHEELDOWNMOUSE", value="PRESS", x=x, y=y)
    return True


def open_animation_panel():
    from arap_gs.blender.panels import ARAPGS_PT_animation

    ARAPGS_PT_animation.bl_options = set()  # drawn open (it is closed by default)
    bpy.utils.unregister_class(ARAPGS_PT_animation)
    bpy.utils.register_class(ARAPGS_PT_animation)
    return True


def play():
    SEEN.clear()
    RESULTS.setdefault("play_started", time.monotonic())
    window, area, regions = view3d()
    with bpy.context.temp_override(window=window, area=area, region=regions["WINDOW"]):
        assert bpy.ops.screen.animation_play() == {"FINISHED"}
    return True


def until_frames(count):
    def wait():
        return len({s[0] for s in SEEN}) >= count or None
    wait.__name__ = f"until_{count}_frames"
    return lambda: wait() or False


def shot_playing():
    RESULTS["playing_screenshot"] = screenshot(os.path.join(OUT, "playing.png"))
    return True


def stop():
    window, area, regions = view3d()
    with bpy.context.temp_override(window=window, area=area, region=regions["WINDOW"]):
        bpy.ops.screen.animation_cancel(restore_frame=False)
    RESULTS["first_playback"] = playback_summary()
    RESULTS["stopped_at"] = bpy.context.scene.frame_current
    RESULTS["stopped_time"] = time.monotonic()
    return True


def playback_summary():
    """Frames shown, how, the rate the window reached and the frame handler's own median seconds."""
    return {"frames": [s[0] for s in SEEN], "sources": sorted({s[1] for s in SEEN}),
            "frames_per_s": frames_per_second(SEEN), "handler_median_s": float(np.median([s[3] for s in SEEN]))}


def frames_per_second(seen):
    if len(seen) < 2:
        return None
    return (len(seen) - 1) / (seen[-1][2] - seen[0][2])


def exact_after_stop():
    """Waits until the settle timer solved the frame playback stopped at exactly."""
    from arap_gs.blender.ui_state import FRAME_SHOWN

    frame, source, _ = FRAME_SHOWN["Figure"]
    if source != "EXACT":
        return False
    RESULTS["exact_after_s"] = time.monotonic() - RESULTS["stopped_time"]
    RESULTS["exact_frame"] = frame
    import arap_gs
    from arap_gs.blender import api
    from arap_gs.blender.adapter import edit
    from arap_gs.blender.adapter import splat_object as so

    obj = bpy.data.objects["Figure"]
    got = so.scene_from_object(obj, rest=False, keep_layout=False)
    reference, _ = arap_gs.deform(edit.rest_scene(obj), api.frame_recipes(obj, [frame])[frame])
    RESULTS["exact_equals_deform"] = all(np.array_equal(getattr(got, k), getattr(reference, k)) for k in FIELDS)
    return True


def bake_then_escape():
    """Bake Animation started as the button starts it, then Esc pressed at once: it stops after the
    frame it is solving, keeps the finished frames whole, and leaves no temporary file. The frame range
    is made long (240 frames) so that Esc reaches the bake while it runs."""
    bpy.context.scene.frame_end = 240
    assert in_view(lambda: bpy.ops.arap_gs.bake("INVOKE_DEFAULT"), "Figure") == {"RUNNING_MODAL"}
    window = view3d()[0]
    window.event_simulate(type="ESC", value="PRESS")
    return True


def bake_cancelled():
    from arap_gs.blender.ui_state import BAKE_STATES

    state = BAKE_STATES.get("Figure", {})
    if state.get("state") == "running":
        return False
    folder = os.path.join(OUT, "bake")
    RESULTS["cancelled_bake"] = {"state": state.get("state"), "done": state.get("done"),
                                 "total": state.get("total"),
                                 "files": sorted(os.listdir(folder)) if os.path.isdir(folder) else []}
    return True


def bake():
    bpy.context.scene.frame_end = 24
    assert in_view(lambda: bpy.ops.arap_gs.bake("INVOKE_DEFAULT"), "Figure") == {"RUNNING_MODAL"}
    from arap_gs.blender.ui_state import BAKE_STATES

    RESULTS["resumed_bake_total"] = BAKE_STATES["Figure"]["total"]
    RESULTS["bake_started"] = time.monotonic()
    RESULTS["redraws_while_baking"] = 0
    return True


def bake_finished():
    from arap_gs.blender.ui_state import BAKE_STATES

    state = BAKE_STATES.get("Figure", {}).get("state")
    RESULTS["redraws_while_baking"] += 1  # this step runs between redraws of the window: it stays live
    if state == "running":
        return False
    RESULTS["bake_state"] = state
    RESULTS["bake_s"] = time.monotonic() - RESULTS["bake_started"]
    from arap_gs.blender import timeline

    RESULTS["bake_summary"] = timeline.bake_summary(bpy.data.objects["Figure"])
    return True


def shot_baked():
    RESULTS["baked_screenshot"] = screenshot(os.path.join(OUT, "baked.png"))
    return True


def stop_second():
    window, area, regions = view3d()
    with bpy.context.temp_override(window=window, area=area, region=regions["WINDOW"]):
        bpy.ops.screen.animation_cancel(restore_frame=False)
    RESULTS["baked_playback"] = playback_summary()
    from arap_gs.blender import api

    api.free_bake(bpy.data.objects["Figure"])
    return True


run_steps([(0.5, setup), (0.2, open_animation_panel), (0.3, sidebar_tab),
           (0.3, scroll_to_animation_panel), (0.5, play), (0.0, until_frames(12)), (0.0, shot_playing),
           (0.0, stop), (0.0, exact_after_stop),
           (0.2, bake_then_escape), (0.0, bake_cancelled), (0.2, bake), (0.0, bake_finished), (0.3, play),
           (0.0, until_frames(12)), (0.0, shot_baked), (0.0, stop_second)], RESULTS, OUT)
