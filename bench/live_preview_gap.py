"""How far a live drag's preview lies from the release solve, on real captures.

    /usr/bin/python3 bench/live_preview_gap.py [--out bench/results/live_preview_gap.json] [--steps 10]

Live mode (addon/arap_gs/blender/live.py) previews a drag with a coarse Deformer and, once the
handle rests, solves the edit afresh with its own parameters (the release). This measures, on the
shared real captures (guitar.compressed.ply, donut.ply), the gap between the two for one edit per
capture: an anchor at the low end of the capture's longest axis, a drag handle at the high end
rotated by 30 degrees and moved by a tenth of the extent, reached in ``--steps`` moves as a drag
reaches it (each move a solve and a positions-only apply, as live steps do; "warm": from the
previous move's solution, as live mode solves; "fresh": from the harmonic start, as a new Deformer
does). The release is what Deform gives. Per preview setting (live nodes, iterations, warm or
fresh): the gap's median, 95th percentile and maximum over the Gaussians, as a fraction of the
capture's diagonal and of the drag's largest displacement; the Gaussians within the anchor's radius:
their largest move, as a fraction of the diagonal (the release's for comparison: an anchor holds
its nodes; Gaussians near the ball's edge follow free nodes too); the nodes each handle
constrains; the median seconds of one live step (solve + apply) and of the release (machine load
varies: compare times within one run only). The add-on's live preview
(bridge/live_preview.live_recipe) is reported as "live".
"""

import argparse
import os
import statistics
import sys
import time

import numpy as np

from common import ROOT, write_results

LIVE_WARM_START = True  # live steps warm-start from the previous one (blender/live.py)

DATA = os.environ.get("ARAPGS_TEST_DATA", os.path.join(os.path.dirname(ROOT), "shared", "data"))
CAPTURES = ["guitar/guitar.compressed.ply", "donut/donut.ply"]
EDIT = {"nodes": 16384, "k": 32, "k_interp": 8, "iterations": 16, "seed": 0, "weights": "gaussian",
        "interpolation": "rigid"}
RADIUS_FRACTION = 0.15  # the add-on's default handle radius, a fraction of the splat's size
# name -> (live nodes, live iterations, each step warm-started from the previous one)
SETTINGS = {"before: 4096 nodes, 4 iterations, warm": (4096, 4, True), "4096 nodes, 16 iterations, warm": (4096, 16, True),
            "16384 nodes, 4 iterations, warm": (16384, 4, True), "16384 nodes, 16 iterations, warm": (16384, 16, True),
            "4096 nodes, 4 iterations, fresh": (4096, 4, False), "4096 nodes, 8 iterations, fresh": (4096, 8, False),
            "4096 nodes, 16 iterations, fresh": (4096, 16, False), "16384 nodes, 4 iterations, fresh": (16384, 4, False),
            "16384 nodes, 8 iterations, fresh": (16384, 8, False), "16384 nodes, 16 iterations, fresh": (16384, 16, False)}


def handles_for(means, fraction):
    """An anchor at the low end of the longest axis and a drag at the high end, the drag ``fraction``
    of the way to its target pose (rotated 30 degrees about an axis across the longest one, moved a
    tenth of the extent)."""
    lo, hi = means.min(axis=0), means.max(axis=0)
    extent = float(np.linalg.norm(hi - lo))
    axis = int(np.argmax(hi - lo))
    across = [0.0, 0.0, 0.0]
    across[(axis + 1) % 3] = 1.0
    low, high = means[np.argmin(means[:, axis])], means[np.argmax(means[:, axis])]
    anchor_center = low + 0.1 * (high - low)
    drag_center = high - 0.1 * (high - low)
    move = [0.0, 0.0, 0.0]
    move[(axis + 2) % 3] = 0.1 * extent * fraction
    radius = RADIUS_FRACTION * extent
    return [{"kind": "anchor", "center": anchor_center.tolist(), "radius": radius},
            {"kind": "drag", "center": drag_center.tolist(), "radius": radius, "translate": move,
             "rotate": {"axis": across, "degrees": 30.0 * fraction}}], extent


