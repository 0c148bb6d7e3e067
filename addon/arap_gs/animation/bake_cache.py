"""The bake cache: every frame of an animated edit solved once, kept in a folder for playback and export.

Layout of the folder (docs/animation.md, *The bake cache*)::

    manifest.json          what the cache was made from: the rest scene (SHA-256, count, SH degree),
                           the edit, the engine, the layout; and the track of the last bake
    rows.npy               int64 (m,): the rows every frame writes (the edit's region), once
    rest.ply               the rest scene, only when a bake on a Dask cluster was handed it in memory
    frame_0000013.bin      one per frame: a 128-byte header, then little-endian float32 planes
                           means (m, 3), rotations (m, 4), log_scales (m, 3), f_rest (m, 3M)

A frame's file appears under its name only once complete (written under a temporary name in the
same folder, flushed to disk, renamed), so a killed bake never leaves a frame that reads as
complete. Its header holds the frame's *key*, the SHA-256 of the engine, the rest scene's hash
and the frame's whole recipe: a frame is valid for a track when its file's key is the key that
track gives that frame, so changing one frame's handles invalidates that frame alone, and
changing the scene, the edit or the engine invalidates all (:meth:`BakeCache.status`).

The rows outside ``rows.npy`` and the fields the edit never writes (f_dc, opacity, normals,
extras) are the rest scene's: :meth:`BakeCache.scene` rebuilds a frame's whole scene from the
rest, bit for bit what ``animate`` writes and ``arap_gs.deform`` returns.
"""

import hashlib
import json
import os
import struct
import tempfile

import numpy as np

from .. import __version__
from .track import write_json_atomic

FORMAT = "arap_gs.bake"
VERSION = 1
ENGINE = f"arap_gs {__version__}"
MANIFEST = "manifest.json"
ROWS = "rows.npy"
REST_SCENE = "rest.ply"  # the rest scene for a Dask cluster's workers, when the bake was handed it in memory
HEADER_BYTES = 128
FRAME_MAGIC = b"ARAPGSBK"
_HEADER = struct.Struct("<8sIIqqI32s")  # magic, version, header bytes, frame, rows, f_rest columns, key
PLANES = (("means", 3), ("rotations", 4), ("log_scales", 3), ("f_rest", None))  # None: 3M columns


def frame_key(scene_sha256, recipe_json, engine=ENGINE):
    """The key of a frame: SHA-256 of the engine, the rest scene's hash and the frame's recipe JSON."""
    return hashlib.sha256(f"{engine}\n{scene_sha256}\n{recipe_json}".encode()).hexdigest()


def edit_key(scene_sha256, edit_json, engine=ENGINE):
    """The key of the whole cache: what every frame shares (engine, rest scene, edit)."""
    return hashlib.sha256(f"{engine}\n{scene_sha256}\nedit\n{edit_json}".encode()).hexdigest()


def frame_file_name(frame):
    return f"frame_{frame:07d}.bin"


class BakedFrame:
    """One frame's arrays (views of one buffer): means (m, 3), rotations (m, 4), log_scales (m, 3),
    f_rest (m, 3M), for the cache's ``rows``."""

    def __init__(self, buffer, rows, f_rest_columns):
        self.buffer = buffer
        offset = 0
        for name, columns in PLANES:
            columns = f_rest_columns if columns is None else columns
            setattr(self, name, buffer[offset:offset + rows * columns].reshape(rows, columns))
            offset += rows * columns


