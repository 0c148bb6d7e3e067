"""The track: an animated edit in one JSON file (docs/animation.md).

It holds the rest scene's SHA-256, the edit (a recipe whose handles are at rest: parameters,
region, each handle's kind, centre, radius and name) and, per frame, every drag handle's
transform (the recipe's ``translate``, ``rotate``, ``scale``). The engine parses it
(``_core.parse_track``, native/deform/track.cpp) with the recipe's own parser for every frame's
handles, so a bad track gets the recipe's messages, saying which frame and handle::

    track.json: frames[12] (frame 13).handles[1].rotate: needs 'axis' and 'degrees' (or 'quaternion')

The add-on writes a track with :meth:`Track.from_recipes` (one recipe per frame, as it builds
them for a still edit); the CLI's ``animate`` reads one with :meth:`Track.load`.
"""

import hashlib
import json
import os
import tempfile

from .. import _validate as check
from ..deformation import _json_text, parse_recipe
from ..native import core

FORMAT = "arap_gs.track"
VERSION = 1
MOTION_KEYS = ("translate", "rotate", "scale")


def edit_part(recipe):
    """A normalised recipe dict without its handles' motion: what a Deformer precomputes from.

    Two recipes with equal edit parts share one Deformer (the same nodes, graph, binding and
    constrained nodes); only their drag handles' transforms differ.
    """
    edit = dict(recipe)
    edit["handles"] = [{k: v for k, v in h.items() if k not in MOTION_KEYS} for h in recipe["handles"]]
    return edit


def recipe_dict(recipe):
    """The normalised dict of a parsed recipe (every field spelled out, rotations as quaternions)."""
    return json.loads(recipe.to_json())


class Track:
    """A parsed and validated track. Frames are Blender frame numbers (any integers).

    ``frames`` lists them in the file's order; ``recipe(frame)`` is that frame's parsed recipe
    (``_core.Recipe``, what :class:`Deformer` and :class:`FrameSolver` take); ``edit`` the
    normalised edit (handles at rest), ``edit_json`` its canonical JSON text.
    """

    def __init__(self, native, data, source):
        self._native = native
        self.data = data
        self.source = source
        self.frames = list(native.frames)
        self._index = {frame: i for i, frame in enumerate(self.frames)}
        self.edit_json = native.edit.to_json()
        self.edit = edit_part(json.loads(self.edit_json))

    @classmethod
    def parse(cls, text, source="track"):
        """A track from its JSON text; ValueError names ``source``, the frame and the handle."""
        native = core().parse_track(text, source)
        return cls(native, json.loads(text), source)

    @classmethod
    def load(cls, path):
        """Reads and validates a track file (a regular file of UTF-8 JSON)."""
        text = check.read_text_file(path, "track")
        return cls.parse(text, check.shown_path(check.path(path)))

    @classmethod
    def from_dict(cls, data, source="track"):
        """A track from a dict as the file holds it (numpy numbers accepted)."""
        if not isinstance(data, dict):
            raise ValueError(f"{source}: expected a dict, got {type(data).__name__}")
        return cls.parse(_json_text(data, source), source)

    @classmethod
    def from_recipes(cls, recipes, scene_sha256, scene_count=None, source="track"):
        """The track of one recipe per frame: ``recipes`` maps frame numbers to recipe dicts.

        Every recipe must have the same edit part (parameters, region, the handles' kinds, centres
        and radii, in one order): only drag handles' transforms change from frame to frame. Handle
        names are taken from the first frame's recipe. Frames are written in ascending order.
        """
        if not isinstance(recipes, dict) or not recipes:
            raise ValueError(f"{source}: expected a non-empty dict of frame number -> recipe")
        frames = sorted(recipes)
        first = frames[0]
        names = _handle_names(recipes[first])
        edit = None
        entries = []
        for frame in frames:
            where = f"{source}: frame {frame}"
            recipe = recipe_dict(parse_recipe(recipes[frame], where))
            this_edit = edit_part(recipe)
            if edit is None:
                edit = this_edit
            elif this_edit != edit:
                raise ValueError(f"{where}: its recipe differs from frame {first}'s in "
                                 f"{_first_difference(edit, this_edit)}; a track's frames share one edit "
                                 "(parameters, region, the handles' kinds, centres and radii)")
            entries.append({"frame": frame, "handles": [{k: h[k] for k in MOTION_KEYS}
                                                        for h in recipe["handles"] if h["kind"] == "drag"]})
        for handle, name in zip(edit["handles"], names):
            if name:
                handle["name"] = name
        scene = {"sha256": scene_sha256}
        if scene_count is not None:
            scene["count"] = scene_count
        return cls.from_dict({"format": FORMAT, "version": VERSION, "scene": scene, "edit": edit,
                              "frames": entries}, source)

    @property
    def scene_sha256(self):
        return self._native.scene_sha256

    @property
    def scene_count(self):
        return self._native.scene_count

    @property
    def handle_names(self):
        return list(self._native.handle_names)

    def index(self, frame):
        """The position of ``frame`` in the file; ValueError when the track has no such frame."""
        try:
            return self._index[frame]
        except (KeyError, TypeError):
            raise ValueError(f"{self.source}: has no frame {frame!r} (frames {_frame_span(self.frames)})") from None

    def recipe(self, frame):
        """The parsed recipe of ``frame`` (``_core.Recipe``)."""
        return self._native.frame_recipe(self.index(frame))

    def recipe_json(self, frame):
        """The canonical JSON text of ``frame``'s recipe (every field spelled out)."""
        return self.recipe(frame).to_json()

    def edit_recipe(self):
        """The parsed edit (handles at rest): what a :class:`FrameSolver` is built from."""
        return self._native.edit

    def digest(self):
        """SHA-256 of the normalised edit and every frame's recipe: equal for tracks that animate alike."""
        h = hashlib.sha256(self.scene_sha256.encode() + b"\n" + self.edit_json.encode())
        for frame in sorted(self.frames):
            h.update(b"\n%d\n" % frame + self.recipe_json(frame).encode())
        return h.hexdigest()

    def save(self, path):
        """Writes the track through a temporary file renamed into place."""
        write_json_atomic(path, self.data)


