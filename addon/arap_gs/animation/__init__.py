"""Animated edits: a track of per-frame handle transforms, frames solved deterministically, numbered
splat files (``animate``), a bake cache for playback and export (``bake``), on a Dask cluster if asked.

See docs/animation.md. Without bpy; the add-on's timeline, Bake operator and sequence export call
these::

    track = Track.from_recipes({frame: recipe, ...}, scene_sha256(rest))   # the add-on, per frame
    track.save("walk.track.json")

    solver = FrameSolver(rest, track)            # precompute once
    out = solver.deform(track.recipe(13))        # frame 13: bit for bit arap_gs.deform(rest, its recipe)

    bake(rest, track, "walk.bake")               # or scheduler="tcp://host:8786"
    session = BakeSession(rest, track, "walk.bake")   # or a frame at a time, in the caller's own loop
    for frame in session.todo: session.bake_frame(frame)
    cache = BakeCache("walk.bake")
    cache.status(track)                          # stale? which frames are complete / outdated / missing
    frame = cache.read_frame(13)                 # means, rotations, log_scales, f_rest of cache.rows
    cache.size_bytes(); cache.free()

    animate("rest.ply", "walk.track.json", "frames/walk_####.ply")   # what `python3 -m arap_gs animate` runs
"""

from .bake_cache import BakeCache, BakedFrame
from .frame_solver import FrameSolver
from .output_pattern import frame_path
from .runs import BakeSession, animate, bake, select_frames
from .scene_hash import scene_sha256
from .track import Track, load_track

__all__ = ["Track", "load_track", "scene_sha256", "FrameSolver", "BakeCache", "BakedFrame", "BakeSession", "animate",
           "bake", "select_frames", "frame_path"]
