"""SSIM / PSNR timing against peers measured in the same run.

Peers: the 3DGS training implementation (torch conv2d, padding 5, grouped) on
the CPU, and a scipy.ndimage float64 reference. Writes JSON (medians of
--repeats runs, milliseconds) to stdout or --out.

    PYTHONPATH=addon /usr/bin/python3 bench/ssim_bench.py --sizes 512 1024
"""

import argparse
import json
import os
import platform
import statistics
import sys
import time

import numpy as np

sys.path.insert(0, os.path.join(os.path.dirname(__file__), "..", "addon"))
import arap_gs  # noqa: E402


def median_ms(fn, repeats):
    fn()  # warm-up (first touch of buffers, thread start)
    times = []
    for _ in range(repeats):
        t = time.perf_counter()
        fn()
        times.append((time.perf_counter() - t) * 1e3)
    return statistics.median(times)


def torch_3dgs_ssim():
    """The 3DGS `ssim` (utils/loss_utils.py) re-typed for the CPU, or None without torch."""
    try:
        import torch
        import torch.nn.functional as F
    except ImportError:
        return None
    g = torch.exp(-((torch.arange(11, dtype=torch.float32) - 5) ** 2) / (2 * 1.5**2))
    g = g / g.sum()
    window = (g[:, None] @ g[None, :])[None, None].expand(3, 1, 11, 11).contiguous()

    def ssim(a, b):
        mu1 = F.conv2d(a, window, padding=5, groups=3)
        mu2 = F.conv2d(b, window, padding=5, groups=3)
        s11 = F.conv2d(a * a, window, padding=5, groups=3) - mu1 * mu1
        s22 = F.conv2d(b * b, window, padding=5, groups=3) - mu2 * mu2
        s12 = F.conv2d(a * b, window, padding=5, groups=3) - mu1 * mu2
        c1, c2 = 0.01**2, 0.03**2
        m = ((2 * mu1 * mu2 + c1) * (2 * s12 + c2)) / ((mu1 * mu1 + mu2 * mu2 + c1) * (s11 + s22 + c2))
        return m.mean()

    return torch, ssim


def scipy_ssim(a, b):
    from scipy.ndimage import correlate1d

    g = np.exp(-((np.arange(11) - 5) ** 2) / (2 * 1.5**2))
    g /= g.sum()

    def blur(x):
        return correlate1d(correlate1d(x, g, axis=0, mode="constant"), g, axis=1, mode="constant")

    a = a.astype(np.float64).transpose(2, 0, 1)
    b = b.astype(np.float64).transpose(2, 0, 1)
    total = 0.0
    for x, y in zip(a, b):
        m1, m2 = blur(x), blur(y)
        s11, s22, s12 = blur(x * x) - m1 * m1, blur(y * y) - m2 * m2, blur(x * y) - m1 * m2
        c1, c2 = 0.01**2, 0.03**2
        total += (((2 * m1 * m2 + c1) * (2 * s12 + c2)) / ((m1 * m1 + m2 * m2 + c1) * (s11 + s22 + c2))).sum()
    return total / a.size


def bench_size(size, repeats, rng):
    a = rng.random((size, size, 3), dtype=np.float32)
    b = np.clip(a + 0.05 * rng.standard_normal(a.shape), 0, 1).astype(np.float32)
    row = {"size": size,
           "ssim_ms": median_ms(lambda: arap_gs.ssim(a, b), repeats),
           "ssim_forward_backward_ms": median_ms(lambda: arap_gs.ssim_backward(a, b), repeats),
           "psnr_ms": median_ms(lambda: arap_gs.psnr(a, b), repeats),
           "peer_scipy_float64_ssim_ms": median_ms(lambda: scipy_ssim(a, b), max(3, repeats // 3))}
    peer = torch_3dgs_ssim()
    if peer is not None:
        torch, ssim = peer
        ta = torch.from_numpy(a.transpose(2, 0, 1).copy())[None]
        tb = torch.from_numpy(b.transpose(2, 0, 1).copy())[None]
        row["peer_torch_3dgs_ssim_ms"] = median_ms(lambda: ssim(ta, tb), repeats)

        def torch_fwd_bwd():
            x = ta.clone().requires_grad_(True)
            ssim(x, tb).backward()

        row["peer_torch_3dgs_ssim_forward_backward_ms"] = median_ms(torch_fwd_bwd, repeats)
        row["torch_threads"] = torch.get_num_threads()
        row["ratio_ssim_vs_torch"] = row["ssim_ms"] / row["peer_torch_3dgs_ssim_ms"]
        row["ratio_forward_backward_vs_torch"] = (
            row["ssim_forward_backward_ms"] / row["peer_torch_3dgs_ssim_forward_backward_ms"])
    row["ratio_ssim_vs_scipy"] = row["ssim_ms"] / row["peer_scipy_float64_ssim_ms"]
    return row


def main():
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--sizes", type=int, nargs="+", default=[256, 512, 1024])
    parser.add_argument("--repeats", type=int, default=9)
    parser.add_argument("--out", help="JSON file to write (default: stdout)")
    args = parser.parse_args()
    rng = np.random.default_rng(0)
    result = {"benchmark": "ssim", "machine": platform.processor() or platform.machine(),
              "cpus": os.cpu_count(), "omp_num_threads": os.environ.get("OMP_NUM_THREADS"),
              "load_average_1min": os.getloadavg()[0], "repeats": args.repeats,
              "results": [bench_size(s, args.repeats, rng) for s in args.sizes]}
    text = json.dumps(result, indent=2)
    if args.out:
        with open(args.out, "w") as f:
            f.write(text + "\n")
    print(text)


if __name__ == "__main__":
    main()
