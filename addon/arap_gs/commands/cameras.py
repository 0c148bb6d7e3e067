"""``cameras PATH``: prints a JSON summary of a camera file or dataset folder."""

import collections
import json
import sys

import numpy as np


def add_parser(sub):
    p = sub.add_parser(
        "cameras",
        help="summarise a camera file: COLMAP model, transforms.json or cameras.json (JSON)",
        description="Loads the cameras of PATH (a COLMAP sparse folder or dataset folder, transforms.json, or a "
        "3DGS cameras.json) and prints their count, image sizes, intrinsics, centres and every warning "
        "(approximated distortion).",
    )
    p.add_argument("path", metavar="PATH")
    p.add_argument("--images", metavar="DIR", help="folder of the images (default: the format's usual place)")
    p.add_argument(
        "--require-images", action="store_true", help="fail when an image is missing or its size differs"
    )
    return p


def _range(values):
    return [float(np.min(values)), float(np.max(values))]


def summarise(cameras, info):
    from ..cameras import estimate_up

    centers = np.array([c.center for c in cameras])
    sizes = collections.Counter(f"{c.width}x{c.height}" for c in cameras)
    summary = {
        "source": info["source"],
        "format": info["format"],
        "count": len(cameras),
        "sizes": dict(sizes),
        "intrinsics": {k: _range([getattr(c, k) for c in cameras]) for k in ("fx", "fy", "cx", "cy")},
        "centers": {"min": centers.min(axis=0).tolist(), "max": centers.max(axis=0).tolist(),
                    "mean": centers.mean(axis=0).tolist()},
        "images_found": sum(1 for p in info["image_paths"] if p),
        "warnings": info["warnings"],
    }
    try:
        summary["estimated_up"] = estimate_up(cameras).tolist()
    except ValueError:
        summary["estimated_up"] = None
    return summary


def run(args):
    from ..cameras import load_cameras

    cameras, info = load_cameras(args.path, images_dir=args.images, require_images=args.require_images)
    for warning in info["warnings"]:
        print(f"arap_gs cameras: warning: {warning}", file=sys.stderr)
    print(json.dumps(summarise(cameras, info), indent=2))
    return 0
