"""``render SCENE (--camera FILE --index I | --orbit N) -o OUT.png``: renders a scene to images.

With ``--camera`` one camera of a dataset (COLMAP model folder, transforms.json or cameras.json)
is rendered; with ``--orbit N`` N cameras on a ring around the scene are, each to a numbered
image beside OUT (``OUT_000.png``, ``OUT_001.png``, ...). The renderer is the native CPU splat
rasterizer (docs/rendering.md). Images are written through a temporary name and renamed.
"""

import json
import os
import sys

import numpy as np

from ._util import add_max_gaussians


def add_parser(sub):
    p = sub.add_parser(
        "render",
        help="render a scene from a dataset camera or from orbit cameras to PNG/JPEG/EXR",
        description=__doc__.split("\n\n", 1)[1],
    )
    p.add_argument("scene", metavar="SCENE", help="a splat scene: PLY, compressed PLY, .splat, SPZ, SOG or glTF")
    p.add_argument("-o", "--output", metavar="OUT.png", required=True,
                   help="image to write (.png, .jpg, .exr); with --orbit the stem of the numbered images")
    views = p.add_mutually_exclusive_group(required=True)
    views.add_argument("--camera", metavar="CAMERAS_FILE",
                       help="dataset cameras: COLMAP model folder, transforms.json or cameras.json")
    views.add_argument("--orbit", metavar="N", type=int, help="render N cameras on a ring around the scene")
    p.add_argument("--index", metavar="I", type=int, help="with --camera: which camera (0)")
    p.add_argument("--width", metavar="W", type=int,
                   help="image width (default: the camera's; orbit: 512, or --height)")
    p.add_argument("--height", metavar="H", type=int,
                   help="image height (default: the camera's aspect ratio kept; orbit: --width, square)")
    p.add_argument("--background", metavar="R,G,B", default="0,0,0", help="background colour, linear RGB (0,0,0)")
    p.add_argument("--up", metavar="X,Y,Z", default="0,-1,0",
                   help="orbit: the scene's up direction (0,-1,0: y-down COLMAP/3DGS; 0,0,1: z-up)")
    p.add_argument("--elevation", metavar="DEG", type=float, default=15.0, help="orbit elevation in degrees (15)")
    p.add_argument("--fov", metavar="DEG", type=float, default=50.0, help="orbit horizontal field of view (50)")
    add_max_gaussians(p)
    p.add_argument("-q", "--quiet", action="store_true", help="no progress on stderr")
    return p


def orbit_views(scene, count, width, height, up, elevation, fov):
    """``count`` cameras on a ring around the central 98 % of the Gaussians (floaters far from
    the subject would otherwise push the ring away from it)."""
    from ..cameras import orbit_cameras, orbit_radius

    means = np.asarray(scene.means, dtype=np.float64)
    if len(means) == 0:
        raise ValueError("--orbit: the scene has no Gaussians to frame")
    lo, hi = np.percentile(means, 1, axis=0), np.percentile(means, 99, axis=0)
    radius = orbit_radius(lo, hi, fov_x_deg=fov, width=width, height=height)
    return orbit_cameras(0.5 * (lo + hi), radius, count=count, elevations_deg=(elevation,), width=width,
                         height=height, fov_x_deg=fov, up=up)


def numbered_paths(output, count):
    stem, ext = os.path.splitext(output)
    digits = max(3, len(str(count - 1)))
    return [f"{stem}_{i:0{digits}d}{ext}" for i in range(count)]


def run(args):
    from ..cameras import load_cameras
    from ..images import image_io_error, write_image
    from ..rendering import Renderer
    from ..scene import load_splats
    from .._validate import comma_separated_numbers, positive_int
    from ._util import StageProgress, check_output_path

    reason = image_io_error()
    if reason:
        print(f"arap_gs render: error: {reason}", file=sys.stderr)
        return 1
    ext = os.path.splitext(args.output)[1].lower()
    if ext not in (".png", ".jpg", ".jpeg", ".exr"):
        raise ValueError(f"{args.output}: the extension must be .png, .jpg, .jpeg or .exr")
    for name in ("width", "height"):
        if getattr(args, name) is not None:
            positive_int(getattr(args, name), f"--{name}")
    background = comma_separated_numbers(args.background, 3, "--background")
    check_output_path(args.output, args.scene)

    progress = StageProgress(args.quiet)
    progress("load scene", 0.0)
    scene = load_splats(args.scene, max_gaussians=args.max_gaussians)
    if args.orbit is not None:
        if args.index is not None:
            raise ValueError("--index selects a dataset camera; it cannot be used with --orbit")
        positive_int(args.orbit, "--orbit")
        # Square views unless told otherwise; one of --width/--height alone gives both.
        width = args.width or args.height or 512
        height = args.height or width
        up = comma_separated_numbers(args.up, 3, "--up")
        cameras = orbit_views(scene, args.orbit, width, height, up, args.elevation, args.fov)
        paths = numbered_paths(args.output, len(cameras))
        size = {}
    else:
        cameras, _ = load_cameras(args.camera)
        args.index = 0 if args.index is None else args.index
        if not 0 <= args.index < len(cameras):
            raise ValueError(f"--index: {args.camera} has {len(cameras)} cameras, index {args.index} is out of range")
        cameras, paths = [cameras[args.index]], [args.output]
        size = {"width": args.width, "height": args.height}
    for path in paths:
        check_output_path(path, args.scene)

    renderer = Renderer()
    written = []
    for i, (camera, path) in enumerate(zip(cameras, paths)):
        progress("render", i / len(cameras))
        out = renderer.render(scene, camera, background=background, **size)
        write_image(np.clip(out["rgb"], 0.0, 1.0), path)
        written.append({"path": path, "camera": camera.name, "width": int(out["rgb"].shape[1]),
                        "height": int(out["rgb"].shape[0])})
    print(json.dumps({"scene": args.scene, "images": written}, indent=2))
    return 0
