"""Live drags in a real Blender window, in each shading mode (run under Xvfb):

    xvfb-run -a -s "-screen 0 1280x800x24" blender --factory-startup --enable-event-simulate \
        blend_samples/figure_and_bar.blend --python tests/blender/window_live_drag.py -- \
        --out DIR [--count 150000] [--seconds 4] [--passes 12]

(a file is opened so that no splash screen covers the view; its objects are replaced.)

A splat figure (a head on a neck, ``--count`` Gaussians, imported Y-up) gets an anchor
on the neck and a drag handle on the head, Live on. For each mode (Solid with Points,
Solid with Quality, Material Preview with Quality, Rendered) a timer moves the drag
handle on every pass of Blender's main loop, as the mouse moves it during a grab, for
``--seconds``; then the handle rests until the release has been solved and written.
Recorded per mode: the main loop's pass time while dragging, the live step's share of
it (solve and writing positions), live steps per second, release solves started while the handle was still moving,
whether the release was written after it stopped, and a screenshot taken mid-drag
(with the Live indicator). Then a real grab in the last mode (events: G, mouse moves, a click):
what the Live indicator says while moving, held still and after the click (class Grab).
Writes DIR/results.json.
"""

import os
import statistics
import sys
import time

import bpy
import numpy as np

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
from window_steps import open_sidebar_tab, run_steps, screenshot, sidebar_region, view3d  # noqa: E402

ARGS = sys.argv[sys.argv.index("--") + 1:] if "--" in sys.argv else []


def arg(name, default):
    return type(default)(ARGS[ARGS.index(name) + 1]) if name in ARGS else default


OUT, COUNT, SECONDS, PASSES = arg("--out", ""), arg("--count", 150_000), arg("--seconds", 4.0), arg("--passes", 12)
MODES = [("SOLID", False), ("SOLID", True), ("MATERIAL", True), ("RENDERED", True)]
RESULTS = {"count": COUNT, "seconds": SECONDS, "modes": []}
STEP_Z = 0.004  # m per main-loop pass: a slow, steady drag


def prepare():
    import addon_utils
    from mathutils import Vector

    from arap_gs import samples
    from arap_gs.blender import api

    assert addon_utils.enable("arap_gs", default_set=True) is not None
    for o in list(bpy.data.objects):  # the opened file's objects (the window stays)
        bpy.data.objects.remove(o)
    obj = api.new_splat_object(samples.head_on_neck(COUNT), "Figure", axis="Y_UP")
    obj.arap_gs.nodes = 3000
    api.add_handle(obj, "ANCHOR", location=tuple(obj.matrix_world @ Vector((0, 0.15, 0))), radius=0.2)
    api.add_handle(obj, "DRAG", location=tuple(obj.matrix_world @ Vector((0, 0.9, 0))), radius=0.3)
    window, area, regions = view3d()
    area.spaces.active.show_region_ui = True
    with bpy.context.temp_override(window=window, area=area, region=regions["WINDOW"]):
        bpy.ops.view3d.view_axis(type="FRONT")
        bpy.ops.view3d.view_persportho()  # back to perspective, looking at the face
        bpy.ops.view3d.view_selected()
    bpy.context.view_layer.objects.active = obj
    for o in bpy.context.view_layer.objects:
        o.select_set(False)
    obj.arap_gs.live = True


def drag_handle():
    return bpy.data.objects["Figure.drag"]


