"""Deterministic frames: a frame's splat is the same bits in any order of frames and in any process,
and equal to a fresh ``arap_gs.deform`` of that frame's recipe.

The reference is the plain one-shot ``deform`` (a Deformer made for that frame alone); the frame
solver reuses one precompute for all frames. A Deformer's own warm start is shown to depend on
the order (which is why frames are solved without it)."""

import json
import subprocess
import sys

import numpy as np

import arap_gs
from animation_scenes import differing_attributes, fresh_deform, nod_recipe, nod_scene, nod_track
from arap_gs.animation import FrameSolver
from conftest import ROOT, data_file

FRAMES = list(range(-3, 9))


def solve_in_order(solver, track, order):
    return {f: solver.deform(track.recipe(f)) for f in order}


def test_frames_equal_fresh_deform_in_any_order():
    scene = nod_scene()
    track = nod_track(scene, FRAMES)
    reference = {f: fresh_deform(scene, nod_recipe(f)) for f in FRAMES}
    solver = FrameSolver(scene, track)
    sequential = solve_in_order(solver, track, FRAMES)
    rng = np.random.default_rng(20)
    orders = [FRAMES[::-1], list(rng.permutation(FRAMES)), list(rng.choice(FRAMES, size=20))]  # the last repeats
    for order in orders:
        visited = solve_in_order(FrameSolver(scene, track) if order is orders[1] else solver, track, order)
        for f in set(order):
            assert differing_attributes(visited[f], sequential[f]) == [], (order, f)
    for f in FRAMES:
        assert differing_attributes(sequential[f], reference[f]) == [], f
    # the frames differ from each other: the check above compares something that moves
    assert not np.array_equal(sequential[0].means, sequential[5].means)
    assert not np.array_equal(sequential[0].f_rest, sequential[5].f_rest)


def test_a_warm_started_deformer_depends_on_the_order():
    # Why frames are solved cold: re-solving after another frame continues from that frame's solution.
    scene = nod_scene()
    d = arap_gs.Deformer(scene, nod_recipe(0))
    d.solve(nod_recipe(6)["handles"])
    d.solve(nod_recipe(2)["handles"])
    warm = scene.copy()
    d.apply(warm)
    assert d.last_solve["start"] == "previous"
    assert differing_attributes(warm, fresh_deform(scene, nod_recipe(2)), ["means"]) == ["means"]
    d.solve(nod_recipe(2)["handles"], warm_start=False)
    cold = scene.copy()
    d.apply(cold)
    assert d.last_solve["start"] == "harmonic" and not d.last_solve["refactorised"]
    assert differing_attributes(cold, fresh_deform(scene, nod_recipe(2))) == []


FRESH_PROCESS = """
import hashlib, json, sys
sys.path[:0] = [sys.argv[1], sys.argv[2]]
from animation_scenes import nod_scene, nod_track
from arap_gs.animation import FrameSolver
scene = nod_scene()
track = nod_track(scene, {frames})
solver = FrameSolver(scene, track)
digests = {{}}
for f in {order}:
    out = solver.deform(track.recipe(f))
    digests[f] = hashlib.sha256(b"".join(getattr(out, a).tobytes() for a in
                                         ("means", "rotations", "log_scales", "f_rest"))).hexdigest()
print(json.dumps(digests))
"""


def test_a_fresh_process_gives_the_same_bits():
    scene = nod_scene()
    track = nod_track(scene, FRAMES)
    solver = FrameSolver(scene, track)
    import hashlib

    here = {}
    for f in FRAMES:
        out = solver.deform(track.recipe(f))
        here[str(f)] = hashlib.sha256(b"".join(getattr(out, a).tobytes() for a in
                                               ("means", "rotations", "log_scales", "f_rest"))).hexdigest()
    code = FRESH_PROCESS.format(frames=FRAMES, order=[7, -3, 2, 8, 0, 5, -1, 6, 1, -2, 4, 3])
    proc = subprocess.run([sys.executable, "-c", code, str(ROOT / "addon"), str(ROOT / "tests")],
                          capture_output=True, text=True, timeout=120, env={"OMP_NUM_THREADS": "1"})
    assert proc.returncode == 0, proc.stderr
    assert json.loads(proc.stdout) == here  # and on 1 thread, where this process has 2


def test_frames_of_a_capture_with_a_region_and_affine_interpolation():
    scene = arap_gs.load_splats(data_file("donut/donut.ply"))
    lo, hi = scene.means.min(axis=0), scene.means.max(axis=0)
    centre = (lo + hi) / 2
    size = float(np.max(hi - lo))

    def recipe(frame):
        return {"nodes": 400, "k": 10, "iterations": 5, "interpolation": "affine",
                "region": {"box_min": (lo - 1).tolist(), "box_max": [float(centre[0] + 0.25 * size), 1e3, 1e3]},
                "handles": [{"kind": "anchor", "center": (centre - [0.3 * size, 0, 0]).tolist(), "radius": 0.15 * size},
                            {"kind": "drag", "center": (centre + [0.1 * size, 0, 0]).tolist(), "radius": 0.12 * size,
                             "translate": [0, 0.01 * size * frame, 0],
                             "rotate": {"axis": [0, 0, 1], "degrees": 5.0 * frame}, "scale": [1.0 + 0.02 * frame] * 3}]}

    track = arap_gs.Track.from_recipes({f: recipe(f) for f in (1, 4, 9)}, arap_gs.scene_sha256(scene))
    solver = FrameSolver(scene, track)
    assert 0 < len(solver.rows) < scene.count  # the region holds part of the donut
    outside = np.setdiff1d(np.arange(scene.count), solver.rows)
    for f in (9, 1, 4, 9):
        out = solver.deform(track.recipe(f))
        assert differing_attributes(out, fresh_deform(scene, recipe(f))) == [], f
        assert out.means[outside].tobytes() == scene.means[outside].tobytes()
        assert not np.array_equal(out.means[solver.rows], scene.means[solver.rows])


def test_a_frame_of_another_edit_is_refused():
    scene = nod_scene(1000)
    solver = FrameSolver(scene, nod_recipe(0))
    other = nod_recipe(1)
    other["handles"][1]["radius"] = 0.3
    try:
        solver.solve(other)
    except ValueError as exc:
        assert "not the one this FrameSolver was made for" in str(exc)
    else:
        raise AssertionError("a recipe with another handle radius was solved with the old precompute")
    solver.solve(nod_recipe(5))  # the motion alone may change
