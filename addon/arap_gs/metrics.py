"""Image metrics: PSNR, SSIM (with its gradient) and the paper's DAI.

- :func:`psnr`: 10 log10(1 / MSE) for data range 1, MSE over every pixel and
  channel (as 3DGS computes it); ``inf`` for identical images.
- :func:`ssim`: the 3DGS training SSIM: 11x11 Gaussian window (sigma 1.5) per
  channel, zero padding of 5 pixels (conv2d padding = 5), C1 = 0.01^2,
  C2 = 0.03^2, mean over every pixel and channel.
- :func:`ssim_backward`: SSIM and its gradient with respect to the first image.
- :func:`dai`: Dragging Accuracy Index (see its docstring and docs/cameras_and_images.md).

Images are (H, W) or (H, W, C) arrays: float in [0, 1], or uint8/uint16.
"""

import numpy as np

from ._image_arrays import as_float_image, shape_text
from .native import core

__all__ = ["psnr", "mse", "ssim", "ssim_backward", "dai"]


def _pair(a, b):
    a, b = as_float_image(a, "a"), as_float_image(b, "b")
    if a.shape != b.shape:
        raise ValueError(f"images differ in size: a is {shape_text(a)}, b is {shape_text(b)}")
    return a, b


def mse(a, b):
    """Mean squared difference over every pixel and channel."""
    return core().mean_squared_error(*_pair(a, b))


def psnr(a, b):
    """PSNR in dB for data range 1; ``float('inf')`` when the images are identical."""
    return core().psnr(*_pair(a, b))


def ssim(a, b):
    """Mean SSIM of ``a`` against ``b`` (3DGS definition, see the module docstring)."""
    return core().ssim(*_pair(a, b))


def ssim_backward(a, b):
    """``(ssim, grad)``: mean SSIM and d ssim / d a, float32 of a's shape (H, W, C)
    ((H, W, 1) for a grey (H, W) input)."""
    return core().ssim_backward(*_pair(a, b))


def dai(
    originals,
    edited,
    handles,
    targets,
    cameras=None,
    gammas=(1, 5, 10, 20),
    normalisation="paper",
    border="clip",
    outside="error",
):
    """Dragging Accuracy Index over several views.

    DAI_g = (1/n) sum_views sum_handles |patch(I_o, p, g) - patch(I_e, q, g)|^2 / (1 + 2g)^2,
    averaged over ``gammas``: patches are (2g+1)^2 pixels around the pixel holding
    the handle p in the render of the original scene and the target q in the
    render of the edited scene; |.|^2 sums over the patch and channels.

    ``originals``, ``edited``: one render per view (same size per view).
    ``handles``, ``targets``: per view an (n, 2) array of pixel coordinates
    (continuous; pixel i covers [i, i+1), integer pixel indices work), or, with
    ``cameras`` (one per view), a single (n, 3) array each of world points that
    are projected into every view.

    ``normalisation``: ``"paper"`` (the equation above) or ``"reference"`` (the
    public GoodDrag implementation: each view's sum is also divided by the number
    of handles squared). ``border``: ``"clip"`` (both patches cropped to the
    offsets inside both images, divided by the crop's pixel count), ``"reflect"``
    (mirror, edge not repeated), ``"wrap"`` (periodic), or ``"reference"``
    (NumPy slicing exactly as the reference implementation does it).
    ``outside``: ``"error"`` or ``"skip"`` for handles/targets outside their image
    or behind the camera; skipped ones are listed in the result.

    Returns a dict: dai, gammas, per_gamma, per_view (n_gammas x n_views),
    handles_used (per view), views_used (the n above), skipped (list of dicts
    view, handle, reason).
    """
    originals = [as_float_image(a, f"originals[{i}]") for i, a in enumerate(originals)]
    edited = [as_float_image(a, f"edited[{i}]") for i, a in enumerate(edited)]
    options = ([int(g) for g in gammas], str(normalisation), str(border), str(outside))
    if cameras is not None:  # the engine projects the world points into every view
        return core().dai_world_points(originals, edited, list(cameras), np.asarray(handles, dtype=np.float64),
                                       np.asarray(targets, dtype=np.float64), *options)
    handles = [np.asarray(h, dtype=np.float64) for h in handles]
    targets = [np.asarray(t, dtype=np.float64) for t in targets]
    return core().dai(originals, edited, handles, targets, *options)
