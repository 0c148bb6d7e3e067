"""File names and splat formats, for the import and export operators: which format a name
asks for, the name a format gives, the object name an imported file gets (pure Python).
"""

import os
import re

from .settings import FILE_FORMATS, OTHER_ENDINGS


def format_of_name(filepath):
    """The format a file name's ending names, or None."""
    base = os.path.basename(filepath).lower()
    if base == "meta.json":
        return "sog"  # a SOG folder
    endings = [(ending, name) for name, ending in FILE_FORMATS.items()] + list(OTHER_ENDINGS.items())
    for ending, name in sorted(endings, key=lambda item: len(item[0]), reverse=True):
        if base.endswith(ending):
            return name
    return None


def with_format_ending(filepath, file_format):
    """``filepath`` ending as ``file_format`` asks ("auto": as it is, or .ply when it names no format)."""
    if not filepath:
        return filepath
    named = format_of_name(filepath)
    if file_format == "auto":
        return filepath if named else filepath + FILE_FORMATS["ply"]
    if named == file_format:
        return filepath
    if os.path.basename(filepath).lower() == "meta.json":
        filepath = os.path.dirname(filepath)  # leaving a SOG folder: a file named after it
    elif named:
        filepath = filepath[:-len(next(e for e in (FILE_FORMATS[named], *OTHER_ENDINGS)
                                       if filepath.lower().endswith(e)))]
    return filepath + FILE_FORMATS[file_format]


# A folder of one level's scene in a SOG level-of-detail set: "<level>_<part>" beside lod-meta.json.
LOD_PART_FOLDER = re.compile(r"^(\d+)_(\d+)$")


def splat_name(filepath, lod_level=-1):
    """The object name for an imported file: its name without the format's ending. A SOG
    folder's meta.json is named after the folder; a level-of-detail set after the set's folder
    and the level ("robot LOD 0", the finest for ``lod_level`` -1), and so is one level's part
    of a set opened by its own meta.json ("robot/2_0/meta.json": "robot LOD 2")."""
    path = os.path.abspath(filepath).rstrip(os.sep)
    base = os.path.basename(path)
    if base == "lod-meta.json":
        return f"{_folder_name(os.path.dirname(path))} LOD {max(lod_level, 0)}"
    if base == "meta.json":
        folder = os.path.dirname(path)
        part = LOD_PART_FOLDER.match(os.path.basename(folder))
        parent = os.path.dirname(folder)
        if part and os.path.isfile(os.path.join(parent, "lod-meta.json")):
            level, piece = (int(g) for g in part.groups())
            return f"{_folder_name(parent)} LOD {level}" + (f" part {piece}" if piece else "")
        return _folder_name(folder)
    for ending in sorted([*FILE_FORMATS.values(), *OTHER_ENDINGS], key=len, reverse=True):
        if base.lower().endswith(ending):
            return base[:-len(ending)] or "Splat"
    return os.path.splitext(base)[0] or "Splat"


def _folder_name(folder):
    return os.path.basename(folder) or "Splat"
