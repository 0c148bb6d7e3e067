"""The timeline: a splat whose handles are animated shows each frame's deformation.

Handles move by any Blender means (keyframes and F-curves, drivers, constraints, a bone of an
armature); with the splat's **Animate** switch on (it turns on by itself when a handle is
animated), every frame change shows that frame (bridge/timeline.py has the rules):

- a frame the bake cache holds for this frame's recipe is read from it (nothing solved);
- while the timeline plays or is scrubbed, a coarse solve (bridge.timeline.PLAYBACK_NODES), positions only;
- any other frame (a click on the timeline, ``frame_set``, a render job, a file opened, the end
  of playback) is solved exactly: the edit's own parameters from the rest scene through one
  :class:`arap_gs.animation.FrameSolver` per splat (the precompute kept while the edit's
  parameters and the handles' kinds, centres and radii stay), so a frame is bit for bit
  ``arap_gs.deform`` of its recipe whatever frames were shown before, and what the CLI's
  ``animate`` gives for the track the add-on writes.

The frame handler runs after Blender evaluated the frame (``frame_change_post``), reads the handles
as evaluated there (a render job's own depsgraph included) and writes the splat's data, which
Blender evaluates again before it draws or renders the frame.
"""

import os
import time

import bpy
from bpy.app.handlers import persistent

from ..bridge import timeline as bt
from ..bridge.callback_forwarding import forward
from . import ui_state
from .adapter import edit
from .adapter import handles as ah
from .adapter import splat_object as so

# The fields a frame changes (colours and opacities are the rest's: an edit never moves them).
FRAME_FIELDS = ("means", "rotations", "log_scales", "f_rest")


class FrameState:
    """What showing frames of one splat keeps: its rest scene and the rest's hash, the exact frame
    solver and the coarse one, a scene buffer to write, the bake cache and its read buffer."""

    def __init__(self, obj, recipe):
        from ..animation import FrameSolver

        self.rest = edit.rest_scene(obj)
        self.token = so.settings(obj).edit_token  # after rest_scene, which may make a new one
        self.exact = FrameSolver(self.rest, recipe)
        self.edit = self.exact.edit
        self.out = self.rest.copy()
        self._coarse = None
        self._coarse_key = None
        self._sha256 = None
        self._baked = None
        self._cache = None  # the BakeCache last read (its rows are read once)
        self.source = None  # how the frame shown now was made (bridge.timeline.BAKED, COARSE, EXACT)

    def matches(self, obj, recipe):
        from ..animation.track import edit_part

        return self.token == so.settings(obj).edit_token and edit_part(_normalised(recipe)) == self.edit

    @property
    def sha256(self):
        if self._sha256 is None:
            from ..animation import scene_sha256

            self._sha256 = scene_sha256(self.rest)
        return self._sha256

    def coarse(self, recipe, nodes, iterations):
        """The coarse Deformer (warm-started from the last frame it solved: smooth playback)."""
        from .. import Deformer
        from .live import live_recipe

        key = (nodes, iterations)
        if self._coarse is None or self._coarse_key != key:
            self._coarse = Deformer(self.rest, live_recipe(recipe, nodes, iterations))
            self._coarse_key = key
        return self._coarse

    def bake_cache(self, obj):
        """The splat's bake cache, kept while its folder stays the same (None when nothing is baked)."""
        folder = bake_folder(obj, must_exist=True)
        if folder is None:
            self._cache = None
        elif self._cache is None or self._cache.folder != os.path.abspath(folder):
            from ..animation import BakeCache

            self._cache, self._baked = BakeCache(folder), None
        return self._cache

    def apply_baked(self, cache, frame):
        """The baked frame written into ``out`` (one read buffer, made by the first frame read)."""
        if self._baked is None:
            self._baked = cache.read_frame(frame)
        cache.apply_frame(frame, self.out, self._baked)


_STATES = {}     # splat object name -> FrameState
_COARSE = set()  # splat names showing a coarse frame, to be solved exactly when playback stops
_automatic = False  # an Animate switch being set by the add-on, not the artist


def _normalised(recipe):
    import json

    from ..deformation import parse_recipe

    return json.loads(parse_recipe(recipe).to_json())


