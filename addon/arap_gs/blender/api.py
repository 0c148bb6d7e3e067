"""Scripting API of the Blender add-on, for ``blender -b --python script.py``.

Every operator of the add-on calls one of these functions, so a script does
exactly what the buttons do (see docs/blender.md for a complete example)::

    from arap_gs.blender import api        # bl_ext.user_default.arap_gs.blender on 4.2+ extensions
    obj = api.import_ply("scene.ply", axis="Y_DOWN")
    api.export_ply(obj, "out.ply")

Lengths and positions given to these functions are in Blender world space
unless a name says otherwise; handles and recipes are converted to the splat
object's local frame (the file's axes), where the engine works.
Errors are ValueError (bad input, with what to do) or OSError (files).
"""

import dataclasses
import os

import numpy as np

from ..bridge.format_names import splat_name
from ..bridge.settings import ExportSettings, ImportSettings
from .adapter import splat_object as so

IDENTITY_TOLERANCE = 1e-6


def _context():
    import bpy

    return bpy.context


# --- import / export -------------------------------------------------------------------------


def import_splats(filepath, settings=None, collection=None, **options):
    """Imports a splat scene as a splat object, links it and makes it active.

    Any format :func:`arap_gs.load_splats` reads: PLY, compressed PLY, .splat, SPZ, SOG
    (a ``.sog`` zip, a folder, or its ``meta.json``). In Blender 5.3+ the object is
    Blender's own splat point cloud; below, a mesh with the add-on's display.

    ``options`` are :class:`arap_gs.bridge.settings.ImportSettings` fields
    (axis, quality, drop_nonfinite, standard_view, lod_level, splat_engine). Returns the object.
    """
    from ..scene import load_splats

    settings = settings or ImportSettings(filepath=os.fspath(filepath), **options)
    context = _context()
    scene = load_splats(settings.filepath, drop_nonfinite=settings.drop_nonfinite,
                        lod_level=None if settings.lod_level < 0 else settings.lod_level)
    name = splat_name(settings.filepath, settings.lod_level)
    collection = collection or context.collection or context.scene.collection
    obj = so.create_splat_object(scene, name, collection, source_path=os.path.abspath(settings.filepath),
                                 axis=settings.axis, quality=settings.quality)
    if settings.standard_view:
        context.scene.view_settings.view_transform = "Standard"
    if settings.splat_engine:
        use_splat_engine_if_alone(context.scene, obj)
    _make_active(context, obj)
    return obj


def use_splat_engine_if_alone(scene, obj):
    """Sets the scene's render engine to Gaussian Splat when it is EEVEE or Workbench and nothing but
    splats would render (bridge/scene_engine.py says why); returns whether it did."""
    from ..bridge.scene_engine import engine_after_import, renders_geometry

    others = sum(renders_geometry(o.type, o.hide_render, so.is_splat(o)) for o in scene.objects if o != obj)
    engine = engine_after_import(scene.render.engine, others, so.is_native(obj))
    if engine is None:
        return False
    scene.render.engine = engine
    return True


# The 3DGS PLY importer's name, kept for scripts written before the other formats.
import_ply = import_splats


def new_splat_object(scene, name="Splat", axis="NONE", quality=False, collection=None):
    """A splat object holding ``scene`` (an arap_gs.Scene made in memory); linked and active."""
    context = _context()
    collection = collection or context.collection or context.scene.collection
    obj = so.create_splat_object(scene, name, collection, axis=axis, quality=quality)
    _make_active(context, obj)
    return obj


def _make_active(context, obj):
    for other in context.view_layer.objects:
        other.select_set(False)
    obj.select_set(True)
    context.view_layer.objects.active = obj


def export_scene(obj, apply_transform=True, keep_layout=True):
    """The arap_gs.Scene that export writes: current state, transform baked when asked."""
    scene = so.scene_from_object(obj, rest=False, keep_layout=keep_layout)
    if not apply_transform:
        return scene
    matrix = so.data_transform(obj)
    if np.allclose(matrix, np.eye(4), atol=IDENTITY_TOLERANCE):
        return scene
    from .. import transform_scene

    return transform_scene(scene, matrix)


