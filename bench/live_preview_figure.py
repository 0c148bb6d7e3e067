"""The picture of a live preview's gap to its release (docs/images/live_preview_gap.png).

    /usr/bin/python3 bench/live_preview_figure.py [--out docs/images/live_preview_gap.png] [--size 360]

The donut edit of bench/live_preview_gap.py (an anchor at one end of the ring, the other end turned
30 degrees and lifted), seen from above the ring: the release (what Deform gives, in the capture's
colours), then each Gaussian coloured by how far the preview at the end of the drag lies from the
release (white: none, red: a quarter of the drag's largest displacement or more), with the live
preview's former 4,096 nodes and with the edit's own 16,384 (the add-on's live preview now), both
drawn at the release's positions so that the three line up.
"""

import argparse
import os

import numpy as np

import live_preview_gap as gap
from common import ROOT

import arap_gs  # noqa: E402  (path set by common)

SH_C0 = 0.28209479177387814
FULL_RED = 0.25  # the gap, as a fraction of the drag's largest displacement, drawn full red


def render(scene, camera):
    return np.clip(arap_gs.render(scene, camera, background=[0.55, 0.55, 0.55])["rgb"], 0.0, 1.0)


def coloured(scene, means, rgb=None):
    """``scene`` at ``means``; with ``rgb`` (N, 3) its band-0 colours replaced and its SH dropped."""
    out = scene.copy()
    out.means[:] = means
    if rgb is not None:
        out.f_dc[:] = (rgb - 0.5) / SH_C0
        out.f_rest[:] = 0.0
    return out


def top_camera(scene, size):
    """Looking down the axis the capture is thinnest along (the ring's), from outside."""
    means = np.asarray(scene.means)
    lo, hi = means.min(axis=0), means.max(axis=0)
    centre, normal, longest = (lo + hi) / 2, int(np.argmin(hi - lo)), int(np.argmax(hi - lo))
    eye = centre.copy()
    eye[normal] -= 1.4 * np.linalg.norm(hi - lo)
    up = np.zeros(3)
    up[3 - normal - longest] = -1.0
    return arap_gs.look_at(eye.tolist(), centre.tolist(), up=up.tolist(), width=size, height=int(0.8 * size),
                           fov_x_deg=45.0)


def heat(distance, scale):
    t = np.clip(distance / (FULL_RED * scale), 0.0, 1.0)[:, None]
    return np.concatenate([np.ones_like(t), 1.0 - t, 1.0 - t], axis=1).astype(np.float32)


def main():
    parser = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    parser.add_argument("--out", default=os.path.join(ROOT, "docs", "images", "live_preview_gap.png"))
    parser.add_argument("--size", type=int, default=360)
    parser.add_argument("--steps", type=int, default=10)
    options = parser.parse_args()
    scene = arap_gs.load_splats(os.path.join(gap.DATA, "donut", "donut.ply"))
    rest = np.asarray(scene.means).copy()
    handles, _ = gap.handles_for(rest, 1.0)
    released, _ = gap.release(scene, handles)
    drag = float(np.linalg.norm(released - rest, axis=1).max())
    camera = top_camera(scene, options.size)
    panels = [render(coloured(scene, released), camera)]
    for nodes in (4096, 16384):
        previewed, _, _ = gap.preview(scene, options.steps, dict(gap.EDIT, nodes=nodes, iterations=4))
        distance = np.linalg.norm(previewed - released, axis=1)
        panels.append(render(coloured(scene, released, heat(distance, drag)), camera))
    gutter = np.ones((panels[0].shape[0], 6, 3), np.float32)
    figure = np.concatenate([part for im in panels for part in (im, gutter)][:-1], axis=1)
    arap_gs.write_image(figure.astype(np.float32), options.out)
    print(options.out)


if __name__ == "__main__":
    main()
