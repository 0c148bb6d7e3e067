"""The rasterizer's image as Blender's render result wants it: scene-linear RGBA, bottom row first.

Computed in float32 on contiguous buffers (one flip, one clip, one power): at 1920 x 1080 this is
tens of milliseconds, where the float64 element-wise version took several hundred (F12's cost per
frame of an animation render, docs/performance.md). Agrees with bridge.display.srgb_to_linear in
float64 to float32 rounding (3e-7).
"""

import numpy as np


def srgb_to_linear_inplace(c):
    """sRGB-encoded float32 values in [0, 1] -> scene-linear (IEC 61966-2-1), in place."""
    low = c <= np.float32(0.04045)
    linear_low = c * np.float32(1 / 12.92)
    c += np.float32(0.055)
    c /= np.float32(1.055)  # a division: 1.0 stays exactly 1.0
    np.power(c, np.float32(2.4), out=c)
    np.copyto(c, linear_low, where=low)
    return c


def to_render_pixels(rgb, alpha, transparent):
    """Rasterizer output (3DGS colours, sRGB-encoded) -> (H*W, 4) float32 scene-linear RGBA, bottom row first.

    With ``transparent`` the image was rendered over black and keeps its alpha
    (premultiplied, as Blender expects); otherwise alpha is 1.
    """
    alpha = np.asarray(alpha, dtype=np.float32)
    h, w = alpha.shape
    rgb, alpha = np.asarray(rgb)[::-1], alpha[::-1]
    if transparent:  # straight colour, converted, premultiplied again
        colour = np.divide(rgb, np.maximum(alpha, np.float32(1e-8))[..., None], dtype=np.float32)
    else:
        colour = np.array(rgb, dtype=np.float32)
    np.clip(colour, 0.0, 1.0, out=colour)
    srgb_to_linear_inplace(colour)
    out = np.empty((h, w, 4), dtype=np.float32)
    if transparent:
        np.multiply(colour, alpha[..., None], out=out[..., :3])
        out[..., 3] = alpha
    else:
        out[..., :3] = colour
        out[..., 3] = 1.0
    return out.reshape(-1, 4)
