"""Image files: PNG, JPEG and EXR through OpenImageIO, as numpy float32 arrays.

Values are passed through as the file stores them, as 3DGS does with its
training images: 8-bit and 16-bit files become v/255 and v/65535, so
sRGB-encoded PNG/JPEG values stay sRGB-encoded (nothing is linearised); EXR
floats are returned exactly. Alpha is straight (un-premultiplied), as PNG
stores it. Writing clamps to [0, 1] and rounds to the nearest 8/16-bit level;
EXR keeps the floats (32-bit, or half with ``bits=16``). Files are written to a
temporary name and renamed into place.

The compiled part is its own module, ``arap_gs._image``, loaded on first use
(OpenImageIO brings ~260 shared libraries; ``import arap_gs`` stays fast).
Image support is optional at build time (CMake option ARAPGS_WITH_IMAGES);
without it these functions raise RuntimeError saying so.
"""

import importlib
import os
import pathlib

from . import _validate as check
from ._image_arrays import as_float_image

__all__ = ["read_image", "write_image", "read_image_info", "image_io_available", "image_io_error"]

_module = None


def _image_core():
    """The compiled image module; RuntimeError explaining why when it is absent."""
    global _module
    if _module is None:
        try:
            _module = importlib.import_module("._image", __package__)
        except ImportError as exc:
            if not image_module_built():
                raise RuntimeError(
                    "arap_gs was built without image support (CMake option ARAPGS_WITH_IMAGES=OFF); "
                    "install libopenimageio-dev and rebuild with -DARAPGS_WITH_IMAGES=ON"
                ) from None
            raise RuntimeError(f"the ARAP-GS image module (arap_gs._image) could not be loaded: {exc}") from exc
    return _module


def image_module_built():
    """True when the compiled image module is present (checked without loading it)."""
    return any(pathlib.Path(__file__).parent.glob("_image*.so"))


def image_io_available():
    """True when the image module (OpenImageIO) can be loaded."""
    return image_io_error() is None


def image_io_error():
    """Why images cannot be read or written (None when they can)."""
    try:
        _image_core()
    except RuntimeError as exc:
        return str(exc)
    return None


def read_image(path, alpha=False, return_info=False):
    """Reads an image as (H, W, 3) float32, or (H, W, 4) with ``alpha`` (alpha 1
    is added to files without one). Grey files are replicated to RGB.

    With ``return_info`` returns ``(pixels, info)``; info has width, height,
    channels (in the file), bits_per_sample, is_float, has_alpha, format.
    Missing, corrupt and unsupported files raise ValueError naming the file.
    """
    pixels, info = _image_core().read_image(check.path(path), bool(alpha))
    return (pixels, info) if return_info else pixels


def read_image_info(path):
    """The header of an image file (see :func:`read_image`), without its pixels."""
    return _image_core().read_image_info(check.path(path))


def write_image(image, path, bits=None, quality=95):
    """Writes ``image`` ((H, W), (H, W, 3) or (H, W, 4); float in [0, 1], or
    uint8/uint16 scaled by 1/255, 1/65535) to ``path``; the extension chooses
    the format: .png (bits 8 or 16), .jpg/.jpeg (8 bits, ``quality`` 1-100, no
    alpha), .exr (bits 32 float or 16 half). Non-finite values raise ValueError.
    """
    pixels = as_float_image(image, "image")
    if pixels.ndim == 3 and pixels.shape[2] not in (1, 3, 4):
        check.refuse("image", "1, 3 or 4 channels", pixels.shape[2])
    bits = 0 if bits is None else check.integer(bits, "bits")  # the format's own range is checked by the engine
    _image_core().write_image(pixels, check.path(path), bits, check.integer(quality, "quality"))
