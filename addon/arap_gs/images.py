"""Image files: PNG, JPEG and EXR through OpenImageIO, as numpy float32 arrays.

Values are passed through as the file stores them, as 3DGS does with its
training images: 8-bit and 16-bit files become v/255 and v/65535, so
sRGB-encoded PNG/JPEG values stay sRGB-encoded (nothing is linearised); EXR
floats are returned exactly. Alpha is straight (un-premultiplied), as PNG
stores it. Writing clamps to [0, 1] and rounds to the nearest 8/16-bit level;
EXR keeps the floats (32-bit, or half with ``bits=16``). Files are written to a
temporary name and renamed into place.

Image support is optional at build time (CMake option ARAPGS_WITH_IMAGES);
without it these functions raise RuntimeError saying so.
"""

import os

import numpy as np

from ._image_arrays import as_float_image
from .native import core

__all__ = ["read_image", "write_image", "read_image_info", "image_io_available"]


def image_io_available():
    """True when the engine was built with OpenImageIO."""
    return bool(getattr(core(), "has_image_io", False))


def _image_core():
    c = core()
    if not getattr(c, "has_image_io", False):
        raise RuntimeError(
            "arap_gs was built without image support (CMake option ARAPGS_WITH_IMAGES=OFF); "
            "install libopenimageio-dev and rebuild with -DARAPGS_WITH_IMAGES=ON"
        )
    return c


def read_image(path, alpha=False, return_info=False):
    """Reads an image as (H, W, 3) float32, or (H, W, 4) with ``alpha`` (alpha 1
    is added to files without one). Grey files are replicated to RGB.

    With ``return_info`` returns ``(pixels, info)``; info has width, height,
    channels (in the file), bits_per_sample, is_float, has_alpha, format.
    Missing, corrupt and unsupported files raise ValueError naming the file.
    """
    pixels, info = _image_core().read_image(os.fspath(path), bool(alpha))
    return (pixels, info) if return_info else pixels


def read_image_info(path):
    """The header of an image file (see :func:`read_image`), without its pixels."""
    return _image_core().read_image_info(os.fspath(path))


def write_image(image, path, bits=None, quality=95):
    """Writes ``image`` ((H, W), (H, W, 3) or (H, W, 4); float in [0, 1], or
    uint8/uint16 scaled by 1/255, 1/65535) to ``path``; the extension chooses
    the format: .png (bits 8 or 16), .jpg/.jpeg (8 bits, ``quality`` 1-100, no
    alpha), .exr (bits 32 float or 16 half). Non-finite values raise ValueError.
    """
    pixels = as_float_image(image, "image")
    if pixels.ndim == 3 and pixels.shape[2] not in (1, 3, 4):
        raise ValueError(f"image: expected 1, 3 or 4 channels, got {pixels.shape[2]}")
    _image_core().write_image(pixels, os.fspath(path), 0 if bits is None else int(bits), int(quality))
