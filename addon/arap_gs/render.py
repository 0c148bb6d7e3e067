"""Rendering Gaussian scenes on the CPU, and the gradients of those renders.

The rasterizer follows the standard 3DGS (graphdeco-inria) conventions: EWA projection with
0.3 px dilation, 3-sigma extents, 16x16 tiles sorted by camera depth, front-to-back compositing
with alpha = min(0.99, opacity * G), contributions below 1/255 skipped, and each pixel stopping
before its transmittance would fall below 1e-4. See docs/rendering.md.

Images are float32 numpy arrays, row 0 at the top, over the rendered rect (the whole image unless
``rect`` is given)::

    rgb    (H, W, 3)   C + T * background (linear, not clamped)
    alpha  (H, W)      1 - T
    depth  (H, W)      alpha-normalised expected camera z: sum(w_i z_i) / alpha; 0 where alpha == 0

Gradients come as a dict shaped like the scene's attributes (rows of ``subset`` when given)::

    means (N, 3), log_scales (N, 3), rotations (N, 4) (w.r.t. the stored, un-normalised quaternion),
    opacity (N,) (w.r.t. the logit), f_dc (N, 3), f_rest (N, 3M) (channel-major)

For a loop (an optimiser, a viewport) keep one :class:`Renderer`: it reuses its memory, and its
:meth:`Renderer.backward` differentiates its last render. :func:`render` and
:func:`render_backward` are one-shot conveniences. Both release the GIL while they compute.
"""

import numbers
import sys
import types

import numpy as np

from .native import core

__all__ = ["Renderer", "render", "render_backward", "scaled_camera"]


def scaled_camera(camera, width=None, height=None):
    """The camera at another resolution: intrinsics scaled, pose unchanged.

    With only one of ``width`` / ``height`` the other keeps the aspect ratio (rounded).
    Returns ``camera`` itself when neither is given.
    """
    if width is None and height is None:
        return camera
    _check_camera(camera)
    width = _positive_int(width, "width") if width is not None else None
    height = _positive_int(height, "height") if height is not None else None
    if width is None:
        width = max(1, int(round(camera.width * height / camera.height)))
    if height is None:
        height = max(1, int(round(camera.height * width / camera.width)))
    sx, sy = width / camera.width, height / camera.height
    return core().Camera(width, height, camera.fx * sx, camera.fy * sy, camera.cx * sx, camera.cy * sy,
                         camera.R_wc, camera.t_wc, camera.name)


class Renderer:
    """A rasterizer with reusable memory; one render (and its backward) at a time.

    ``render(...)`` returns the images; ``backward(v_rgb, v_alpha=None)`` then returns the
    gradients of a loss with respect to the attributes of the scene of that render, given
    ``v_rgb`` = dL/d(rgb) (H, W, 3) and optionally ``v_alpha`` = dL/d(alpha) (H, W). The scene's
    arrays must not be changed between the two calls.
    """

    def __init__(self):
        self._native = core().Renderer()

    def render(self, scene, camera, background=(0.0, 0.0, 0.0), width=None, height=None, rect=None,
               depth=False, sh_degree=None, subset=None, threads=0):
        """Renders ``scene`` seen by ``camera``; returns {'rgb', 'alpha'[, 'depth']}.

        background  three floats, linear RGB
        width/height  render at this resolution instead of the camera's (see :func:`scaled_camera`)
        rect        (x0, y0, x1, y1): render only pixels x0 <= x < x1, y0 <= y < y1 (identical to
                    cropping the full render); the images then have that size
        depth       also return 'depth'
        sh_degree   use SH bands up to this degree (default: all the scene has)
        subset      (K,) indices of the Gaussians to render (gradients then have K rows)
        threads     OpenMP threads (0: the default)
        """
        if not isinstance(scene, core().Scene):
            raise ValueError(f"scene: expected an arap_gs.Scene, got {type(scene).__name__}")
        camera = scaled_camera(camera, width, height)
        _check_camera(camera)
        return self._native.forward(
            scene, camera, _background(background), _rect(rect), bool(depth),
            _sh_degree(sh_degree), _subset(subset, scene.count), _threads(threads))

    def backward(self, v_rgb, v_alpha=None):
        """Gradients of the last render's loss; see the module docstring for the shapes."""
        v_rgb = _float_array(v_rgb, "v_rgb")
        if v_alpha is not None:
            v_alpha = _float_array(v_alpha, "v_alpha")
        return self._native.backward(v_rgb, v_alpha)

    @property
    def stats(self):
        """Counters of the last passes: gaussians, visible, tile_entries, evaluations, ..."""
        return self._native.stats


