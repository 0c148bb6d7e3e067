"""Helpers shared by the CLI commands: progress on stderr, safe output paths, JSON reports."""

import json
import os
import sys
import tempfile
import time


class StageProgress:
    """Prints one line per stage to stderr (and iteration counts in place on a terminal)."""

    def __init__(self, quiet=False, stream=None):
        self.quiet = quiet
        self.stream = stream or sys.stderr
        self.tty = hasattr(self.stream, "isatty") and self.stream.isatty()
        self.stage = None
        self.t0 = time.perf_counter()

    def __call__(self, stage, fraction):
        if self.quiet:
            return False
        elapsed = time.perf_counter() - self.t0
        if stage != self.stage:
            if self.tty and self.stage is not None:
                self.stream.write("\n")
            self.stage = stage
            self.stream.write(f"[{elapsed:7.2f} s] {stage}")
            self.stream.write("" if self.tty else "\n")
        elif self.tty:
            self.stream.write(f"\r[{elapsed:7.2f} s] {stage} {100 * fraction:5.1f}%")
        self.stream.flush()
        return False

    def message(self, text):
        if not self.quiet:
            if self.tty and self.stage is not None:
                self.stream.write("\n")
                self.stage = None
            self.stream.write(f"[{time.perf_counter() - self.t0:7.2f} s] {text}\n")
            self.stream.flush()


def check_output_path(output, *inputs):
    """Refuses an output path that is one of the inputs (inputs are never modified)."""
    for path in inputs:
        if path and os.path.exists(path) and os.path.exists(output) and os.path.samefile(path, output):
            raise ValueError(f"{output}: the output would overwrite the input {path}; choose another output path")
    folder = os.path.dirname(os.path.abspath(output))
    if os.path.basename(output) == "meta.json":
        folder = os.path.dirname(folder)  # a SOG folder: the writer makes FOLDER, its parent must exist
    if not os.path.isdir(folder):
        raise ValueError(f"{output}: the folder {folder} does not exist")


def write_json(path, data):
    """Writes JSON through a temporary file renamed into place."""
    folder = os.path.dirname(os.path.abspath(path))
    fd, tmp = tempfile.mkstemp(prefix=os.path.basename(path) + ".", suffix=".tmp", dir=folder)
    try:
        with os.fdopen(fd, "w", encoding="utf-8") as f:
            json.dump(data, f, indent=2)
            f.write("\n")
        os.replace(tmp, path)
    except BaseException:
        if os.path.exists(tmp):
            os.remove(tmp)
        raise


def add_max_gaussians(parser):
    """``--max-gaussians N``: the memory rule's override for every command that reads a scene."""
    parser.add_argument("--max-gaussians", metavar="N", type=int,
                        help="read at most N Gaussians, also from a compressed file that decodes to more than "
                             "64x its size (which is refused by default as a decompression bomb)")