def export_splats(obj, filepath, settings=None, **options):
    """Writes a splat object in the format its file name asks for, or ``file_format``
    (temporary file renamed into place).

    ``options`` are :class:`arap_gs.bridge.settings.ExportSettings` fields (apply_transform,
    layout, ascii, overwrite_source, file_format, sh_degree, spz_version, gltf_compression). Refuses to write
    over the object's own source file unless ``overwrite_source``. Returns the path written.
    """
    from ..scene import save_splats

    settings = settings or ExportSettings(filepath=os.fspath(filepath), **options)
    so.record(obj)  # a clear error for objects that are not splats
    check_not_source(obj, settings)
    scene = export_scene(obj, settings.apply_transform, keep_layout=settings.layout == "SOURCE")
    save_splats(scene, settings.filepath, format=settings.file_format or None,
                sh_degree=None if settings.sh_degree < 0 else settings.sh_degree, ascii=settings.ascii,
                keep_source_layout=settings.layout == "SOURCE", spz_version=settings.spz_version,
                gltf_compression=settings.gltf_compression)
    return settings.filepath


# The 3DGS PLY exporter's name, kept for scripts written before the other formats.
export_ply = export_splats


def check_not_source(obj, settings):
    source = so.settings(obj).source_path
    if settings.overwrite_source or not source or not os.path.exists(settings.filepath):
        return
    if os.path.samefile(settings.filepath, source):
        raise ValueError(f"{settings.filepath} is the file {obj.name!r} was imported from; choose another "
                         "name or enable 'Overwrite Source' to replace it")


# --- handles ---------------------------------------------------------------------------------

PLACEMENTS = ("CURSOR", "SELECTED", "NEAREST")
DEFAULT_RADIUS_FRACTION = 0.15


def _splat(obj):
    """The splat object itself, or the splat a handle belongs to."""
    from .adapter import handles as ah

    if obj is not None and getattr(obj, "arap_gs_handle", None) is not None and obj.arap_gs_handle.is_handle:
        obj = ah.handle_settings(obj).splat
    so.record(obj)
    return obj


def default_radius(splat):
    from .adapter import handles as ah
    from .preferences import preferences

    prefs = preferences()
    fraction = prefs.handle_radius if prefs is not None else DEFAULT_RADIUS_FRACTION
    return fraction * ah.splat_extent(splat)


def handle_placement(splat, at="CURSOR", location=None):
    """(local position (3,), radius or None) of a new handle, in the splat's frame.

    at: CURSOR (the 3D cursor), SELECTED (the centroid of the vertices selected
    in edit mode; the radius then covers them), NEAREST (the Gaussian nearest
    to the 3D cursor); ``location`` (world, 3 floats) overrides the cursor.
    """
    from .adapter import handles as ah

    if at not in PLACEMENTS:
        raise ValueError(f"at: expected one of {', '.join(PLACEMENTS)}, got {at!r}")
    cursor = location if location is not None else _context().scene.cursor.location
    local_cursor = ah.to_local_point(splat, tuple(cursor))
    if at == "CURSOR":
        return local_cursor, None
    if at == "NEAREST":
        return ah.nearest_gaussian(splat, local_cursor), None
    points = ah.selected_points(splat)
    if len(points) == 0:
        raise ValueError(f"no Gaussians of {splat.name!r} are selected: select some in Edit Mode first")
    center = points.mean(axis=0)
    spread = float(np.sqrt(((points - center) ** 2).sum(axis=1)).max())
    return center, (1.05 * spread if spread > 0 else None)


def add_handle(splat, kind="DRAG", at="CURSOR", radius=None, location=None):
    """Adds a handle empty (kind DRAG or ANCHOR) to a splat object; returns it.

    ``radius`` is in the splat's local frame (default: the selection's spread
    for SELECTED, else the preference's fraction of the splat's size).
    """
    from .adapter import handles as ah

    splat = _splat(splat)
    position, suggested = handle_placement(splat, at, location)
    radius = radius or suggested or default_radius(splat)
    return ah.create_handle(splat, kind, position, radius)


def handles(splat):
    from .adapter import handles as ah

    return ah.handles_of(_splat(splat))


def handles_to_rest(splat):
    """Moves every handle back to its rest pose (the edit then does nothing)."""
    from .adapter import handles as ah

    for empty in ah.handles_of(_splat(splat)):
        ah.move_to_rest(empty)


# --- the edit --------------------------------------------------------------------------------


def recipe(splat):
    """The edit as the engine's recipe (dict; lengths in the splat's local frame)."""
    from .adapter import edit

    return edit.recipe_of(_splat(splat))[0]


