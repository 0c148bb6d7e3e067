"""``info SCENE``: prints a JSON summary of a scene (any splat format)."""

import json

from ._util import add_max_gaussians


def add_parser(sub):
    p = sub.add_parser("info", help="print a JSON summary of a scene (count, SH degree, bounds)")
    p.add_argument("scene", metavar="SCENE", help="a splat scene: PLY, compressed PLY, .splat, SPZ, SOG or glTF")
    p.add_argument("--lod-level", metavar="L", type=int, help="SOG level-of-detail sets: the level (default finest)")
    p.add_argument("--drop-nonfinite", action="store_true", help="drop Gaussians with NaN/Inf values")
    add_max_gaussians(p)
    return p


def run(args):
    from ..scene import load_splats, scene_info

    scene, read = load_splats(args.scene, drop_nonfinite=args.drop_nonfinite, lod_level=args.lod_level,
                              max_gaussians=args.max_gaussians,
                              return_info=True)
    info = scene_info(scene, path=args.scene)
    info.update(read)
    print(json.dumps(info, indent=2))
    return 0
