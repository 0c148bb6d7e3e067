"""Validation of image arrays shared by the images and metrics modules."""

import numpy as np


def as_float_image(image, name):
    """(H, W) or (H, W, C) array -> C-contiguous float32 array in [0, 1] units.

    uint8 and uint16 arrays are scaled by 1/255 and 1/65535; float arrays are
    taken as they are (values are not clamped).
    """
    a = np.asarray(image)
    if a.ndim not in (2, 3) or a.shape[0] == 0 or a.shape[1] == 0 or (a.ndim == 3 and a.shape[2] == 0):
        raise ValueError(f"{name}: expected an image array of shape (H, W) or (H, W, C), got shape {a.shape}")
    if a.dtype == np.uint8:
        return np.ascontiguousarray(a, dtype=np.float32) / np.float32(255)
    if a.dtype == np.uint16:
        return np.ascontiguousarray(a, dtype=np.float32) / np.float32(65535)
    if not np.issubdtype(a.dtype, np.floating):
        raise ValueError(f"{name}: expected a float, uint8 or uint16 array, got dtype {a.dtype}")
    return np.ascontiguousarray(a, dtype=np.float32)


def shape_text(a):
    return f"{a.shape[1]}x{a.shape[0]}" + (f"x{a.shape[2]}" if a.ndim == 3 else "")
