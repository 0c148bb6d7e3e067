"""Deformation benchmark: full edits, re-solves, kNN against SciPy, ARAP against Open3D.

    /usr/bin/python3 bench/bench_deform.py [--out bench/results/deform.json] [--repeats 5] [--quick]

Every case reports the median wall time of several runs; where a peer exists it is measured
in the same run and the ratio is peer_seconds / seconds (above 1: ARAP-GS is faster).
"""

import argparse
import json
import os
import sys
import tempfile

import numpy as np

from common import ROOT, median_seconds, run_json_subprocess, write_results

import arap_gs  # noqa: E402  (path set by common)
from arap_gs.samples import head_on_neck  # noqa: E402

DATA = os.path.join(os.path.dirname(ROOT), "shared", "data")

LOOK_UP = {"nodes": 16384, "k": 32, "k_interp": 8, "iterations": 16, "seed": 0,
           "handles": [{"kind": "anchor", "center": [0.0, 0.05, 0.0], "radius": 0.2},
                       {"kind": "drag", "center": [0.0, 0.9, 0.0], "radius": 0.38, "translate": [0.0, 0.0, -0.05],
                        "rotate": {"axis": [1.0, 0.0, 0.0], "degrees": -35.0}}]}


def generic_recipe(scene, nodes=16384):
    """Anchor the lowest fifth of the scene (along its longest axis), drag and turn the top."""
    m = scene.means.astype(np.float64)
    lo, hi = np.percentile(m, 2, axis=0), np.percentile(m, 98, axis=0)
    axis = int(np.argmax(hi - lo))
    span = hi[axis] - lo[axis]
    base, top = (lo + hi) / 2, (lo + hi) / 2
    base[axis], top[axis] = lo[axis] + 0.1 * span, hi[axis] - 0.1 * span
    shift = np.zeros(3)
    shift[(axis + 1) % 3] = 0.15 * span
    rot_axis = np.zeros(3)
    rot_axis[(axis + 2) % 3] = 1.0
    return {"nodes": nodes, "handles": [
        {"kind": "anchor", "center": base.tolist(), "radius": 0.2 * span},
        {"kind": "drag", "center": top.tolist(), "radius": 0.2 * span, "translate": shift.tolist(),
         "rotate": {"axis": rot_axis.tolist(), "degrees": 20.0}}]}


def time_full_deform(scene, recipe, repeats):
    """Median of (precompute + solve + apply of every Gaussian) into a preallocated copy."""
    out = scene.copy()
    reports = []

    def run():
        d = arap_gs.Deformer(scene, recipe)
        d.solve()
        d.apply(out)
        reports.append(d.report())

    seconds, all_times, _ = median_seconds(run, repeats)
    stage_names = ["sampling", "graph", "binding", "factorisation", "solve", "interpolation"]
    stages = {k: float(np.median([r["timings_s"][k] for r in reports])) for k in stage_names}
    last = reports[-1]
    return {"seconds": seconds, "runs": all_times, "stages_s": stages, "iterations": last["iterations"],
            "energy_initial": last["initial_energy"], "energy_final": last["energy"][-1],
            "nodes": last["nodes"], "factor_nonzeros": last["factor_nonzeros"]}


# Peak resident memory from /proc/self/status VmHWM: it belongs to the address space, which a fresh
# interpreter starts anew (getrusage's ru_maxrss would carry over the benchmark process's own peak,
# which Linux keeps across fork and exec).
PEAK_MEMORY_CODE = r"""
import json, sys
sys.path.insert(0, {addon!r})
import numpy as np, arap_gs
def high_water():
    for line in open("/proc/self/status"):
        if line.startswith("VmHWM:"):
            return int(line.split()[1]) * 1024
base = high_water()
scene = arap_gs.load_ply({path!r})
after_load = high_water()
d = arap_gs.Deformer(scene, json.loads({recipe!r}))
d.solve()
d.apply(scene)
peak = high_water()
print(json.dumps({{"scene_bytes": scene.memory_bytes, "baseline_rss": base, "rss_after_load": after_load,
                  "peak_rss": peak}}))
"""


def peak_memory(path, recipe):
    r = run_json_subprocess(PEAK_MEMORY_CODE.format(addon=os.path.join(ROOT, "addon"), path=path,
                                                    recipe=json.dumps(recipe)))
    r["peak_over_scene"] = (r["peak_rss"] - r["baseline_rss"]) / r["scene_bytes"]
    return r