def release(scene, handles):
    """What the release (and Deform) gives: a fresh Deformer with the edit's own parameters."""
    import arap_gs

    t0 = time.perf_counter()
    deformer = arap_gs.Deformer(scene, dict(EDIT, handles=handles))
    deformer.solve(handles)
    out = scene.copy()
    deformer.apply(out, part="all")
    return np.asarray(out.means).copy(), time.perf_counter() - t0


def preview(scene, steps, recipe, warm=True):
    """The drag as live mode previews it: one coarse Deformer, a solve (warm-started from the previous
    move's, or from the harmonic start like a fresh solve) and a positions-only apply per move; returns
    the final positions and the median seconds of a step."""
    import arap_gs

    first, _ = handles_for(np.asarray(scene.means), 1.0 / steps)
    deformer = arap_gs.Deformer(scene, dict(recipe, handles=first))
    out = scene.copy()
    seconds = []
    for i in range(1, steps + 1):
        handles, _ = handles_for(np.asarray(scene.means), i / steps)
        t0 = time.perf_counter()
        deformer.solve(handles, warm_start=warm)
        deformer.apply(out, part="positions")
        seconds.append(time.perf_counter() - t0)
    constrained = {h["kind"]: h["nodes"] for h in deformer.last_solve["handles"]}
    return np.asarray(out.means).copy(), statistics.median(seconds), constrained


def gap_figures(previewed, released, rest, extent, anchor):
    gap = np.linalg.norm(previewed - released, axis=1)
    drag_scale = float(np.linalg.norm(released - rest, axis=1).max())
    anchored = np.linalg.norm(rest - np.asarray(anchor["center"]), axis=1) <= anchor["radius"]
    return {"gap_median_of_diagonal": float(np.median(gap) / extent),
            "gap_p95_of_diagonal": float(np.percentile(gap, 95) / extent),
            "gap_max_of_diagonal": float(gap.max() / extent),
            "gap_p95_of_drag": float(np.percentile(gap, 95) / drag_scale),
            "gap_max_of_drag": float(gap.max() / drag_scale),
            "anchored_max_move_of_diagonal": float(np.linalg.norm(previewed - rest, axis=1)[anchored].max() / extent),
            "anchored_gaussians": int(anchored.sum())}


def measure(path, steps):
    import arap_gs

    from arap_gs.bridge.live_preview import live_recipe  # the add-on's live preview

    scene = arap_gs.load_splats(path)
    rest = np.asarray(scene.means).copy()
    handles, extent = handles_for(rest, 1.0)
    released, release_s = release(scene, handles)
    case = {"capture": os.path.relpath(path, DATA), "gaussians": len(scene), "diagonal": extent,
            "release_s": release_s, "release_anchored_max_move_of_diagonal": gap_figures(
                released, released, rest, extent, handles[0])["anchored_max_move_of_diagonal"], "previews": {}}
    settings = dict(SETTINGS, live=None)
    for name, setting in settings.items():
        recipe = live_recipe(EDIT, *setting[:2]) if setting else live_recipe(EDIT)
        previewed, step_s, constrained = preview(scene, steps, recipe, setting[2] if setting else LIVE_WARM_START)
        figures = gap_figures(previewed, released, rest, extent, handles[0])
        figures.update(live_step_s=step_s, nodes=recipe["nodes"], iterations=recipe["iterations"],
                       anchor_nodes=constrained["anchor"], drag_nodes=constrained["drag"])
        case["previews"][name] = figures
        print(f"{case['capture']}: {name}: gap p95 {figures['gap_p95_of_drag']:.3f} of the drag, max "
              f"{figures['gap_max_of_drag']:.3f}; anchored move {figures['anchored_max_move_of_diagonal']:.2e}; "
              f"step {step_s * 1000:.1f} ms", file=sys.stderr)
    return case


def main():
    parser = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    parser.add_argument("--out", default=os.path.join(ROOT, "bench", "results", "live_preview_gap.json"))
    parser.add_argument("--steps", type=int, default=10)
    options = parser.parse_args()
    cases = [measure(os.path.join(DATA, c), options.steps) for c in CAPTURES]
    write_results(options.out, "live_preview_gap", cases, {"edit": EDIT, "steps": options.steps})
    print(options.out)


if __name__ == "__main__":
    main()