def state_for(obj, recipe):
    state = _STATES.get(obj.name)
    if state is None or not state.matches(obj, recipe):
        state = _STATES[obj.name] = FrameState(obj, recipe)
    return state


def drop(name=None):
    """Forgets the frame state of one splat (or all): the next frame builds it again."""
    if name is None:
        _STATES.clear()
        _COARSE.clear()
    else:
        _STATES.pop(name, None)
        _COARSE.discard(name)


# --- which splats follow the timeline -------------------------------------------------------------

def _facts(obj):
    ad = obj.animation_data
    return {"action": bool(ad and ad.action), "drivers": bool(ad and len(ad.drivers)),
            "nla": bool(ad and len(ad.nla_tracks)), "constraints": any(c.enabled for c in obj.constraints)}


def handle_is_animated(empty):
    """Whether the empty moves with the frame: it, or anything it is parented to, is animated."""
    chain, obj = [], empty
    while obj is not None and len(chain) < 64:
        chain.append(_facts(obj))
        obj = obj.parent
    return bt.animated(chain)


def any_handle_animated(obj):
    return any(handle_is_animated(e) for e in ah.handles_of(obj))


def animate_changed(settings):
    """The artist switched Animate: from then on the add-on leaves the switch as the artist set it."""
    if not _automatic:
        settings.animate_auto = False
    drop(settings.id_data.name)


def turn_on_when_animated(obj):
    """Animate turns on by itself the first time a handle of ``obj`` is animated (unless the artist
    switched it before). Returns whether the splat follows the timeline now."""
    global _automatic
    s = so.settings(obj)
    if s.animate:
        return True
    if not s.animate_auto or not any_handle_animated(obj):
        return False
    _automatic = True
    try:
        s.animate = True
    finally:
        _automatic = False
    return True


def animated_splats(scene):
    """The splat objects of ``scene`` that follow the timeline."""
    return [o for o in scene.objects if so.is_splat(o) and not ui_state.refining(o.name)
            and (so.settings(o).animate or so.settings(o).animate_auto) and turn_on_when_animated(o)]


class _Nesting:
    """A context that counts how deep it is entered (``active`` while inside any)."""

    def __init__(self):
        self.depth = 0

    @property
    def active(self):
        return self.depth > 0

    def __enter__(self):
        self.depth += 1
        return self

    def __exit__(self, *exc):
        self.depth -= 1
        return False


# Frame changes inside count as playback (coarse frames), as in a window that plays the timeline:
# for background-mode scripts and benchmarks, which have no window to play in.
played_back = _Nesting()
# Frame changes inside do not deform (the add-on reading the handles frame by frame).
frames_set_by_the_addon = _Nesting()


def is_playing():
    """Whether a window plays the timeline or the time cursor is being dragged (or inside ``played_back``)."""
    if played_back.active:
        return True
    wm = bpy.context.window_manager
    for window in getattr(wm, "windows", ()):
        screen = window.screen
        if screen is not None and (screen.is_animation_playing or getattr(screen, "is_scrubbing", False)):
            return True
    return False


# --- showing a frame --------------------------------------------------------------------------------

def bake_cache(obj):
    """The splat's bake cache (arap_gs.animation.BakeCache) when it has one, else None."""
    from ..animation import BakeCache

    folder = bake_folder(obj, must_exist=True)
    return BakeCache(folder) if folder else None


def bake_folder(obj, must_exist=False):
    """The folder the splat's bake lives in: the one the artist picked, else beside the .blend
    (None when the .blend is not saved, or, with ``must_exist``, when nothing is baked there)."""
    s = so.settings(obj)
    if s.bake_folder:
        folder = bpy.path.abspath(s.bake_folder)
    else:
        try:
            folder = bt.default_bake_folder(bpy.data.filepath, obj.name)
        except ValueError:
            return None
    if must_exist and not os.path.isfile(os.path.join(folder, "manifest.json")):
        return None
    return folder


_SUMMARIES = {}  # bake folder -> (folder's modification time, summary): the panel redraws often


