"""A strip of an animation's frames: one row per source (truth, ours, the peer), one column per frame,
white gaps between them; the labels go into the caption, not the picture."""

import numpy as np

import arap_gs


def write_strip(path, rows, gap=3):
    """rows: lists of (H, W, 3) images in [0, 1], one list per row, all of one length and size."""
    h, w = rows[0][0].shape[:2]
    n = len(rows[0])
    if any(len(r) != n or any(im.shape[:2] != (h, w) for im in r) for r in rows):
        raise ValueError("write_strip: every row needs the same number of images of one size")
    out = np.ones((len(rows) * (h + gap) - gap, n * (w + gap) - gap, 3), np.float32)
    for i, row in enumerate(rows):
        for j, im in enumerate(row):
            out[i * (h + gap):i * (h + gap) + h, j * (w + gap):j * (w + gap) + w] = np.clip(im, 0, 1)
    arap_gs.write_image(out, path)
    return out.shape