def write_recipe(splat, filepath):
    """Writes the edit as a JSON recipe (``python3 -m arap_gs deform`` reads it)."""
    import json

    text = json.dumps(recipe(splat), indent=2)
    temporary = os.fspath(filepath) + ".tmp"
    with open(temporary, "w", encoding="utf-8") as f:
        f.write(text + "\n")
    os.replace(temporary, filepath)
    return filepath


def _editable(splat):
    """The splat, or ValueError when a Refine of it runs (its result would overwrite the edit)."""
    from .ui_state import refusal_while_refining

    refusal = refusal_while_refining(splat.name)
    if refusal is not None:
        raise ValueError(refusal)
    return splat


def deform(splat, progress=None):
    """Deforms the splat from its rest state by its handles; returns a summary dict.

    ``progress(stage, fraction)`` is called as the engine works; returning True
    cancels (arap_gs.Cancelled; the object is then unchanged).
    """
    from .adapter import edit

    return edit.deform(_editable(_splat(splat)), progress)[0]


def reset(splat, handles=False):
    """Restores the splat's rest state. The handles stay where they are (Deform applies them again),
    or, with ``handles``, go back to their rest poses too: the edit is undone completely. Returns
    whether the splat was edited."""
    from . import live
    from .adapter import edit

    splat = _editable(_splat(splat))
    if handles:
        handles_to_rest(splat)
        _context().view_layer.update()  # the handles' moves reach live mode's handler now, not later
    live.drop(splat.name)
    live.forget_moves(splat.name)  # a live splat must not follow the handles' way back to rest
    return edit.reset(splat)


def live_update(splat, full=True):
    """One live-mode update from the handles' current poses (what the timer does)."""
    from . import live

    return live.live_step(_editable(_splat(splat)), full=full)


# --- refinement ------------------------------------------------------------------------------

REFINE_DEFAULTS = {"prior": "esrgan", "size": 256, "orbit": 24}


def refine_settings(splat, cameras="ORBIT", dataset=None, images=None, prior=None, model_cache=None,
                    iterations=None, size=None, orbit=None, seed=0):
    """The arguments of arap_gs.refine for a splat object (read on the main thread).

    cameras: ORBIT (automatic cameras around the edit), SCENE (the scene's camera
    objects) or DATASET (``dataset``: a COLMAP / transforms.json / cameras.json path,
    with ``images`` the folder of its photos). prior, model_cache, iterations,
    size, orbit default to the add-on preferences.
    """
    from . import live
    from .adapter import refine_inputs as ri
    from .preferences import preferences

    splat = _editable(_splat(splat))
    prefs = preferences()
    prior = prior or (prefs.prior_spec() if prefs is not None else REFINE_DEFAULTS["prior"])
    model_cache = prior_model_cache(prior, model_cache or (prefs.model_cache if prefs is not None else None))
    size = size or (prefs.refine_size if prefs is not None else REFINE_DEFAULTS["size"])
    orbit = orbit or (prefs.refine_orbit if prefs is not None else REFINE_DEFAULTS["orbit"])
    if iterations is None and prefs is not None and prefs.refine_iterations > 0:
        iterations = prefs.refine_iterations
    if cameras not in ri.CAMERA_SOURCES:
        raise ValueError(f"cameras: expected one of {', '.join(ri.CAMERA_SOURCES)}, got {cameras!r}")
    live.finish_release(splat)
    deformed, original = ri.scene_pair(splat)
    options = {"prior": prior, "model_cache": model_cache, "iterations": iterations, "seed": seed,
               "up": tuple(ri.local_up(splat)), "orbit": orbit, "size": size}
    if cameras == "ORBIT":
        camera_arg, images_arg = None, None
    elif cameras == "SCENE":
        camera_arg, images_arg = ri.scene_cameras(_context().scene, splat, size), None
    else:
        if not dataset:
            raise ValueError("cameras DATASET: give the dataset's camera file or COLMAP model folder")
        camera_arg, images_arg = os.fspath(dataset), (os.fspath(images) if images else None)
    return (deformed, original, camera_arg, images_arg), options


def prior_model_cache(prior, preference=None):
    """The model cache folder that holds ``prior``'s model: ``preference`` (the Model Cache
    preference), ``$ARAPGS_MODEL_CACHE``, the models the add-on carries (the default prior's), the
    source tree's cache. PriorModelMissing (a ValueError saying what to do in Blender) when none
    holds it; ``preference`` as it is for priors that need no model cache (none, paths, commands)."""
    from ..bridge import prior_models
    from ..refinement import model_cache_dir

    if prior_models.model_files(prior) is None:
        return os.fspath(bpy_path(preference)) if preference else None
    folders = prior_models.search_folders(bpy_path(preference) if preference else None,
                                          os.environ.get("ARAPGS_MODEL_CACHE"), os.fspath(model_cache_dir()))
    found = prior_models.find_model_cache(prior, folders)
    if found is None:
        raise prior_models.missing_model(prior, folders)
    return found