def bake_summary(obj):
    """What the panel shows of the splat's bake: None when nothing is baked, else {"folder", "frames"
    (how many are baked), "bytes", "stale": why no frame can serve the edit now (only known once the
    timeline has shown a frame of it; [] otherwise or when none)}."""
    cache = bake_cache(obj)
    if cache is None:
        return None
    try:
        mtime = os.stat(cache.folder).st_mtime_ns
    except OSError:
        return None
    cached = _SUMMARIES.get(cache.folder)
    if cached is None or cached[0] != mtime:
        cached = _SUMMARIES[cache.folder] = (mtime, {"folder": cache.folder, "frames": len(cache.frames()),
                                                      "bytes": cache.size_bytes()})
    summary = dict(cached[1])
    state = _STATES.get(obj.name)
    summary["stale"] = _stale_reasons(cache, state) if state is not None else []
    return summary


def _stale_reasons(cache, state):
    manifest = cache.manifest or {}
    reasons = []
    if manifest.get("scene", {}).get("sha256") != state.sha256:
        reasons.append("the rest scene changed")
    if manifest.get("edit") != state.edit:
        reasons.append("the edit changed")
    return reasons


def show_frame(obj, frame, depsgraph=None, playing=False):
    """Writes frame ``frame``'s deformation into the splat; returns how it was made (bridge.timeline).

    ``depsgraph``: where the handles are evaluated (a render job's own); ``playing``: the timeline
    plays (a coarse solve will do)."""
    recipe, _warnings = edit.recipe_of(obj, depsgraph)
    state = state_for(obj, recipe)
    cache = state.bake_cache(obj)
    baked = cache is not None and cache.holds(frame, recipe, state.sha256)
    source = bt.frame_source(baked, playing)
    t0 = time.perf_counter()
    if source == bt.BAKED:
        state.apply_baked(cache, frame)
        so.write_scene(obj, state.out, FRAME_FIELDS)
    elif source == bt.COARSE:
        solver = state.coarse(recipe, bt.PLAYBACK_NODES, bt.PLAYBACK_ITERATIONS)
        solver.solve(recipe["handles"])
        solver.apply(state.out, part="positions")
        so.write_deformed_scene(obj, state.out, positions_only=True)
    else:
        state.exact.deform(recipe, out=state.out)
        so.write_scene(obj, state.out, FRAME_FIELDS)
    state.source = source
    ui_state.FRAME_SHOWN[obj.name] = (frame, source, time.perf_counter() - t0)
    if source == bt.COARSE:
        _COARSE.add(obj.name)
        _start_settle_timer()
    else:
        _COARSE.discard(obj.name)
    return source


def show_current_frame(scene, depsgraph=None, playing=False):
    for obj in animated_splats(scene):
        show_frame(obj, scene.frame_current, depsgraph, playing)


@persistent
def on_frame_change_post(scene, depsgraph=None):
    if frames_set_by_the_addon.active:
        return
    show_current_frame(scene, depsgraph, playing=is_playing())


@persistent
def on_load_post(*_args):
    """A file was opened: its animated splats show the current frame exactly."""
    drop()
    scene = bpy.context.scene
    if scene is not None and not frames_set_by_the_addon.active:
        show_current_frame(scene)


def _settle():
    """Timer: once playback and scrubbing stop, the coarse frames are solved exactly."""
    if not _COARSE:
        return None
    if is_playing():
        return 0.2
    scene = bpy.context.scene
    for name in list(_COARSE):
        obj = scene.objects.get(name) if scene is not None else None
        if obj is None or not so.is_splat(obj):
            _COARSE.discard(name)
            continue
        show_frame(obj, scene.frame_current)
    return None


_SETTLE = forward(__name__, "_settle", 0)


def _start_settle_timer():
    if not bpy.app.timers.is_registered(_SETTLE):
        bpy.app.timers.register(_SETTLE, first_interval=0.2, persistent=True)


def register():
    if on_frame_change_post not in bpy.app.handlers.frame_change_post:
        bpy.app.handlers.frame_change_post.append(on_frame_change_post)
    if on_load_post not in bpy.app.handlers.load_post:
        bpy.app.handlers.load_post.append(on_load_post)


def unregister():
    if on_frame_change_post in bpy.app.handlers.frame_change_post:
        bpy.app.handlers.frame_change_post.remove(on_frame_change_post)
    if on_load_post in bpy.app.handlers.load_post:
        bpy.app.handlers.load_post.remove(on_load_post)
    if bpy.app.timers.is_registered(_SETTLE):
        bpy.app.timers.unregister(_SETTLE)
    drop()
