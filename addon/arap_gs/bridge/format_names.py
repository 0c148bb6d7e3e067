"""File names and splat formats, for the import and export operators: which format a name
asks for, the name a format gives, the object name an imported file gets (pure Python).
"""

import os

from .settings import FILE_FORMATS


def format_of_name(filepath):
    """The format a file name's ending names, or None."""
    base = os.path.basename(filepath).lower()
    if base == "meta.json":
        return "sog"  # a SOG folder
    for name, ending in sorted(FILE_FORMATS.items(), key=lambda item: len(item[1]), reverse=True):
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
        filepath = filepath[:-len(FILE_FORMATS[named])]
    return filepath + FILE_FORMATS[file_format]


def splat_name(filepath):
    """The object name for an imported file: its name without the format's ending (a SOG
    folder's meta.json is named after the folder)."""
    path = os.path.abspath(filepath).rstrip(os.sep)
    base = os.path.basename(path)
    if base in ("meta.json", "lod-meta.json"):
        base = os.path.basename(os.path.dirname(path))
    for ending in sorted(FILE_FORMATS.values(), key=len, reverse=True):
        if base.lower().endswith(ending):
            return base[:-len(ending)] or "Splat"
    return os.path.splitext(base)[0] or "Splat"