def bpy_path(path):
    """An absolute file path from a preference or property that may be Blender-relative ("//...")."""
    import bpy

    return bpy.path.abspath(os.fspath(path))


def refine(splat, cameras="ORBIT", progress=None, **settings):
    """Refines the appearance of the moved Gaussians (synchronously); returns the engine's report.

    Keywords as :func:`refine_settings`. ``progress(iteration, iterations, loss,
    seconds_left)`` returning True cancels: the object is then left as it was and
    arap_gs.Cancelled is raised.
    """
    from .. import Cancelled
    from ..bridge.refine_job import RefineJob

    splat = _editable(_splat(splat))
    args, options = refine_settings(splat, cameras, **settings)
    job = RefineJob(*args, listener=progress, **options)
    job.start().wait()
    state = job.poll()
    if state == "failed":
        raise job.error
    if state == "cancelled":
        raise Cancelled("refinement cancelled; the splat is unchanged")
    so.write_refined(splat, job.result)
    return job.report


# --- the timeline (blender/timeline.py; docs/blender.md, "Animated handles") -------------------


def animate(splat, on=True):
    """Switches Animate: every frame then shows the deformation its handles give there."""
    splat = _splat(splat)
    so.settings(splat).animate = bool(on)
    return splat


def scene_frames(scene=None, step=1):
    """The frames of the scene's frame range (its start to end, both included) every ``step``."""
    from ..bridge.timeline import frame_range

    scene = scene or _context().scene
    return frame_range(scene.frame_start, scene.frame_end, int(step))


def frame_recipes(splat, frames):
    """{frame: recipe dict} of the splat's handles at each of ``frames`` (the frames are set one by one
    with the timeline's deformation held off, then the current frame is set back)."""
    from . import timeline
    from .adapter import edit

    splat = _splat(splat)
    scene = _context().scene
    current, subframe = scene.frame_current, scene.frame_subframe
    recipes = {}
    with timeline.frames_set_by_the_addon:
        try:
            for frame in frames:
                scene.frame_set(int(frame))
                recipes[int(frame)] = edit.recipe_of(splat, _context().evaluated_depsgraph_get())[0]
        finally:
            scene.frame_set(current, subframe=subframe)
    return recipes


def track(splat, frames=None):
    """The splat's animated edit as an :class:`arap_gs.animation.Track`: its rest scene's hash, the edit,
    and every drag handle's transform at each of ``frames`` (default: the scene's frame range)."""
    from ..animation import Track, scene_sha256
    from .adapter import edit

    splat = _splat(splat)
    frames = scene_frames() if frames is None else [int(f) for f in frames]
    rest = edit.rest_scene(splat)
    return Track.from_recipes(frame_recipes(splat, frames), scene_sha256(rest), scene_count=rest.count,
                              source=splat.name)


def write_track(splat, filepath, frames=None):
    """Writes the splat's track (see :func:`track`) to ``filepath``, for ``python3 -m arap_gs animate``."""
    filepath = bpy_path(filepath)
    track(splat, frames).save(filepath)
    return filepath


def bake_folder(splat):
    """Where the splat's bake lives: its Bake Folder, or beside the saved .blend. ValueError when the
    .blend is not saved and no folder is set."""
    from ..bridge.timeline import default_bake_folder
    from . import timeline

    splat = _splat(splat)
    folder = timeline.bake_folder(splat)
    if folder is None:
        default_bake_folder("", splat.name)  # raises the message that says what to do
    return folder


def bake_session(splat, frames=None, folder=None):
    """A prepared bake (:class:`arap_gs.animation.BakeSession`) of ``frames`` (default: the scene's range
    at the splat's Bake step) into ``folder`` (default :func:`bake_folder`): what the Bake operator runs
    a frame at a time. Reads the handles of every frame now (on the main thread)."""
    from ..animation import BakeSession
    from . import timeline
    from .adapter import edit

    splat = _editable(_splat(splat))
    if folder is not None:
        so.settings(splat).bake_folder = os.fspath(folder)
    folder = bake_folder(splat)
    frames = scene_frames(step=so.settings(splat).bake_step) if frames is None else [int(f) for f in frames]
    session = BakeSession(edit.rest_scene(splat), track(splat, frames), folder, check_scene=False)
    timeline.drop(splat.name)
    return session


