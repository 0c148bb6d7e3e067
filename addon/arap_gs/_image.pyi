"""Type stubs of the compiled image module ``arap_gs._image`` (native/bindings/image_module/, OpenImageIO).

The documented API is arap_gs.images; tests/test_stubs.py keeps these in step with the built module.
"""

from typing import Any

import numpy as np
from numpy.typing import NDArray

class OutputError(OSError):
    """An image file could not be written."""

def read_image(path: str, keep_alpha: bool = False) -> tuple[NDArray[np.float32], dict[str, Any]]:
    """((H, W, 3 or 4) pixels as the file stores them, scaled to [0, 1]; the header: width, height,
    channels, bits_per_sample, is_float, has_alpha, format)."""
def read_image_info(path: str) -> dict[str, Any]: ...
def write_image(image: np.ndarray, path: str, bits: int = 0, jpeg_quality: int = 95) -> None:
    """Writes (H, W, C) float pixels in [0, 1]; the extension chooses the format (bits 0: its default)."""
