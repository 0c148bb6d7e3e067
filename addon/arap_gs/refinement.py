"""Appearance refinement after a deformation (paper, section 3.3), and its image priors.

After an ARAP deformation the geometry is right but opacity, colour and scale are not adapted
to it. :func:`refine` fine-tunes the Gaussians that moved with the 3DGS loss against
supervision images, which the iterative dataset update replaces view by view with
``I_merge = M * I_sr + (1 - M) * I_gt``: I_sr is an image prior's enhancement of the current
render, I_gt the dataset image (or, without a dataset, the render of the *original* scene), M
the dilated footprint of the moved Gaussians. Gaussians that did not move are never written.
See docs/refinement.md.

Image priors are chosen by a spec string:

    esrgan                      UpscalerJS ESRGAN x2, slim size (the default)
    esrgan:slim|medium|thick    the three published sizes, from the model cache
    esrgan:PATH                 a TensorFlow.js layers-model model.json of that family
    realesrgan                  Real-ESRGAN x4, realesr-general-x4v3 (= realesrgan:general)
    realesrgan:general|x4plus   realesr-general-x4v3 or RealESRGAN_x4plus (ncnn files), from the model cache
    realesrgan:PATH.param       an ncnn model of those layers, its .bin beside it
    torchscript:PATH            a TorchScript module: (1, 3, h, w) in [0, 1] -> (1, 3, s*h, s*w)
    command:TEMPLATE            a program enhancing a folder: {in} and {out} are replaced by
                                folders (renders in as view_000.png ..., same names out)
    none                        no enhancement (the paper's ablation)

The ESRGAN models are fetched by ``scripts/setup.sh`` (``npm pack``) into the model cache,
``$ARAPGS_MODEL_CACHE`` or ``<source tree>/.cache/models``; nothing is downloaded at run
time. libtorch is loaded only when a function here is called.
"""

import os
import pathlib
import time

import numpy as np

from . import _validate as check
from ._validate import non_negative_int as _non_negative_int
from ._validate import positive_int as _positive_int
from .densify import split_spread
from .moved_gaussians import check_edit_pair, moved_mask
from .native import refine_core

__all__ = ["refine", "load_prior", "model_cache_dir", "orbit_around_edit", "moved_mask"]

ESRGAN_SIZES = ("slim", "medium", "thick")


def model_cache_dir():
    """The folder the set-up fetches pretrained models into (may not exist)."""
    env = os.environ.get("ARAPGS_MODEL_CACHE")
    if env:
        return pathlib.Path(env)
    return pathlib.Path(__file__).resolve().parents[2] / ".cache" / "models"


def load_prior(spec="esrgan", model_cache=None, command_scale=1):
    """Loads the image prior named by ``spec`` (see the module docstring).

    Returns an object with ``description``, ``scale`` (output size / input size)
    and ``enhance(images)``: a list of (h, w, 3) float32 RGB in [0, 1] -> a list of
    (scale*h, scale*w, 3). Raises ValueError naming the spec for an unknown kind,
    a missing model (saying how to fetch it), or a model that cannot be loaded or
    breaks the contract; ``command_scale`` is the output/input size of a command prior.
    """
    if not isinstance(spec, str) or not spec:
        raise ValueError(f"prior: expected a spec string such as 'esrgan', got {spec!r}")
    scale = _positive_int(command_scale, "prior_scale")
    cache = os.fspath(model_cache if model_cache is not None else model_cache_dir())
    return refine_core().Prior(spec, cache, scale)


def orbit_around_edit(deformed, original, count=24, size=256, up=(0.0, -1.0, 0.0), threshold=None, margin=1.15,
                      fov_x_deg=50.0):
    """Cameras on two rings (15 and 45 degrees of elevation) around the edited region: the box of the
    moved Gaussians before and after the edit, filling the view ``1/margin``.

    ``up`` is the scene's up direction ((0, -1, 0) for y-down COLMAP captures, (0, 0, 1) for z-up).
    """
    from .cameras import orbit_cameras, orbit_radius

    count = _positive_int(count, "orbit")
    size = _positive_int(size, "size")
    moved = moved_mask(deformed, original, threshold)
    if not moved.any():
        raise ValueError("orbit: no Gaussian moved, so there is no edited region to orbit around")
    points = np.concatenate([original.means[moved], deformed.means[moved]]).astype(np.float64)
    lo, hi = points.min(axis=0), points.max(axis=0)
    center = 0.5 * (lo + hi)
    radius = orbit_radius(lo, hi, fov_x_deg, size, size, margin)
    low = (count + 1) // 2
    cams = list(orbit_cameras(center, radius, low, (15.0,), size, size, fov_x_deg, up))
    if count - low:
        cams += orbit_cameras(center, radius, count - low, (45.0,), size, size, fov_x_deg, up, 180.0 / count)
    return cams


