"""``refine DEFORMED.ply --original ORIGINAL.ply -o OUT.ply``: appearance refinement after an edit.

Fine-tunes the Gaussians that moved between ORIGINAL and DEFORMED against images enhanced by an
image prior (paper, section 3.3; docs/refinement.md). Supervision comes from a dataset
(``--cameras`` and ``--images``) or, without one, from renders of the original scene seen by
``--orbit`` cameras around the edit. Nothing is written unless the whole run succeeds.
"""

import math
import os
import sys
import time

from ._util import add_max_gaussians


def add_parser(sub):
    p = sub.add_parser(
        "refine",
        help="fine-tune the appearance of an edited scene with an image prior",
        description=__doc__.split("\n\n", 1)[1],
    )
    p.add_argument("deformed", metavar="DEFORMED", help="the edited scene (any splat format)")
    p.add_argument("--original", metavar="ORIGINAL", required=True, help="the scene before the edit")
    add_max_gaussians(p)
    p.add_argument("-o", "--output", metavar="OUT", required=True,
                   help="where to write the refined scene (its name picks the format)")
    p.add_argument("--report", metavar="REPORT.json", help="write losses, PSNRs and timings here")
    views = p.add_argument_group("views")
    views.add_argument("--cameras", metavar="FILE", help="dataset cameras (COLMAP, transforms.json, cameras.json)")
    views.add_argument("--images", metavar="DIR", help="the dataset's images (I_gt); default: renders of the original")
    views.add_argument("--orbit", metavar="N", type=int, default=24, help="without --cameras: N orbit views (24)")
    views.add_argument("--size", metavar="PX", type=int, default=256, help="orbit image size in pixels (256)")
    views.add_argument("--up", metavar="X,Y,Z", default="0,-1,0",
                       help="the scene's up direction for orbit views (0,-1,0: y-down COLMAP; 0,0,1: z-up)")
    opt = p.add_argument_group("refinement")
    opt.add_argument("--prior", metavar="SPEC", default="esrgan",
                     help="esrgan[:slim|medium|thick|PATH], realesrgan[:general|x4plus|PATH.param] (x4), "
                          "torchscript:PATH, command:TEMPLATE or none (esrgan)")
    opt.add_argument("--prior-scale", metavar="K", type=int, default=1,
                     help="command priors: output size / input size (1)")
    opt.add_argument("--prior-resolution", choices=("full", "half", "reduced"), default="full",
                     help="the prior enhances the render at the view's resolution (output averaged back; "
                          "default), that render averaged to half size (even scales), or a render at "
                          "1/scale of it")
    opt.add_argument("--prior-blend", metavar="B", type=float, default=0.5,
                     help="I_sr = B x the prior's output + (1 - B) x the render, in [0, 1] (0.5)")
    opt.add_argument("--iterations", metavar="K", type=int, help="default: 800-2000 by scene size")
    opt.add_argument("--update-every", metavar="T", type=int, default=0,
                     help="iterations between dataset updates; 0 (the default): each view is enhanced once, "
                          "at the start (10: the paper's iterative update)")
    opt.add_argument("--views-per-update", metavar="N", type=int, default=1, help="views per update (1)")
    opt.add_argument("--move-threshold", metavar="D", type=float,
                     help="displacement that marks a Gaussian as moved (default 1e-3 x scene diagonal)")
    opt.add_argument("--mask-dilation", metavar="PX", type=int, help="dilation of the mask M in pixels")
    opt.add_argument("--split-spread", metavar="F", type=float,
                     help="first split the moved Gaussians whose spacing or longest axis the edit grew by F "
                          "(e.g. 1.3; the 3DGS split rule, rows appended: the output has more Gaussians)")
    opt.add_argument("--background", metavar="R,G,B", default="0,0,0", help="render background (0,0,0)")
    opt.add_argument("--eval-every", metavar="K", type=int, default=0, help="also measure PSNRs every K iterations")
    opt.add_argument("--seed", type=int, default=0)
    opt.add_argument("--threads", type=int, default=0, help="0: OMP_NUM_THREADS or all available CPUs")
    p.add_argument("-q", "--quiet", action="store_true", help="no progress on stderr")
    return p