class BakeCache:
    """A bake folder. ``BakeCache(folder)`` opens it (the folder need not exist yet)."""

    def __init__(self, folder):
        self.folder = os.path.abspath(os.fspath(folder))
        self._manifest = None
        self._rows = None

    # -- what it was made from -------------------------------------------------------------------
    @property
    def manifest(self):
        """The manifest (a dict), or None when nothing was baked here."""
        if self._manifest is None:
            path = os.path.join(self.folder, MANIFEST)
            try:
                with open(path, encoding="utf-8") as f:
                    self._manifest = json.load(f)
            except FileNotFoundError:
                return None
            except (OSError, ValueError) as exc:
                raise ValueError(f"{path}: not a bake manifest ({exc})") from None
            if self._manifest.get("format") != FORMAT:
                raise ValueError(f"{path}: not a bake manifest (format {self._manifest.get('format')!r})")
            if self._manifest.get("version", 0) > VERSION:
                raise ValueError(f"{path}: written by a newer ARAP-GS (bake version {self._manifest['version']})")
        return self._manifest

    def stale_reasons(self, track, engine=ENGINE):
        """Why no frame here can serve ``track`` (rest scene, edit or engine changed); [] when frames may."""
        m = self.manifest
        if m is None:
            return ["nothing is baked here"]
        reasons = []
        if m["scene"]["sha256"] != track.scene_sha256:
            reasons.append("the rest scene changed")
        if m["edit_json"] != track.edit_json:
            reasons.append("the edit changed (parameters, region, or the handles' kinds, centres or radii)")
        if m["engine"] != engine:
            reasons.append(f"it was baked by {m['engine']}, this is {engine}")
        return reasons

    def status(self, track, engine=ENGINE):
        """{"stale": reasons (a list; [] when the cache is for this track's edit), "complete": frames
        whose file holds what ``track`` gives them, "outdated": frames baked with other handle
        motion, "missing": frames with no file} (frame lists ascending)."""
        reasons = self.stale_reasons(track, engine)
        baked = self._frame_keys()
        complete, outdated, missing = [], [], []
        for frame in sorted(track.frames):
            if frame not in baked:
                missing.append(frame)
            elif not reasons and baked[frame] == frame_key(track.scene_sha256, track.recipe_json(frame), engine):
                complete.append(frame)
            else:
                outdated.append(frame)
        return {"stale": reasons, "complete": complete, "outdated": outdated, "missing": missing}

    def holds(self, frame, recipe, scene_sha256, engine=ENGINE):
        """Whether ``frame``'s file holds exactly ``recipe`` (a dict, file or parsed recipe) solved on
        the rest scene with this hash: playback reads such a frame instead of solving it."""
        from ..deformation import parse_recipe

        return self.is_complete(frame, frame_key(scene_sha256, parse_recipe(recipe).to_json(), engine))

    def is_complete(self, frame, key):
        """Whether ``frame``'s file exists, is whole and holds ``key``."""
        header = self._read_header(frame)
        return header is not None and header["key"] == key

    # -- making it --------------------------------------------------------------------------------
    def prepare(self, track, scene_count, sh_degree, engine=ENGINE):
        """Makes the folder a cache for ``track``'s edit: a stale cache's files are removed first.

        Frames already baked for this edit stay (a bake resumes); the manifest records ``track``.
        """
        os.makedirs(self.folder, exist_ok=True)
        if self.manifest is not None and self.stale_reasons(track, engine):
            self.free()
            os.makedirs(self.folder, exist_ok=True)
        manifest = {
            "format": FORMAT, "version": VERSION, "engine": engine,
            "scene": {"sha256": track.scene_sha256, "count": int(scene_count), "sh_degree": int(sh_degree)},
            "edit": track.edit, "edit_json": track.edit_json,
            "edit_key": edit_key(track.scene_sha256, track.edit_json, engine),
            "layout": {"rows": ROWS, "frame_file": "frame_%07d.bin", "header_bytes": HEADER_BYTES,
                       "planes": [[name, columns or 3 * _coefficients(sh_degree)] for name, columns in PLANES],
                       "dtype": "<f4"},
            "track": track.data,
        }
        write_json_atomic(os.path.join(self.folder, MANIFEST), manifest)
        self._manifest = manifest
        return manifest

    def write_rows(self, rows):
        """Writes ``rows.npy`` unless it is there already (every writer of one edit writes the same rows)."""
        path = os.path.join(self.folder, ROWS)
        if os.path.exists(path):
            return
        rows = np.ascontiguousarray(rows, dtype="<i8")
        _write_atomic(path, lambda f: np.save(f, rows, allow_pickle=False))

    def write_frame(self, frame, key, scene, rows):
        """Writes ``frame``'s moved rows of ``scene`` (a frame's deformed scene) under ``key``, atomically."""
        self.write_rows(rows)
        columns = scene.f_rest.shape[1]
        header = _HEADER.pack(FRAME_MAGIC, VERSION, HEADER_BYTES, int(frame), len(rows), columns, bytes.fromhex(key))
        planes = [np.ascontiguousarray(getattr(scene, name)[rows], dtype="<f4") for name, _ in PLANES]

        def write(f):
            f.write(header.ljust(HEADER_BYTES, b"\0"))
            for plane in planes:
                f.write(memoryview(plane).cast("B"))

        _write_atomic(os.path.join(self.folder, frame_file_name(frame)), write)

    # -- reading it ---------------------------------------------------------------------------------
    @property
    def rows(self):
        """int64 (m,): the rows every frame writes."""
        if self._rows is None:
            path = os.path.join(self.folder, ROWS)
            try:
                self._rows = np.load(path, allow_pickle=False)
            except (OSError, ValueError) as exc:
                raise ValueError(f"{path}: cannot read the bake's rows ({exc})") from None
        return self._rows

    def frames(self):
        """Frame numbers with a whole frame file here, ascending (whatever track they were baked for)."""
        return sorted(self._frame_keys())

    def read_frame(self, frame, out=None):
        """Frame ``frame``'s arrays (:class:`BakedFrame`). ``out``: a BakedFrame of this cache to read
        into (playback reuses one buffer). ValueError when the frame is not baked or its file is damaged."""
        header = self._read_header(frame, strict=True)
        count = header["rows"] * (10 + header["columns"])
        if out is None or out.buffer.size != count:
            out = BakedFrame(np.empty(count, dtype="<f4"), header["rows"], header["columns"])
        path = os.path.join(self.folder, frame_file_name(frame))
        with open(path, "rb") as f:
            f.seek(HEADER_BYTES)
            if f.readinto(memoryview(out.buffer).cast("B")) != out.buffer.nbytes:
                raise ValueError(f"{path}: shorter than its header says")
        return out

    def apply_frame(self, frame, scene, baked=None):
        """Writes ``frame``'s baked rows into ``scene`` (a copy of the rest scene); returns ``scene``."""
        baked = self.read_frame(frame, baked)
        rows = self.rows
        if scene.count != self.manifest["scene"]["count"]:
            raise ValueError(f"{self.folder}: baked for {self.manifest['scene']['count']} Gaussians, "
                             f"the scene has {scene.count}")
        every_row = len(rows) == scene.count  # rows ascending and distinct: 0..N-1, a plain copy
        for name, _ in PLANES:
            if every_row:
                np.copyto(getattr(scene, name), getattr(baked, name))
            else:
                getattr(scene, name)[rows] = getattr(baked, name)
        return scene

    def scene(self, frame, rest):
        """Frame ``frame``'s whole scene: a copy of ``rest`` with the baked rows written in."""
        return self.apply_frame(frame, rest.copy())

    def size_bytes(self):
        """Bytes the cache's files take on disk (manifest, rows, frames; temporaries included)."""
        total = 0
        for name in self._own_files():
            try:
                total += os.path.getsize(os.path.join(self.folder, name))
            except OSError:
                pass
        return total

    def free(self):
        """Removes the cache's files (only those: manifest, rows, frame files and their temporaries),
        and the folder when nothing else is left in it. Returns the bytes freed."""
        freed = self.size_bytes()
        for name in self._own_files():
            try:
                os.remove(os.path.join(self.folder, name))
            except FileNotFoundError:
                pass
        self._manifest = self._rows = None
        try:
            os.rmdir(self.folder)
        except OSError:
            pass  # something else lives there, or it is gone already
        return freed

    # -- internals ----------------------------------------------------------------------------------
    def _own_files(self):
        try:
            names = os.listdir(self.folder)
        except FileNotFoundError:
            return []
        return [n for n in names if n in (MANIFEST, ROWS, REST_SCENE) or (n.startswith("frame_") and ".bin" in n)
                or (n.startswith((MANIFEST + ".", ROWS + ".")) and n.endswith(".tmp"))
                or n.startswith(REST_SCENE + ".tmp-")]

    def _frame_keys(self):
        keys = {}
        for name in self._own_files():
            if name.startswith("frame_") and name.endswith(".bin"):
                try:
                    frame = int(name[len("frame_"):-len(".bin")])
                except ValueError:
                    continue
                header = self._read_header(frame)
                if header is not None:
                    keys[frame] = header["key"]
        return keys

    def _read_header(self, frame, strict=False):
        """The header of ``frame``'s file when the file is whole (right size), else None (or ValueError)."""
        path = os.path.join(self.folder, frame_file_name(frame))
        try:
            with open(path, "rb") as f:
                raw = f.read(HEADER_BYTES)
                size = os.fstat(f.fileno()).st_size
        except FileNotFoundError:
            if strict:
                raise ValueError(f"{self.folder}: frame {frame} is not baked") from None
            return None
        problem = None
        if len(raw) < HEADER_BYTES:
            problem = "shorter than a header"
        else:
            magic, version, header_bytes, stored_frame, rows, columns, key = _HEADER.unpack_from(raw)
            if magic != FRAME_MAGIC or header_bytes != HEADER_BYTES or version > VERSION:
                problem = "not a bake frame file"
            elif stored_frame != frame:
                problem = f"holds frame {stored_frame}"
            elif size != HEADER_BYTES + 4 * rows * (10 + columns):
                problem = f"{size} bytes, its header says {HEADER_BYTES + 4 * rows * (10 + columns)}"
        if problem:
            if strict:
                raise ValueError(f"{path}: {problem}")
            return None
        return {"frame": stored_frame, "rows": rows, "columns": columns, "key": key.hex()}


def _coefficients(sh_degree):
    return (sh_degree + 1) ** 2 - 1


def _write_atomic(path, write):
    """Runs ``write(file)`` on a temporary file beside ``path``, flushes it to disk and renames it into place."""
    fd, tmp = tempfile.mkstemp(prefix=os.path.basename(path) + ".", suffix=".tmp", dir=os.path.dirname(path))
    try:
        with os.fdopen(fd, "wb") as f:
            write(f)
            f.flush()
            os.fsync(f.fileno())
        os.replace(tmp, path)
    except BaseException:
        if os.path.exists(tmp):
            os.remove(tmp)
        raise