def refine(deformed, original, cameras=None, images=None, *, orbit=24, size=256, up=(0.0, -1.0, 0.0),
           prior="esrgan", iterations=None, out=None, progress=None, seed=0, model_cache=None, prior_scale=1,
           keep_images=False, **settings):
    """Refines the appearance of the Gaussians that moved; returns ``(refined_scene, report)``.

    deformed     the edited scene (an :class:`arap_gs.Scene`; not modified unless ``out`` is it)
    original     the scene before the edit (same Gaussians, row-aligned)
    cameras      list of :class:`arap_gs.Camera`, or a dataset path for :func:`arap_gs.load_cameras`;
                 None: ``orbit`` cameras of ``size`` x ``size`` around the edit (see
                 :func:`orbit_around_edit`; ``up`` is the scene's up direction)
    images       I_gt: a list of (H, W, 3) images (float in [0, 1], uint8 or uint16), one per camera,
                 or a folder holding the cameras' image files; None: renders of ``original``
    prior        an image prior spec (module docstring) or a loaded prior
    iterations   default: by scene size, 800 (<= 500k Gaussians) to 2000 (>= 3M), as in the paper
    out          the Scene to write into (default: a copy of ``deformed``)
    progress     callable(iteration, iterations, loss, seconds_left); returning True stops after that
                 iteration, and the result holds the last completed step (report["cancelled"])
    seed         seeds the view order; the result is deterministic on one machine for a given seed
    keep_images  add report["images"]: per view camera, gt, supervision (final I_merge), mask, rect
    settings     further settings (docs/refinement.md): update_every (0: each view enhanced once,
                 at the start; 10: the paper's iterative update), views_per_update (1),
                 initial_update (True), move_threshold, mask_alpha (0.05), mask_dilation, context,
                 prior_resolution ('full', 'half' or 'reduced'), prior_blend (0.5),
                 lambda_dssim (0.2), lr_position_init, lr_position_final, lr_f_dc, lr_f_rest,
                 lr_opacity, lr_scaling, lr_rotation, scene_extent, background, eval_every, threads,
                 split_spread (off; e.g. 1.3: first split the moved Gaussians whose spacing or longest
                 axis the edit grew by that factor, arap_gs.split_spread; the result then has
                 report["split_gaussians"] more rows, appended after the deformed scene's rows)

    The report holds per-iteration ``loss``, ``evaluations`` (masked and unmasked PSNR against the
    supervision before, during with ``eval_every``, and after), ``seconds`` per stage, and counts.
    Raises ValueError for bad input or settings, a missing or failing prior, nothing moved, or no
    camera seeing the moved Gaussians; ``out`` is then unchanged.
    """
    t0 = time.perf_counter()
    check_edit_pair(deformed, original)
    if iterations is not None:
        settings["iterations"] = _positive_int(iterations, "iterations")
    settings["seed"] = _non_negative_int(seed, "seed")
    split_rows = None
    spread = settings.pop("split_spread", None)
    if spread is not None:
        if out is not None:
            raise ValueError("out: split_spread adds Gaussians, so the result cannot be written into an existing "
                             "scene; pass out=None and use the returned scene")
        deformed, original, split_rows = split_spread(deformed, original, spread,
                                                      moved_mask(deformed, original, settings.get("move_threshold")),
                                                      settings["seed"])
    if isinstance(prior, str):
        prior = load_prior(prior, model_cache, prior_scale)
    elif not isinstance(prior, refine_core().Prior):
        raise ValueError(f"prior: expected a spec string or a loaded prior, got {type(prior).__name__}")
    t_prior = time.perf_counter()
    cameras, gt = _supervision(deformed, original, cameras, images, orbit, size, up, settings.get("move_threshold"))
    if out is not None:
        check_edit_pair(deformed, out, "out")
    # The engine refines a copy, so that an error part-way (a failing prior, say) leaves `out`
    # (which may be `deformed` itself) as it was; the result is copied in once the run is done.
    work = deformed.copy()
    t_inputs = time.perf_counter()
    report = refine_core().refine(work, original, cameras, gt, prior, settings, progress, bool(keep_images))
    if out is None:
        out = work
    else:
        _copy_scene(work, out)
    report["seconds"]["load_prior"] = t_prior - t0
    report["seconds"]["inputs"] = t_inputs - t_prior
    report["parameters"] = {k: v for k, v in settings.items()}
    report["parameters"]["prior"] = prior.description
    if split_rows is not None:
        report["parameters"]["split_spread"] = float(spread)
        report["split_gaussians"] = int(len(split_rows))  # each added one row, after the original rows
    return out, report


def _supervision(deformed, original, cameras, images, orbit, size, up, threshold):
    """(cameras, I_gt images or None) from the arguments of :func:`refine`."""
    from . import cameras as cameras_module

    if cameras is None:
        if images is not None:
            raise ValueError("images: given without cameras; pass the dataset's cameras as well")
        return orbit_around_edit(deformed, original, orbit, size, up, threshold), None
    if isinstance(cameras, (str, os.PathLike)):
        images_dir = images if isinstance(images, (str, os.PathLike)) else None
        cameras, info = cameras_module.load_cameras(cameras, images_dir, require_images=images_dir is not None)
        if images_dir is not None:
            images = info["image_paths"]
    cameras = list(cameras)
    if not cameras:
        raise ValueError("cameras: the list is empty")
    for i, c in enumerate(cameras):
        check.camera(c, f"cameras[{i}]")
    if images is None:
        return cameras, None
    if isinstance(images, (str, os.PathLike)):
        images = [pathlib.Path(images) / c.name for c in cameras]
    return cameras, [_gt_image(im, i) for i, im in enumerate(images)]


def _gt_image(image, index):
    from ._image_arrays import as_float_image

    if isinstance(image, (str, os.PathLike)):
        from .images import read_image

        image = read_image(image)
    a = as_float_image(image, f"images[{index}]")
    if a.ndim != 3 or a.shape[2] not in (3, 4):
        raise ValueError(f"images[{index}]: expected an (H, W, 3) RGB image, got shape {a.shape}")
    return np.ascontiguousarray(np.clip(a[..., :3], 0.0, 1.0))


def _copy_scene(src, dst):
    for name in ("means", "f_dc", "f_rest", "opacity", "log_scales", "rotations"):
        setattr(dst, name, getattr(src, name))


