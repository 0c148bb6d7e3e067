"""Numbered output names: ``frames/NAME_####.EXT`` -> ``frames/NAME_0013.EXT`` for frame 13.

The run of ``#`` in the file name is replaced by the frame number, zero-padded to the run's
length (Blender's convention; a negative frame keeps its sign inside the width: ``-005``).
The extension picks the format, as ``save_splats`` does.
"""

import os
import re

from ..native import core

_RUN = re.compile(r"#+")


def check_pattern(pattern, name="output"):
    """The absolute pattern; ValueError unless its file name has one run of ``#`` and a splat extension
    and its folder exists."""
    pattern = os.fspath(pattern)
    base = os.path.basename(pattern)
    runs = _RUN.findall(base)
    if len(runs) != 1:
        raise ValueError(f"{name} {pattern}: the file name needs one run of # for the frame number "
                         f"(e.g. frames/walk_####.ply), found {len(runs)}")
    if base == "meta.json" or base.endswith("/meta.json"):
        raise ValueError(f"{name} {pattern}: a sequence of SOG frames is written as .sog files")
    core().scene_format_for_output(frame_path(pattern, 0))  # ValueError naming the extensions it knows
    folder = os.path.dirname(os.path.abspath(pattern))
    if not os.path.isdir(folder):
        raise ValueError(f"{name} {pattern}: the folder {folder} does not exist")
    return os.path.abspath(pattern)


def frame_path(pattern, frame):
    """The file name of ``frame`` under ``pattern``."""
    folder, base = os.path.split(pattern)
    return os.path.join(folder, _RUN.sub(lambda m: f"{frame:0{len(m.group(0))}d}", base, count=1))