class Drag:
    """One mode's drag: moves the handle from a timer on every main-loop pass and watches live mode."""

    def __init__(self, shading, quality):
        self.shading, self.quality = shading, quality
        self.passes, self.jobs, self.live_steps, self.step_s = [], set(), 0, []
        self.start = None
        self.record = {"shading": shading, "display": "quality" if quality else "points"}

    def set_mode(self):
        _, area, _ = view3d()
        area.spaces.active.shading.type = self.shading
        bpy.data.objects["Figure"].arap_gs.display_quality = self.quality

    def begin(self):
        from arap_gs.blender import live

        live.wait_for_releases()
        self._tick = live.tick
        live.tick = self._counting_tick  # the live timer looks tick up on the module at every call
        self.start = time.monotonic()
        bpy.app.timers.register(self._move, first_interval=0.0)

    def _counting_tick(self, now=None):
        t0 = time.perf_counter()
        done = self._tick(now)
        from arap_gs.blender import live

        if done.get("Figure") == "live":
            self.live_steps += 1
            self.step_s.append(time.perf_counter() - t0)
        job = live._pending.get("Figure", {}).get("job")
        if job is not None and self.moving():
            self.jobs.add(id(job))
        return done

    def moving(self):
        """Drags for ``--seconds`` and at least ``--passes`` passes of the main loop."""
        return self.start is not None and (time.monotonic() - self.start < SECONDS or len(self.passes) <= PASSES)

    def _move(self):
        self.passes.append(time.monotonic())
        if not self.moving():
            return None
        handle = drag_handle()
        handle.location.z += STEP_Z if int(time.monotonic() - self.start) % 2 == 0 else -STEP_Z
        if len(self.passes) == PASSES // 2:
            self.record["screenshot"] = screenshot(os.path.join(OUT, f"drag_{self.shading.lower()}_"
                                                                     f"{self.record['display']}.png"))
        return 0.0

    def finished(self):
        """Waits for the release after the drag; False while it is not written yet."""
        from arap_gs.blender import live

        if self.moving():
            return False
        status = live.ui_state.LIVE_STATUS.get("Figure", {}).get("state")
        waited = time.monotonic() - self.passes[-1]
        if status != "full" and waited < 30:
            return False
        live.tick = self._tick
        gaps = np.diff(self.passes)
        self.record.update(
            pass_s=float(statistics.median(gaps)) if len(gaps) else None, live_steps=self.live_steps,
            live_step_s=float(statistics.median(self.step_s)) if self.step_s else None,
            live_steps_per_s=self.live_steps / (self.passes[-1] - self.start), releases_started_while_moving=len(self.jobs),
            released_after_s=waited, release_written=status == "full")
        RESULTS["modes"].append(self.record)
        return True


def steps_for(shading, quality):
    drag = Drag(shading, quality)
    name = f"{shading.lower()}_{'quality' if quality else 'points'}"
    return [(0.5, _named(drag.set_mode, f"show_{name}")), (2.0, _named(drag.begin, f"drag_{name}")),
            (0.5, _named(drag.finished, f"release_{name}"))]


def _named(step, name):
    def run():
        return step()
    run.__name__ = name
    return run


def sidebar_screenshot():
    RESULTS["sidebar"] = screenshot(os.path.join(OUT, "sidebar.png"))
    RESULTS["sidebar_region"] = sidebar_region()


