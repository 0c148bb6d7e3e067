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

from . import _validate as check
from .cameras import resize_camera
from .native import core

__all__ = ["Renderer", "render", "render_backward"]


def _camera_at(camera, width, height):
    """``camera`` at the render size: intrinsics scaled (cameras.resize_camera); with only one of
    ``width`` / ``height`` the other keeps the aspect ratio (rounded)."""
    if width is None and height is None:
        return camera
    check.camera(camera)
    width = check.positive_int(width, "width") if width is not None else None
    height = check.positive_int(height, "height") if height is not None else None
    if width is None:
        width = max(1, int(round(camera.width * height / camera.height)))
    if height is None:
        height = max(1, int(round(camera.height * width / camera.width)))
    return resize_camera(camera, width, height)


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
               depth=False, sh_degree=None, subset=None, threads=0, out=None):
        """Renders ``scene`` seen by ``camera``; returns {'rgb', 'alpha'[, 'depth']}.

        background  three floats, linear RGB
        width/height  render at this resolution instead of the camera's (intrinsics scaled as
                    :func:`arap_gs.resize_camera` does; one of them alone keeps the aspect ratio)
        rect        (x0, y0, x1, y1): render only pixels x0 <= x < x1, y0 <= y < y1 (identical to
                    cropping the full render); the images then have that size
        depth       also return 'depth'
        sh_degree   use SH bands up to this degree (default: all the scene has)
        subset      (K,) indices of the Gaussians to render (gradients then have K rows)
        threads     OpenMP threads (0: the default)
        out         a dict returned by an earlier call with the same image size: its arrays are
                    overwritten and returned (saves allocating fresh memory in a loop)
        """
        check.scene(scene)
        camera = check.camera(_camera_at(camera, width, height))
        background = check.vector3(background, "background").tolist()
        if rect is not None:
            rect = check.integers(rect, "rect", 4, "four integers (x0, y0, x1, y1)")
        sh_degree = 3 if sh_degree is None else check.integer(sh_degree, "sh_degree", 0, 3)
        if subset is not None:
            subset = check.indices(subset, "subset", scene.count)
        threads = check.non_negative_int(threads, "threads")
        return self._native.forward(scene, camera, background, rect, bool(depth), sh_degree, subset, threads,
                                    check.optional_dict(out, "out"))

    def backward(self, v_rgb, v_alpha=None, out=None):
        """Gradients of the last render's loss; see the module docstring for the shapes.

        ``out``: a dict returned by an earlier call for as many Gaussians, whose arrays are overwritten.
        """
        v_rgb = check.numeric_array(v_rgb, "v_rgb")
        if v_alpha is not None:
            v_alpha = check.numeric_array(v_alpha, "v_alpha")
        return self._native.backward(v_rgb, v_alpha, check.optional_dict(out, "out"))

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