def synthetic_cases(sizes, repeats, tmp):
    cases = []
    for n in sizes:
        scene = head_on_neck(n, sh_degree=3)
        case = {"name": f"full_deform_synthetic_{n}", "gaussians": n, "sh_degree": 3,
                "target_seconds": {100_000: None, 500_000: 1.5, 3_000_000: 5.0}.get(n),
                "peer": "paper (ARAP stage, RTX 3090, ~500k Gaussians): about 360 s; not runnable here"}
        case.update(time_full_deform(scene, LOOK_UP, repeats))
        path = os.path.join(tmp, f"synthetic_{n}.ply")
        arap_gs.save_ply(scene, path)
        case["memory"] = peak_memory(path, LOOK_UP)
        os.remove(path)
        cases.append(case)
        print(json.dumps({k: case[k] for k in ("name", "seconds", "stages_s")}), file=sys.stderr)
    return cases


def real_file_cases(repeats):
    cases = []
    for rel in ["fruit_drops/fruit_drops_minimal.ply", "donut/donut.ply", "playbot/playbot_lod4.ply",
                "playbot/playbot_lod5.ply", "lod_tiles/lod4_tile_0.ply"]:
        path = os.path.join(DATA, rel)
        if not os.path.exists(path):
            continue
        scene = arap_gs.load_ply(path)
        recipe = generic_recipe(scene)
        case = {"name": f"full_deform_{os.path.basename(rel)}", "gaussians": scene.count,
                "sh_degree": scene.sh_degree}
        case.update(time_full_deform(scene, recipe, repeats))
        cases.append(case)
    return cases


def resolve_case(n, repeats):
    """A drag: after the first solve, move the handle a little and solve again (factor reused)."""
    scene = head_on_neck(n, sh_degree=3)
    d = arap_gs.Deformer(scene, LOOK_UP)
    d.solve()
    out = scene.copy()
    handles = json.loads(json.dumps(LOOK_UP["handles"]))
    step = [0]
    iterations = []

    def move():
        step[0] += 1
        handles[1]["translate"] = [0.0, 0.004 * step[0], -0.05]
        handles[1]["rotate"]["degrees"] = -35.0 - 0.5 * step[0]

    def solve():
        r = d.solve(handles)
        assert not r["refactorised"]
        iterations.append(r["iterations"])

    seconds, runs, _ = median_seconds(solve, max(repeats, 10), setup=move)
    display, _, _ = median_seconds(lambda: d.apply(out, positions_only=True), repeats)
    return {"name": "resolve_16384_nodes_after_handle_move", "gaussians": n, "seconds": seconds, "runs": runs,
            "iterations_median": float(np.median(iterations)), "target_seconds": 0.05,
            "positions_only_apply_seconds": display,
            "note": "warm start from the previous solution, early stop at relative energy decrease 1e-4"}


def knn_cases(repeats):
    from scipy.spatial import cKDTree

    cases = []
    for n in [500_000, 3_000_000]:
        scene = head_on_neck(n, sh_degree=0)
        pts = scene.means.copy()
        rng = np.random.default_rng(0)
        nodes = pts[rng.choice(n, 16384, replace=False)]
        ours, _, (idx, d2) = median_seconds(lambda: arap_gs.knn(nodes, pts, 9), repeats)
        peer, _, (pd, pi) = median_seconds(lambda: cKDTree(nodes).query(pts, k=9, workers=-1), repeats)
        agree = float(np.mean(np.abs(np.sqrt(d2) - pd) < 1e-5))
        cases.append({"name": f"knn_{n}_queries_9_nearest_of_16384", "seconds": ours, "peer": "scipy cKDTree",
                      "peer_seconds": peer, "ratio": peer / ours, "distances_agree_fraction": agree})
    nodes64 = nodes.astype(np.float64)
    ours, _, _ = median_seconds(lambda: arap_gs.knn(nodes, nodes, 33), repeats)
    peer, _, _ = median_seconds(lambda: cKDTree(nodes64).query(nodes64, k=33, workers=-1), repeats)
    cases.append({"name": "knn_graph_16384_nodes_33_nearest", "seconds": ours, "peer": "scipy cKDTree",
                  "peer_seconds": peer, "ratio": peer / ours})
    return cases