class Grab:
    """A real grab of the drag handle (G, mouse moves, a click to confirm, simulated as events), with
    what the Live indicator says: while moving, while held still once the rest is solved, after the
    click. The last operator's panel (bottom left) then shows: the indicator must not be under it."""

    MOVES, STEP_PX, WAIT_S = 5, 8, 30

    def __init__(self):
        self.record = RESULTS.setdefault("grab", {"moving": []})
        self.started = {}
        self.moves = 0
        self._pass_timer = self._move  # one bound method, so that the timer can be looked up

    def text(self):
        from arap_gs.blender import live

        return live.status_text("Figure")

    def waited(self, what):
        self.started.setdefault(what, time.monotonic())
        if time.monotonic() - self.started[what] > self.WAIT_S:
            raise RuntimeError(f"waited {self.WAIT_S} s for {what}; the indicator says {self.text()!r}")
        return False

    def start(self):
        from arap_gs.blender import live

        live.wait_for_releases()
        window, area, regions = view3d()
        for o in bpy.context.view_layer.objects:
            o.select_set(o.name == "Figure.drag")
        bpy.context.view_layer.objects.active = drag_handle()
        region = regions["WINDOW"]
        self.x, self.y = region.x + region.width // 2, region.y + region.height // 2
        window.event_simulate(type="MOUSEMOVE", value="NOTHING", x=self.x, y=self.y)
        self.record["before_grab"] = list(drag_handle().location)
        self.grab_started = time.monotonic()
        with bpy.context.temp_override(window=window, area=area, region=regions["WINDOW"]):
            bpy.ops.ed.undo_push(message="before the grab")  # the timer's drags above pushed none
        window.event_simulate(type="G", value="PRESS", x=self.x, y=self.y)
        window.event_simulate(type="G", value="RELEASE", x=self.x, y=self.y)
        self.moves = 0

    def _move(self):
        """One mouse move per pass of the main loop (a timer of 0 s runs once per pass), as a hand
        moves it; the indicator is read before each."""
        from arap_gs.blender import live

        moved = live.last_move("Figure")
        if self.moves and moved is not None and moved > self.grab_started:
            self.record["moving"].append(self.text())  # once live mode has seen the grab move the handle
        if self.moves == self.MOVES:
            return None
        self.moves += 1
        self.x += self.STEP_PX
        bpy.context.window_manager.windows[0].event_simulate(type="MOUSEMOVE", value="NOTHING", x=self.x, y=self.y)
        return 0.0

    def moving(self):
        if self.moves == 0 and not bpy.app.timers.is_registered(self._pass_timer):
            bpy.app.timers.register(self._pass_timer, first_interval=0.0)
        return self.moves == self.MOVES and not bpy.app.timers.is_registered(self._pass_timer)

    def held_still(self):
        """The handle rests, still held: once the rest is solved in full and the drag's rhythm says it
        rests (live_status.FOLLOW_CYCLES), what the indicator says."""
        from arap_gs.blender import live

        state = live.ui_state.LIVE_STATUS.get("Figure", {}).get("state")
        if state != "full" or self.text().startswith("following"):
            return self.waited("the rest to be solved")
        self.record["held_still"], self.record["held_state"] = self.text(), state
        return True

    def held_screenshot(self):
        """A pass later, when the window shows that text."""
        self.record["held_screenshot"] = screenshot(os.path.join(OUT, "grab_held.png"))

    def confirm(self):
        window = bpy.context.window_manager.windows[0]
        window.event_simulate(type="LEFTMOUSE", value="PRESS", x=self.x, y=self.y)
        window.event_simulate(type="LEFTMOUSE", value="RELEASE", x=self.x, y=self.y)

    def released(self):
        if self.text() != "up to date":
            return self.waited("the indicator to say up to date")
        self.record["released"] = self.text()
        _, area, regions = view3d()
        view = regions["WINDOW"]
        self.record["view_region"] = [view.x, view.y, view.width, view.height]
        hud = regions.get("HUD")
        self.record["hud_region"] = [hud.x, hud.y, hud.width, hud.height] if hud is not None and hud.width > 1 else None
        self.record["released_screenshot"] = screenshot(os.path.join(OUT, "grab_released.png"))
        self.record["after_grab"] = list(drag_handle().location)
        return True

    def undo(self):
        """Ctrl-Z through the window (the add-on's event watcher runs meanwhile): the grab is undone."""
        x, y = self.x, self.y
        window = bpy.context.window_manager.windows[0]
        window.event_simulate(type="Z", value="PRESS", x=x, y=y, ctrl=True)
        window.event_simulate(type="Z", value="RELEASE", x=x, y=y, ctrl=True)

    def undone(self):
        self.record["after_undo"] = list(drag_handle().location)

    def steps(self):
        return [(0.5, _named(self.start, "grab_start")), (0.3, _named(self.moving, "grab_moves")),
                (0.2, _named(self.held_still, "grab_held_still")),
                (0.5, _named(self.held_screenshot, "grab_held_screenshot")), (0.2, _named(self.confirm, "grab_confirm")),
                (0.2, _named(self.released, "grab_released")), (0.2, _named(self.undo, "grab_undo")),
                (0.5, _named(self.undone, "grab_undone"))]


STEPS = [(1.0, prepare), (1.0, open_sidebar_tab)]
for shading, quality in MODES:
    STEPS += steps_for(shading, quality)
STEPS.append((1.0, sidebar_screenshot))
STEPS += Grab().steps()
run_steps(STEPS, RESULTS, OUT)
