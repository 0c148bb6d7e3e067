"""Temporal coherence of an animated edit: does the splat move as smoothly as its handle, and does
its render change from frame to frame as much as the truth's does?

  jump ratio    between consecutive frames, the largest move of any Gaussian divided by the
                handle's own motion (the largest move of the handle's rest points under the two
                frames' handle transforms). A smooth deformation keeps it near the ratio of the
                fastest point's speed to the handle's (about 1 for a limb moved at its tip); a
                solve that flips to another solution between frames ("popping") makes it jump.
  change ratio  between consecutive frames, the mean absolute difference of the two renders over
                the pixels of either frame's region mask (views pooled), divided by the same of
                the truth's two renders: 1 when the render changes as the truth does; a pop or
                flicker shows as a spike above 1.
"""

import numpy as np


def jump_ratios(positions, handle_positions):
    """Per pair of consecutive frames: {"jump", "handle", "ratio"} lists.

    positions: per frame (N, 3) of the same N Gaussians; handle_positions: per frame (K, 3),
    the handle's rest points moved by that frame's handle transform.
    """
    jump, handle = [], []
    for f in range(len(positions) - 1):
        jump.append(float(np.linalg.norm(positions[f + 1] - positions[f], axis=1).max()))
        handle.append(float(np.linalg.norm(handle_positions[f + 1] - handle_positions[f], axis=1).max()))
    ratio = [j / h if h > 0 else (0.0 if j == 0 else float("inf")) for j, h in zip(jump, handle)]
    return {"jump": jump, "handle": handle, "ratio": ratio}


def mean_change(frames, masks, f):
    """Mean |frame f+1 - frame f| over the pixels of either frame's mask (every channel, views pooled)."""
    total = count = 0.0
    for a, b, ma, mb in zip(frames[f], frames[f + 1], masks[f], masks[f + 1]):
        m = ma | mb
        total += float(np.abs(np.clip(b, 0, 1) - np.clip(a, 0, 1))[m].sum())
        count += 3.0 * m.sum()
    return total / count if count else 0.0


def change_ratios(renders, truths, masks):
    """Per pair of consecutive frames: {"render", "truth", "ratio"} lists. renders, truths, masks:
    per frame, a list of per-view images (H, W, 3) or masks (H, W) bool."""
    render = [mean_change(renders, masks, f) for f in range(len(renders) - 1)]
    truth = [mean_change(truths, masks, f) for f in range(len(truths) - 1)]
    ratio = [r / t if t > 0 else None for r, t in zip(render, truth)]
    return {"render": render, "truth": truth, "ratio": ratio}


def summary(values):
    """{"max", "median"} of the finite values (None and inf left out of the median, kept in max)."""
    vals = [v for v in values if v is not None]
    finite = [v for v in vals if np.isfinite(v)]
    if not vals:
        return {"max": None, "median": None}
    return {"max": float(max(vals)), "median": float(np.median(finite)) if finite else None}
