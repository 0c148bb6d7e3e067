"""The timeline's rules, without bpy: which frames a bake or a sequence export covers, where a
bake lives, how a frame is shown, how long a bake has left.

How a frame of an animated splat is shown (blender/timeline.py applies it):

    BAKED    the bake cache holds this frame's recipe: its arrays are written, nothing is solved
    COARSE   the timeline plays or is scrubbed: a coarse solve (PLAYBACK_NODES nodes, PLAYBACK_ITERATIONS
             iterations, warm-started from the frame before), positions only
    EXACT    anything else (a frame set by a click, a script, a render job, a file opened): the
             edit's own parameters from the rest, bit for bit ``arap_gs.deform`` of that frame's
             recipe, whatever frames were shown before
"""

import math
import re

BAKED, COARSE, EXACT = "BAKED", "COARSE", "EXACT"

# The coarse solve while the timeline plays: a frame every 1/24 s wants fewer nodes than a live
# drag's preview (which matches its release closely: bridge/live_preview.py); the frame playback
# stops at is solved exactly anyway.
PLAYBACK_NODES, PLAYBACK_ITERATIONS = 4096, 4
BAKE_SUFFIX = ".arapgs_bake"


def frame_source(baked, playing):
    """How to show a frame: BAKED when the cache holds it, else COARSE while playing, else EXACT."""
    if baked:
        return BAKED
    return COARSE if playing else EXACT


def frame_range(start, end, step=1):
    """The frames from ``start`` to ``end`` (both included) every ``step``; ValueError naming the bad one."""
    for name, value in (("start", start), ("end", end), ("step", step)):
        if not isinstance(value, int) or isinstance(value, bool):
            raise ValueError(f"frame {name}: expected a whole number, got {value!r}")
    if step < 1:
        raise ValueError(f"frame step: expected 1 or more, got {step}")
    if end < start:
        raise ValueError(f"frame range: the end ({end}) is before the start ({start})")
    return list(range(start, end + 1, step))


def _safe_name(text):
    """A file-name part of ``text``: letters, digits, '-', '_' and '.' kept, the rest '_'."""
    cleaned = re.sub(r"[^A-Za-z0-9._-]+", "_", text).strip("._")
    return cleaned or "splat"


def default_bake_folder(blend_path, object_name):
    """The bake folder beside the .blend: ``<blend stem>_<object>.arapgs_bake`` next to it.

    ``blend_path`` is the saved .blend's absolute path; ValueError when the file is not saved
    (there is nowhere "beside" it: pick a folder).
    """
    if not blend_path:
        raise ValueError("the .blend is not saved: save it first (the bake goes beside it) or pick a bake folder")
    folder, _, name = blend_path.replace("\\", "/").rpartition("/")
    stem = name[:-6] if name.lower().endswith(".blend") else name
    return f"{folder}/{_safe_name(stem)}_{_safe_name(object_name)}{BAKE_SUFFIX}"


_EXTENSIONS = (".compressed.ply", ".ply", ".splat", ".spz", ".sog", ".glb", ".gltf")


def sequence_pattern(filepath):
    """The numbered-file pattern of a sequence export: a name with a run of ``#`` is kept; a number
    just before the extension becomes that many ``#`` (``walk_0001.ply`` -> ``walk_####.ply``);
    otherwise ``_####`` goes before the extension (``walk.ply`` -> ``walk_####.ply``)."""
    folder, slash, name = filepath.replace("\\", "/").rpartition("/")
    if "#" in name:
        return filepath
    lowered = name.lower()
    extension = next((e for e in _EXTENSIONS if lowered.endswith(e)), "")
    stem = name[:len(name) - len(extension)]
    digits = re.search(r"\d+$", stem)
    stem = stem[:digits.start()] + "#" * len(digits.group(0)) if digits else stem + "_####"
    return folder + slash + stem + name[len(name) - len(extension):]


def time_left(done, total, elapsed):
    """Seconds a bake has left at its pace so far (None before the first frame is done)."""
    if done <= 0 or elapsed <= 0:
        return None
    return max(0.0, elapsed / done * (total - done))


def format_duration(seconds):
    """'12 s', '3 min 05 s', '1 h 02 min' (None: 'estimating')."""
    if seconds is None:
        return "estimating"
    seconds = int(math.ceil(seconds))
    if seconds < 60:
        return f"{seconds} s"
    if seconds < 3600:
        return f"{seconds // 60} min {seconds % 60:02d} s"
    return f"{seconds // 3600} h {seconds % 3600 // 60:02d} min"


def format_bytes(count):
    """'340 KB', '1.2 GB': a cache's size as the panel shows it."""
    value = float(count)
    for unit in ("bytes", "KB", "MB", "GB"):
        if value < 1000 or unit == "GB":
            return f"{value:.0f} {unit}" if unit == "bytes" else f"{value:.1f} {unit}"
        value /= 1000
    return f"{value:.1f} TB"


def animated(facts):
    """Whether a handle moves with the frame, from ``facts`` about it and the objects above it:
    an iterable of dicts (the handle first, then each parent: for a handle parented to a bone,
    the armature, whose action poses the bone) with ``action``, ``drivers``, ``nla`` (its
    animation data has them) and ``constraints`` (it has active constraints: Follow Path, Child
    Of, Copy Transforms ... move it whatever their targets do)."""
    for f in facts:
        if f.get("action") or f.get("drivers") or f.get("nla") or f.get("constraints"):
            return True
    return False