def bake(splat, frames=None, folder=None, progress=None):
    """Bakes the splat's animated edit: every frame solved exactly into its bake cache, for playback and
    export without solving. Frames baked already for the same handles stay (a bake resumes);
    ``progress(done, total)`` returning True stops after the current frame. Returns a summary dict."""
    import time

    session = bake_session(splat, frames, folder)
    todo = session.todo
    t0 = time.perf_counter()
    done = 0
    for frame in todo:
        session.bake_frame(frame)
        done += 1
        if progress is not None and progress(done, len(todo)):
            break
    _show_current_frame(splat)
    return {"folder": session.cache.folder, "frames": len(session.track.frames), "baked": done,
            "kept": len(session.track.frames) - len(todo), "seconds": round(time.perf_counter() - t0, 3),
            "bytes": session.cache.size_bytes()}


def bake_status(splat, frames=None):
    """The bake as the panel reports it: {"folder", "bytes", "frames" (baked frame numbers), and, against
    the handles of ``frames`` (default the scene's range at the Bake step; reading them sets each frame),
    "complete", "outdated", "missing", "stale" (reasons nothing can be used)}."""
    from . import timeline

    splat = _splat(splat)
    cache = timeline.bake_cache(splat)
    if cache is None:
        return {"folder": timeline.bake_folder(splat), "bytes": 0, "frames": [], "complete": [], "outdated": [],
                "missing": None, "stale": ["nothing is baked"]}
    status = cache.status(track(splat, frames if frames is not None else
                                scene_frames(step=so.settings(splat).bake_step)))
    return {"folder": cache.folder, "bytes": cache.size_bytes(), "frames": cache.frames(), **status}


def free_bake(splat):
    """Removes the splat's bake cache (its files only); returns the bytes freed."""
    from . import timeline

    splat = _splat(splat)
    cache = timeline.bake_cache(splat)
    freed = cache.free() if cache is not None else 0
    timeline.drop(splat.name)
    _show_current_frame(splat)
    return freed


def _show_current_frame(splat):
    from . import timeline

    if so.settings(splat).animate:
        timeline.show_frame(splat, _context().scene.frame_current)


def export_sequence(splat, filepath, frames=None, settings=None, track_path=True, **options):
    """Writes the splat at each of ``frames`` (default the scene's range) as numbered files: ``filepath``
    with ``####`` (or a number before the extension: ``walk_0001.ply``) replaced by the frame number,
    zero-padded to the #s (``walk.ply`` becomes ``walk_####.ply``). Each frame is shown exactly (or read
    from the bake), exported as :func:`export_splats` does (world transform baked, any format). With
    ``track_path`` the track is written beside, ``<name>.track.json`` (True) or at that path, for the
    CLI's ``animate``. Returns the list of files written."""
    from ..animation import frame_path
    from ..bridge.timeline import sequence_pattern
    from . import timeline

    splat = _splat(splat)
    frames = scene_frames() if frames is None else [int(f) for f in frames]
    pattern = sequence_pattern(bpy_path(filepath))
    scene = _context().scene
    current, subframe = scene.frame_current, scene.frame_subframe
    written = []
    try:
        for frame in frames:
            with timeline.frames_set_by_the_addon:
                scene.frame_set(frame)
            timeline.show_frame(splat, frame, _context().evaluated_depsgraph_get())
            out = frame_path(pattern, frame)
            if settings is not None:
                written.append(export_splats(splat, out, settings=dataclasses.replace(settings, filepath=out)))
            else:
                written.append(export_splats(splat, out, **options))
    finally:
        scene.frame_set(current, subframe=subframe)
    if track_path:
        path = track_path if isinstance(track_path, (str, os.PathLike)) else \
            sequence_track_path(pattern)
        write_track(splat, path, frames)
    return written


def sequence_track_path(pattern):
    """Where a sequence's track goes: ``frames/walk_####.ply`` -> ``frames/walk.track.json``."""
    folder, _, name = pattern.replace("\\", "/").rpartition("/")
    stem = name.split("#")[0].rstrip("_-. ") or "sequence"
    return (folder + "/" if folder else "") + stem + ".track.json"
