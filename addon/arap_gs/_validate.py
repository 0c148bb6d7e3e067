"""Argument checks of the Python API and the CLI: one function per kind of argument.

Each validator returns the value converted as the engine takes it, or raises ValueError with
one message format: ``"NAME: expected WHAT, got VALUE"`` (NAME is the argument, or the option
such as ``--width`` in the CLI). One rule for whole numbers: a Python or numpy integer; ``3.0``,
``"3"`` and ``True`` are refused. Numbers are ints or floats (numpy's too), never strings or bools.

Image arrays are checked in ``_image_arrays`` (shared with the metrics); the engine checks
again whatever it is given (its messages name the argument as well).
"""

import math
import numbers
import os
import stat

import numpy as np


def _shown(value):
    """``value`` as a message shows it: a repr, or the shape of a large array."""
    if isinstance(value, np.ndarray):
        return f"an array of shape {value.shape}" if value.size > 8 else repr(value.tolist())
    return repr(value)


def refuse(name, expected, value=None, *, got=None):
    """Raises ``ValueError("NAME: expected EXPECTED, got ...")`` (``got``: what to show instead of ``value``)."""
    raise ValueError(f"{name}: expected {expected}, got {_shown(value) if got is None else got}") from None


def _is_integer(value):
    return isinstance(value, numbers.Integral) and not isinstance(value, (bool, np.bool_))


def _is_number(value):
    return isinstance(value, numbers.Real) and not isinstance(value, (bool, np.bool_))


def integer(value, name, minimum=None, maximum=None):
    """A whole number (int or numpy integer; not a float, a string or a bool) in [minimum, maximum]."""
    if (not _is_integer(value) or (minimum is not None and value < minimum)
            or (maximum is not None and value > maximum)):
        if minimum is None and maximum is None:
            expected = "an integer"
        elif maximum is not None:
            expected = f"an integer in {minimum}..{maximum}" if minimum is not None else f"an integer <= {maximum}"
        else:
            expected = {0: "a non-negative integer", 1: "a positive integer"}.get(minimum, f"an integer >= {minimum}")
        refuse(name, expected, value)
    return int(value)


def positive_int(value, name):
    """A whole number >= 1."""
    return integer(value, name, minimum=1)


def non_negative_int(value, name):
    """A whole number >= 0."""
    return integer(value, name, minimum=0)


def number(value, name):
    """A finite real number (int, float or numpy scalar; not a string or a bool), as a float."""
    if not _is_number(value) or not math.isfinite(value):
        refuse(name, "a finite number", value)
    return float(value)


def number_between(value, name, low, high):
    """A number in the open interval (low, high), as a float."""
    if not _is_number(value) or not low < value < high:
        refuse(name, f"a number in ({low:g}, {high:g})", value)
    return float(value)


def vector(value, name, size=3):
    """``size`` finite numbers, as a (size,) float64 array."""
    expected = f"{size} finite numbers"
    try:
        v = np.asarray(value, dtype=np.float64)
    except (TypeError, ValueError):
        refuse(name, expected, value)
    if v.shape != (size,):
        refuse(name, expected, got=f"shape {v.shape}")
    if not np.all(np.isfinite(v)):
        refuse(name, expected, v)
    return v


def vector3(value, name):
    """Three finite numbers, as a (3,) float64 array."""
    return vector(value, name, 3)


def comma_separated_numbers(text, count, name):
    """``count`` comma-separated finite numbers from the text of a CLI option, as a list of floats."""
    try:
        values = [float(v) for v in text.split(",")]
    except ValueError:
        values = []
    if len(values) != count or not all(math.isfinite(v) for v in values):
        refuse(name, f"{count} comma-separated numbers", text)
    return values


def integers(value, name, count, expected):
    """``count`` whole numbers (a list or tuple; ``expected`` says what they are), as a list of ints."""
    try:
        items = list(value)
    except TypeError:
        refuse(name, expected, value)
    if len(items) != count or not all(_is_integer(v) for v in items):
        refuse(name, expected, value)
    return [int(v) for v in items]


def indices(value, name, count):
    """A 1-D array of integer indices into ``count`` rows, as a contiguous int64 array."""
    idx = np.asarray(value)
    if idx.ndim != 1 or not (idx.size == 0 or np.issubdtype(idx.dtype, np.integer)):
        refuse(name, "a 1-D array of integer indices", got=f"shape {idx.shape} {idx.dtype}")
    idx = np.ascontiguousarray(idx, dtype=np.int64)
    if idx.size and (idx.min() < 0 or idx.max() >= count):
        refuse(name, f"indices in 0..{count - 1}", got=f"indices from {idx.min()} to {idx.max()}")
    return idx


