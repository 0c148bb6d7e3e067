"""Peer of the refinement benchmark: the same fine-tuning step written in Python, the way one would
without a native loop: PyTorch (Debian's python3-torch) for the loss and Adam, arap_gs.Renderer for
the render and its backward, numpy in between, the scene's moved rows copied in every iteration.

    python3 bench/refine_python_peer.py CONFIG.json      (prints one JSON line)

CONFIG: original, deformed (PLY paths), size, views, up, iterations, threads, rects (per view).
Same views, rects and loss (0.8 L1 + 0.2 (1 - SSIM), the 3DGS SSIM with a 2D 11x11 window) as
arap_gs.refine, and its initial Adam learning rates for means, log-scales, rotations, opacity and
f_dc. It differs from it in that it has no dataset update, no decay of the position learning rate
and no f_rest group (the SH bands stay fixed), which make its step cheaper, and in that it renders
every Gaussian over the rect rather than the culled set, which makes it dearer.
"""

import json
import os
import statistics
import sys
import time

import numpy as np
import torch
import torch.nn.functional as F

sys.path.insert(0, os.path.join(os.path.dirname(os.path.dirname(os.path.abspath(__file__))), "addon"))
import arap_gs  # noqa: E402

NAMES = ("means", "log_scales", "rotations", "opacity", "f_dc")


def ssim(a, b):
    """The 3DGS reference SSIM (utils/loss_utils.py): 2D Gaussian window, zero padding."""
    g = torch.exp(-((torch.arange(11, dtype=torch.float32) - 5) ** 2) / (2 * 1.5 ** 2))
    g = g / g.sum()
    w = (g[:, None] @ g[None, :]).expand(3, 1, 11, 11).contiguous()
    x, y = a.permute(2, 0, 1)[None], b.permute(2, 0, 1)[None]
    blur = lambda t: F.conv2d(t, w, padding=5, groups=3)  # noqa: E731
    mx, my = blur(x), blur(y)
    vx, vy, cxy = blur(x * x) - mx * mx, blur(y * y) - my * my, blur(x * y) - mx * my
    c1, c2 = 0.01 ** 2, 0.03 ** 2
    return (((2 * mx * my + c1) * (2 * cxy + c2)) / ((mx * mx + my * my + c1) * (vx + vy + c2))).mean()


def main(config_path):
    cfg = json.load(open(config_path))
    torch.set_num_threads(cfg["threads"])
    original, deformed = arap_gs.load_ply(cfg["original"]), arap_gs.load_ply(cfg["deformed"])
    rows = np.nonzero(arap_gs.moved_mask(deformed, original))[0]
    cams = arap_gs.orbit_around_edit(deformed, original, count=cfg["views"], size=cfg["size"], up=cfg["up"])
    rects = [tuple(r) for r in cfg["rects"]]
    used = [v for v, r in enumerate(rects) if r[2] > r[0]]
    targets = {v: torch.from_numpy(np.clip(arap_gs.render(original, cams[v], rect=rects[v])["rgb"], 0, 1))
               for v in used}
    scene = deformed.copy()
    params = {n: torch.tensor(np.array(getattr(deformed, n)[rows]), requires_grad=True) for n in NAMES}
    extent = cfg["scene_extent"]
    lrs = {"means": 1.6e-4 * extent, "log_scales": 5e-3, "rotations": 1e-3, "opacity": 0.05, "f_dc": 2.5e-3}
    adam = torch.optim.Adam([{"params": [params[n]], "lr": lrs[n]} for n in NAMES], eps=1e-15)
    renderer = arap_gs.Renderer()
    times = []
    for it in range(cfg["iterations"]):
        t0 = time.perf_counter()
        v = used[it % len(used)]
        for n in NAMES:
            getattr(scene, n)[rows] = params[n].detach().numpy()
        image = torch.from_numpy(renderer.render(scene, cams[v], rect=rects[v], threads=cfg["threads"])["rgb"])
        image.requires_grad_(True)
        loss = 0.8 * (image - targets[v]).abs().mean() + 0.2 * (1 - ssim(image, targets[v]))
        loss.backward()
        grads = renderer.backward(image.grad.numpy())
        for n in NAMES:
            params[n].grad = torch.from_numpy(np.ascontiguousarray(grads[n][rows]))
        adam.step()
        adam.zero_grad()
        times.append(time.perf_counter() - t0)
    print(json.dumps({"seconds_per_iteration": statistics.median(times[3:]), "iterations": len(times),
                      "threads": cfg["threads"], "torch_threads": torch.get_num_threads()}))


if __name__ == "__main__":
    main(sys.argv[1])
