"""``metrics A.png B.png``: prints PSNR and SSIM of two images as JSON."""

import json


def add_parser(sub):
    p = sub.add_parser(
        "metrics",
        help="print PSNR and SSIM of two images (JSON)",
        description="PSNR (data range 1) and SSIM (the 3DGS definition: 11x11 Gaussian window, sigma 1.5, "
        "zero padding) of image A against image B, on RGB values as stored (alpha is ignored).",
    )
    p.add_argument("a", metavar="A", help="first image (PNG, JPEG or EXR)")
    p.add_argument("b", metavar="B", help="second image, same size")
    return p


def run(args):
    from ..images import read_image
    from ..metrics import mse, psnr, ssim

    a, info_a = read_image(args.a, return_info=True)
    b, info_b = read_image(args.b, return_info=True)
    if a.shape != b.shape:
        raise ValueError(
            f"images differ in size: {args.a} is {a.shape[1]}x{a.shape[0]}, {args.b} is {b.shape[1]}x{b.shape[0]}"
        )
    value = psnr(a, b)
    result = {
        "a": args.a,
        "b": args.b,
        "width": a.shape[1],
        "height": a.shape[0],
        # JSON has no infinity: identical images give null and "identical": true.
        "psnr": None if value == float("inf") else value,
        "mse": mse(a, b),
        "ssim": ssim(a, b),
        "identical": value == float("inf"),
    }
    notes = [f"{path}: alpha channel ignored" for path, info in ((args.a, info_a), (args.b, info_b)) if info["has_alpha"]]
    if notes:
        result["notes"] = notes
    print(json.dumps(result, indent=2))
    return 0