def write_json_atomic(path, data):
    """Writes ``data`` as JSON to ``path`` through a temporary file in its folder, renamed into place."""
    path = os.fspath(path)
    folder = os.path.dirname(os.path.abspath(path))
    fd, tmp = tempfile.mkstemp(prefix=os.path.basename(path) + ".", suffix=".tmp", dir=folder)
    try:
        with os.fdopen(fd, "w", encoding="utf-8") as f:
            json.dump(data, f, indent=1, allow_nan=False)
            f.write("\n")
            f.flush()
            os.fsync(f.fileno())
        os.replace(tmp, path)
    except BaseException:
        if os.path.exists(tmp):
            os.remove(tmp)
        raise


def load_track(path):
    """Reads and validates a track file (:meth:`Track.load`)."""
    return Track.load(path)


def _handle_names(recipe):
    """The ``name`` of each handle of a recipe dict (None where it has none; [] for a parsed recipe or a file)."""
    if isinstance(recipe, dict) and isinstance(recipe.get("handles"), list):
        return [h.get("name") if isinstance(h, dict) else None for h in recipe["handles"]]
    return []


def _first_difference(a, b):
    """Where two edit parts differ first: a key, or ``handles[i] (keys)``."""
    for key in sorted(set(a) | set(b)):
        if a.get(key) == b.get(key):
            continue
        if key != "handles" or len(a["handles"]) != len(b["handles"]):
            return key
        for i, (x, y) in enumerate(zip(a["handles"], b["handles"])):
            if x != y:
                return f"handles[{i}] ({', '.join(k for k in sorted(set(x) | set(y)) if x.get(k) != y.get(k))})"
    return "nothing"


def _frame_span(frames):
    return f"{min(frames)}..{max(frames)}, {len(frames)} of them" if frames else "none"