def cot_weights(vertices, triangles):
    """Open3D's edge weights: the mean cotangent of the angles opposite each edge (clamped at 0)."""
    edges = {}
    for tri in triangles:
        for k in range(3):
            i, j, o = tri[k], tri[(k + 1) % 3], tri[(k + 2) % 3]
            a, b = vertices[i] - vertices[o], vertices[j] - vertices[o]
            cot = a.dot(b) / np.linalg.norm(np.cross(a, b))
            key = (min(i, j), max(i, j))
            edges.setdefault(key, []).append(cot)
    keys = sorted(edges)
    w = np.array([max(0.0, np.mean(edges[k])) for k in keys])
    e = np.array(keys, dtype=np.int64)
    keep = w > 0  # a zero weight is an absent edge
    return e[keep], w[keep]


def arap_vs_open3d(repeats, subdivisions):
    import open3d as o3d

    cases = []
    for sub in subdivisions:
        mesh = o3d.geometry.TriangleMesh.create_icosahedron(1.0).subdivide_loop(sub)
        v = np.asarray(mesh.vertices)
        v = v / np.linalg.norm(v, axis=1, keepdims=True)
        mesh.vertices = o3d.utility.Vector3dVector(v)
        tris = np.asarray(mesh.triangles)
        edges, weights = cot_weights(v, tris)
        fixed = np.flatnonzero(v[:, 2] < -0.7)
        moved = np.flatnonzero(v[:, 2] > 0.7)
        a = np.radians(30)
        R = np.array([[1, 0, 0], [0, np.cos(a), -np.sin(a)], [0, np.sin(a), np.cos(a)]])
        c = v[moved].mean(0)
        targets = np.concatenate([v[fixed], (v[moved] - c) @ R.T + c + [0, 0, 0.4]])
        ids = np.concatenate([fixed, moved])
        iters = 16

        def ours(start):
            s = arap_gs.ArapSolver(v, edges, weights)
            s.set_fixed(list(ids))
            s.solve(targets, iterations=iters, tolerance=0.0, start=start)
            return s

        def peer():
            return mesh.deform_as_rigid_as_possible(o3d.utility.IntVector(ids.tolist()),
                                                    o3d.utility.Vector3dVector(targets), max_iter=iters)

        with o3d.utility.VerbosityContextManager(o3d.utility.VerbosityLevel.Error):
            t_peer, _, result = median_seconds(peer, repeats)
        referee = arap_gs.ArapSolver(v, edges, weights)
        e_peer = referee.energy_of(np.asarray(result.vertices))
        for start in ["rest", "harmonic"]:
            t_ours, _, s = median_seconds(lambda: ours(start), repeats)
            e_ours = referee.energy_of(s.positions)
            cases.append({"name": f"arap_vs_open3d_icosphere_{len(v)}_vertices_start_{start}", "vertices": len(v),
                          "edges": int(len(edges)), "constrained": int(len(ids)), "iterations": iters,
                          "seconds": t_ours, "peer": "open3d TriangleMesh.deform_as_rigid_as_possible",
                          "peer_seconds": t_peer, "ratio": t_peer / t_ours, "energy": e_ours, "peer_energy": e_peer,
                          "energy_ratio": e_ours / e_peer,
                          "note": "same mesh, cotangent weights and constraints; energy of both results evaluated "
                                  "by the same function with optimal rotations; times include set-up and "
                                  "factorisation"})
    return cases


def main():
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--out", default=os.path.join(ROOT, "bench", "results", "deform.json"))
    p.add_argument("--repeats", type=int, default=5)
    p.add_argument("--quick", action="store_true", help="small sizes only (a smoke run)")
    args = p.parse_args()
    sizes = [20_000, 100_000] if args.quick else [100_000, 500_000, 3_000_000]
    cases = []
    with tempfile.TemporaryDirectory() as tmp:
        cases += synthetic_cases(sizes, args.repeats, tmp)
    cases += real_file_cases(args.repeats)
    cases.append(resolve_case(100_000 if args.quick else 500_000, args.repeats))
    cases += knn_cases(args.repeats) if not args.quick else []
    cases += arap_vs_open3d(args.repeats, [4] if args.quick else [5, 6])
    data = write_results(args.out, "deform", cases)
    for c in data["cases"]:
        line = f"{c['name']:60s} {c['seconds']:8.3f} s"
        if "peer_seconds" in c:
            line += f"   peer {c['peer_seconds']:8.3f} s   ratio {c['ratio']:6.2f}"
        if "energy_ratio" in c:
            line += f"   energy ratio {c['energy_ratio']:.3f}"
        print(line)
    print(f"results: {args.out}")


if __name__ == "__main__":
    main()