def render(scene, camera, background=(0.0, 0.0, 0.0), width=None, height=None, rect=None, depth=False,
           sh_degree=None, subset=None, threads=0):
    """One render of ``scene`` from ``camera`` (arguments as :meth:`Renderer.render`)."""
    return Renderer().render(scene, camera, background, width, height, rect, depth, sh_degree, subset, threads)


def render_backward(scene, camera, v_rgb, v_alpha=None, background=(0.0, 0.0, 0.0), width=None, height=None,
                    rect=None, sh_degree=None, subset=None, threads=0):
    """Gradients of a loss on the render of ``scene`` (forward and backward in one call).

    ``v_rgb`` (H, W, 3) = dL/d(rgb), ``v_alpha`` (H, W) = dL/d(alpha) or None, over the rendered
    rect. Returns the dict of gradient arrays described in the module docstring.
    """
    renderer = Renderer()
    renderer.render(scene, camera, background, width, height, rect, False, sh_degree, subset, threads)
    return renderer.backward(v_rgb, v_alpha)


def _check_camera(camera):
    if not isinstance(camera, core().Camera):
        raise ValueError(f"camera: expected an arap_gs.Camera, got {type(camera).__name__}")


def _positive_int(value, name):
    if isinstance(value, bool) or not isinstance(value, numbers.Integral) or value <= 0:
        raise ValueError(f"{name}: expected a positive integer, got {value!r}")
    return int(value)


def _background(value):
    try:
        bg = np.asarray(value, dtype=np.float64).reshape(-1)
    except (TypeError, ValueError):
        raise ValueError(f"background: expected three numbers, got {value!r}") from None
    if bg.shape != (3,) or not np.all(np.isfinite(bg)):
        raise ValueError(f"background: expected three finite numbers, got {value!r}")
    return [float(c) for c in bg]


def _rect(value):
    if value is None:
        return None
    try:
        items = list(value)
    except TypeError:
        raise ValueError(f"rect: expected (x0, y0, x1, y1), got {value!r}") from None
    if len(items) != 4 or not all(isinstance(v, numbers.Integral) and not isinstance(v, bool) for v in items):
        raise ValueError(f"rect: expected four integers (x0, y0, x1, y1), got {value!r}")
    return [int(v) for v in items]


def _sh_degree(value):
    if value is None:
        return 3
    if isinstance(value, bool) or not isinstance(value, numbers.Integral) or not 0 <= value <= 3:
        raise ValueError(f"sh_degree: expected 0..3 or None, got {value!r}")
    return int(value)


def _subset(value, count):
    if value is None:
        return None
    idx = np.asarray(value)
    if idx.ndim != 1 or not (idx.size == 0 or np.issubdtype(idx.dtype, np.integer)):
        raise ValueError(f"subset: expected a 1-D array of integer indices, got shape {idx.shape} {idx.dtype}")
    idx = np.ascontiguousarray(idx, dtype=np.int64)
    if idx.size and (idx.min() < 0 or idx.max() >= count):
        raise ValueError(f"subset: indices must lie in 0..{count - 1}")
    return idx


def _threads(value):
    if isinstance(value, bool) or not isinstance(value, numbers.Integral) or value < 0:
        raise ValueError(f"threads: expected an integer >= 0, got {value!r}")
    return int(value)


def _float_array(value, name):
    arr = np.asarray(value)
    if not np.issubdtype(arr.dtype, np.number):
        raise ValueError(f"{name}: expected a numeric array, got dtype {arr.dtype}")
    return np.ascontiguousarray(arr, dtype=np.float32)


class _CallableModule(types.ModuleType):
    """``arap_gs.render`` is both this module and its :func:`render` function: importing the submodule
    (``from arap_gs.render import Renderer``) makes Python bind the package attribute ``render`` to the
    module, so the module forwards calls to :func:`render` and ``arap_gs.render(scene, camera)`` works
    whatever was imported first."""

    def __call__(self, *args, **kwargs):
        return render(*args, **kwargs)


sys.modules[__name__].__class__ = _CallableModule
