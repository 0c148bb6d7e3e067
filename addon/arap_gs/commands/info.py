"""``info SCENE.ply``: prints a JSON summary of a scene."""

import json


def add_parser(sub):
    p = sub.add_parser("info", help="print a JSON summary of a scene (count, SH degree, bounds)")
    p.add_argument("scene", metavar="SCENE.ply")
    p.add_argument("--drop-nonfinite", action="store_true", help="drop Gaussians with NaN/Inf values")
    return p


def run(args):
    from ..scene import load_ply, scene_info

    scene, read = load_ply(args.scene, drop_nonfinite=args.drop_nonfinite, return_info=True)
    info = scene_info(scene, path=args.scene)
    info["format"] = read["format"]
    info["dropped_nonfinite"] = read["dropped_nonfinite"]
    print(json.dumps(info, indent=2))
    return 0