def numeric_array(value, name, dtype=np.float32):
    """An array of numbers, as a contiguous array of ``dtype`` (its shape is the engine's to check)."""
    arr = np.asarray(value)
    if not np.issubdtype(arr.dtype, np.number):
        refuse(name, "a numeric array", got=f"dtype {arr.dtype}")
    return np.ascontiguousarray(arr, dtype=dtype)


def array_of_shape(value, name, shape, dtype=np.float32):
    """An array of ``shape`` (None: any length) as ``dtype``."""
    arr = np.asarray(value, dtype=dtype)
    if arr.ndim != len(shape) or any(want is not None and have != want for have, want in zip(arr.shape, shape)):
        wanted = "(" + ", ".join("N" if s is None else str(s) for s in shape) + ("," if len(shape) == 1 else "") + ")"
        refuse(name, f"an array of shape {wanted}", got=f"shape {arr.shape}")
    return arr


def optional_dict(value, name, expected="a dict returned by an earlier call"):
    """None, or a dict."""
    if value is not None and not isinstance(value, dict):
        refuse(name, expected, got=type(value).__name__)
    return value


def path(value, name="path"):
    """A file or folder name as the engine takes it: bytes, in the file system's encoding.

    Accepts ``str`` (also one holding the surrogates ``os.listdir`` gives for bytes that are
    not UTF-8), ``bytes`` and ``os.PathLike``; the name reaches the engine byte for byte, and
    messages show the bytes that are not UTF-8 as ``\\xNN``.
    """
    if not isinstance(value, (str, bytes, os.PathLike)):
        refuse(name, "a file name (str, bytes or os.PathLike)", got=type(value).__name__)
    encoded = os.fsencode(value)
    if not encoded:
        refuse(name, "a file name", value)
    if b"\0" in encoded:
        refuse(name, "a file name without NUL bytes", got=shown_path(encoded))
    return encoded


def shown_path(value):
    """A file name as a message shows it: text, with bytes that are not UTF-8 as ``\\xNN``."""
    return os.fsencode(value).decode("utf-8", "backslashreplace")


def regular_file(value, what="file"):
    """The bytes name of an existing regular file (what Python-side readers open).

    Raises ValueError naming the file when it is missing, a folder, or not a regular file (a
    FIFO would block ``open`` forever; a device or socket is never an input).
    """
    encoded = path(value)
    try:
        mode = os.stat(encoded).st_mode
    except OSError as exc:
        reason = "not found" if isinstance(exc, FileNotFoundError) else f"cannot be read ({exc.strerror})"
        raise ValueError(f"{shown_path(encoded)}: {what} {reason}") from None
    if stat.S_ISDIR(mode):
        raise ValueError(f"{shown_path(encoded)}: a folder, not a {what}")
    if not stat.S_ISREG(mode):
        kind = "a FIFO (named pipe)" if stat.S_ISFIFO(mode) else "a socket" if stat.S_ISSOCK(mode) else \
            "a device" if stat.S_ISCHR(mode) or stat.S_ISBLK(mode) else "not a regular file"
        raise ValueError(f"{shown_path(encoded)}: {kind}, not a {what} (only regular files are read)")
    return encoded


def read_text_file(value, what="file"):
    """The UTF-8 text of a regular file; ValueError naming the file for anything else."""
    encoded = regular_file(value, what)
    try:
        with open(encoded, "rb") as f:
            data = f.read()
    except OSError as exc:
        raise ValueError(f"{shown_path(encoded)}: cannot read the {what} ({exc.strerror})") from None
    try:
        return data.decode("utf-8")
    except UnicodeDecodeError as exc:
        raise ValueError(f"{shown_path(encoded)}: the {what} is not UTF-8 text (byte {exc.start})") from None


def max_gaussians(value, name="max_gaussians"):
    """The memory rule's override: None (the rule: a compressed file decodes to at most 64x its
    size) or a count >= 0 (at most that many Gaussians, whatever the file's size)."""
    return -1 if value is None else integer(value, name, minimum=0)


def scene(value, name="scene"):
    """An ``arap_gs.Scene``."""
    from .native import core  # here, so that image functions never load the engine

    if not isinstance(value, core().Scene):
        refuse(name, "an arap_gs.Scene", got=type(value).__name__)
    return value


def camera(value, name="camera"):
    """An ``arap_gs.Camera``."""
    from .native import core

    if not isinstance(value, core().Camera):
        refuse(name, "an arap_gs.Camera", got=type(value).__name__)
    return value