def _check_output_folder(path):
    folder = os.path.dirname(os.path.abspath(path))
    if not os.path.isdir(folder):
        raise ValueError(f"{path}: the output folder {folder} does not exist")
    if not os.access(folder, os.W_OK):
        raise ValueError(f"{path}: the output folder {folder} is not writable")


def _progress_printer(quiet):
    last = [0.0]

    def progress(iteration, iterations, loss, seconds_left):
        now = time.monotonic()
        if not quiet and (now - last[0] > 2 or iteration == iterations):
            last[0] = now
            print(f"refine: {iteration}/{iterations}  loss {loss:.5f}  {seconds_left:.0f} s left", file=sys.stderr)
        return False

    return progress


def _json_ready(value):
    if isinstance(value, float) and not math.isfinite(value):
        return None
    if isinstance(value, dict):
        return {k: _json_ready(v) for k, v in value.items()}
    if isinstance(value, (list, tuple)):
        return [_json_ready(v) for v in value]
    return value


def _db(value):
    return "n/a" if value is None else f"{value:.2f} dB"


def run(args):
    from ..refinement import load_prior, refine
    from ..scene import load_splats, save_splats
    from .._validate import comma_separated_numbers
    from ._util import check_output_path, write_json

    t0 = time.perf_counter()
    for path in (args.output, args.report):
        if path:
            _check_output_folder(path)
            check_output_path(path, args.deformed, args.original)
    if args.images and not args.cameras:
        raise ValueError("--images needs --cameras (the dataset's camera file)")
    deformed = load_splats(args.deformed, max_gaussians=args.max_gaussians)
    original = load_splats(args.original, max_gaussians=args.max_gaussians)
    prior = load_prior(args.prior, command_scale=args.prior_scale)
    settings = dict(update_every=args.update_every, views_per_update=args.views_per_update,
                    background=comma_separated_numbers(args.background, 3, "--background"), eval_every=args.eval_every,
                    threads=args.threads, prior_resolution=args.prior_resolution,
                    prior_blend=args.prior_blend)
    if args.move_threshold is not None:
        settings["move_threshold"] = args.move_threshold
    if args.mask_dilation is not None:
        settings["mask_dilation"] = args.mask_dilation
    if args.split_spread is not None:
        settings["split_spread"] = args.split_spread
    t_load = time.perf_counter()
    refined, report = refine(
        deformed, original, cameras=args.cameras, images=args.images, orbit=args.orbit, size=args.size,
        up=comma_separated_numbers(args.up, 3, "--up"), prior=prior, iterations=args.iterations, seed=args.seed,
        progress=_progress_printer(args.quiet), **settings)
    t_refine = time.perf_counter()
    save_splats(refined, args.output)
    report["seconds"]["load"] = t_load - t0
    report["seconds"]["save"] = time.perf_counter() - t_refine
    report["inputs"] = {"deformed": args.deformed, "original": args.original, "cameras": args.cameras,
                        "images": args.images, "output": args.output}
    if args.report:
        write_json(args.report, _json_ready(report))
    first, last = report["evaluations"][0], report["evaluations"][-1]
    if not args.quiet:
        if "split_gaussians" in report:
            print(f"refine: {report['split_gaussians']} moved Gaussians split in two (rows appended)", file=sys.stderr)
        print(f"refine: {report['optimised_gaussians']} Gaussians refined in {report['iterations_run']} iterations; "
              f"masked PSNR {_db(first['psnr_masked'])} -> {_db(last['psnr_masked'])}; wrote {args.output}",
              file=sys.stderr)
    return 0
