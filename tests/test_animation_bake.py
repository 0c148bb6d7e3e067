"""The bake cache and the ``animate`` command: what a bake holds equals a fresh ``deform`` of each
frame, it knows what it was made from, it resumes, a killed bake leaves no frame that reads as
complete, and ``animate``'s files are the bytes an export of the bake writes."""

import json
import os
import signal
import subprocess
import sys
import threading

import numpy as np
import pytest

import arap_gs
from animation_scenes import differing_attributes, fresh_deform, nod_recipe, nod_scene, nod_track
from arap_gs.animation import BakeCache, BakeSession, FrameSolver, Track, animate, bake
from arap_gs.animation.bake_cache import frame_file_name
from conftest import ROOT

FRAMES = [1, 2, 3, 4, 5, 6]


@pytest.fixture(scope="module")
def nod():
    scene = nod_scene()
    return scene, nod_track(scene, FRAMES, region=True)


def test_a_bake_holds_each_frames_moved_rows(nod, tmp_path):
    scene, track = nod
    report = bake(scene, track, tmp_path / "bake")
    assert [r["frame"] for r in report["frames"]] == FRAMES and report["skipped"] == []
    cache = BakeCache(tmp_path / "bake")
    rows = FrameSolver(scene, track).rows
    assert 0 < len(rows) < scene.count and np.array_equal(cache.rows, rows)
    for f in FRAMES:
        reference = fresh_deform(scene, nod_recipe(f, region=True))
        baked = cache.read_frame(f)
        for name in ("means", "rotations", "log_scales", "f_rest"):
            assert getattr(baked, name).tobytes() == getattr(reference, name)[rows].tobytes(), (f, name)
        assert differing_attributes(cache.scene(f, scene), reference) == []
    manifest = cache.manifest
    assert manifest["scene"] == {"sha256": arap_gs.scene_sha256(scene), "count": scene.count, "sh_degree": 3}
    assert manifest["edit_json"] == track.edit_json and manifest["track"] == track.data
    assert manifest["engine"] == f"arap_gs {arap_gs.__version__}"
    files = sorted(os.listdir(cache.folder))
    assert files == sorted(["manifest.json", "rows.npy"] + [frame_file_name(f) for f in FRAMES])
    assert cache.size_bytes() == sum(os.path.getsize(cache.folder + "/" + n) for n in files) == report["bytes"]
    per_frame = 128 + 4 * len(rows) * (3 + 4 + 3 + 45)
    assert os.path.getsize(os.path.join(cache.folder, frame_file_name(3))) == per_frame


def test_a_bake_a_frame_at_a_time_is_the_same_bake(nod, tmp_path):
    scene, track = nod
    bake(scene, track, tmp_path / "whole", frames=[2, 4])
    session = BakeSession(scene, track, tmp_path / "whole")
    assert session.todo == [1, 3, 5, 6]
    for frame in (6, 1):
        session.bake_frame(frame)
    assert session.todo == [3, 5]
    bake(scene, track, tmp_path / "reference", frames=[1, 6])
    for frame in (1, 6):
        name = frame_file_name(frame)
        assert (tmp_path / "whole" / name).read_bytes() == (tmp_path / "reference" / name).read_bytes()


def test_a_bake_of_the_whole_scene(tmp_path):
    scene = nod_scene(1500)
    track = nod_track(scene, [0, 7])  # no region: every row is written
    bake(scene, track, tmp_path / "bake")
    cache = BakeCache(tmp_path / "bake")
    assert np.array_equal(cache.rows, np.arange(scene.count))
    for f in (7, 0):
        assert differing_attributes(cache.scene(f, scene), fresh_deform(scene, nod_recipe(f))) == []


def test_a_cancelled_bake_keeps_its_frames_and_resumes(nod, tmp_path):
    scene, track = nod
    folder = tmp_path / "bake"
    with pytest.raises(arap_gs.Cancelled):
        bake(scene, track, folder, progress=lambda event: event["done"] == 2)
    assert BakeCache(folder).status(track)["complete"] == [1, 2]
    cancel = threading.Event()
    with pytest.raises(arap_gs.Cancelled):
        bake(scene, track, folder, cancel=cancel, progress=lambda event: cancel.set())  # set from another thread
    assert BakeCache(folder).status(track)["complete"] == [1, 2, 3]
    with pytest.raises(arap_gs.Cancelled):  # already set: the engine stops inside the precompute, nothing is made
        bake(scene, track, folder, cancel=cancel)
    assert sorted(os.listdir(folder)) == sorted(["manifest.json", "rows.npy"] + [frame_file_name(f) for f in (1, 2, 3)])
    report = bake(scene, track, folder)
    assert report["skipped"] == [1, 2, 3] and BakeCache(folder).status(track)["complete"] == FRAMES


def test_the_cache_says_what_is_stale(nod, tmp_path):
    scene, track = nod
    folder = tmp_path / "bake"
    bake(scene, track, folder, frames=[1, 2, 3])
    cache = BakeCache(folder)
    assert cache.status(track) == {"stale": [], "complete": [1, 2, 3], "outdated": [], "missing": [4, 5, 6]}
    recipes = {f: nod_recipe(f, region=True) for f in FRAMES}
    recipes[2]["handles"][1]["translate"] = [0.0, 0.1, 0.0]  # one frame's motion changed
    moved = Track.from_recipes(recipes, track.scene_sha256, scene.count)
    assert cache.status(moved) == {"stale": [], "complete": [1, 3], "outdated": [2], "missing": [4, 5, 6]}
    sha = track.scene_sha256
    assert cache.holds(1, recipes[1], sha) and not cache.holds(2, recipes[2], sha)  # what playback asks
    assert cache.holds(2, nod_recipe(2, region=True), sha) and not cache.holds(4, recipes[4], sha)
    assert not cache.holds(1, recipes[1], "0" * 64)
    for f in FRAMES:
        recipes[f]["handles"][1]["radius"] = 0.3  # the edit changed: every frame is stale
    other_edit = Track.from_recipes(recipes, track.scene_sha256, scene.count)
    status = cache.status(other_edit)
    assert status["stale"] == ["the edit changed (parameters, region, or the handles' kinds, centres or radii)"]
    assert status["complete"] == [] and status["outdated"] == [1, 2, 3]
    other_scene = Track.from_recipes({f: nod_recipe(f, region=True) for f in FRAMES}, "0" * 64)
    assert cache.status(other_scene)["stale"] == ["the rest scene changed"]
    assert cache.status(track, engine="arap_gs 9.9")["stale"] == [f"it was baked by arap_gs {arap_gs.__version__}, "
                                                                  "this is arap_gs 9.9"]
    # baking the other edit replaces the stale cache
    bake(scene, other_edit, folder, frames=[5])
    assert BakeCache(folder).status(other_edit)["complete"] == [5] and BakeCache(folder).frames() == [5]


def test_a_bake_resumes_and_partial_files_never_count(nod, tmp_path):
    scene, track = nod
    folder = tmp_path / "bake"
    bake(scene, track, folder, frames=[1, 2])
    cache = BakeCache(folder)
    kept = os.stat(os.path.join(cache.folder, frame_file_name(1)))
    good = open(os.path.join(cache.folder, frame_file_name(2)), "rb").read()
    with open(os.path.join(cache.folder, frame_file_name(2)), "wb") as f:
        f.write(good[: len(good) // 2])  # a frame cut short under its final name (a disk that lost its tail)
    leftover = os.path.join(cache.folder, frame_file_name(4) + ".x1y2z3.tmp")  # what a killed writer leaves
    with open(leftover, "wb") as f:
        f.write(good[:1000])
    assert cache.status(track)["complete"] == [1] and cache.status(track)["missing"] == [2, 3, 4, 5, 6]
    with pytest.raises(ValueError, match=r"frame_0000002.bin: \d+ bytes, its header says \d+"):
        cache.read_frame(2)
    report = bake(scene, track, folder)
    assert report["skipped"] == [1] and [r["frame"] for r in report["frames"]] == [2, 3, 4, 5, 6]
    again = os.stat(os.path.join(cache.folder, frame_file_name(1)))
    assert (again.st_ino, again.st_mtime_ns) == (kept.st_ino, kept.st_mtime_ns)  # a complete frame is not redone
    assert open(os.path.join(cache.folder, frame_file_name(2)), "rb").read() == good
    assert not os.path.exists(leftover)
    assert BakeCache(folder).status(track)["complete"] == FRAMES


KILLED_BAKE = """
import sys
sys.path[:0] = [sys.argv[1], sys.argv[2]]
from animation_scenes import nod_scene, nod_track
from arap_gs.animation import bake
scene = nod_scene(60000)
track = nod_track(scene, range(1, 40), nodes=600)
bake(scene, track, sys.argv[3], progress=lambda e: print(e["frame"], flush=True))
"""


def test_a_killed_bake_leaves_only_whole_frames(tmp_path):
    folder = tmp_path / "bake"
    proc = subprocess.Popen([sys.executable, "-c", KILLED_BAKE, str(ROOT / "addon"), str(ROOT / "tests"), str(folder)],
                            stdout=subprocess.PIPE, text=True)
    try:
        assert proc.stdout.readline().strip() == "1"
        assert proc.stdout.readline().strip() == "2"  # two frames are done, the third is being made
        proc.send_signal(signal.SIGKILL)
    finally:
        proc.kill()
        proc.wait(timeout=30)
    scene = nod_scene(60000)
    track = nod_track(scene, range(1, 40), nodes=600)
    cache = BakeCache(folder)
    status = cache.status(track)
    assert status["stale"] == [] and status["outdated"] == [] and status["complete"][:2] == [1, 2]
    assert len(status["complete"]) < 39
    solver = FrameSolver(scene, track)
    for f in status["complete"]:  # every frame that reads as complete is whole and right
        reference = solver.deform(track.recipe(f))
        assert cache.read_frame(f).means.tobytes() == reference.means[cache.rows].tobytes()


def test_animate_writes_what_an_export_of_the_bake_writes(nod, tmp_path):
    scene, track = nod
    rest = tmp_path / "rest.ply"
    arap_gs.save_ply(scene, rest)
    track_file = tmp_path / "nod.track.json"
    track.save(track_file)
    bake(str(rest), str(track_file), tmp_path / "bake", frames=[2, 5])
    cache = BakeCache(tmp_path / "bake")
    loaded = arap_gs.load_splats(rest)
    for ext in ("ply", "compressed.ply", "splat", "spz", "sog"):
        out = tmp_path / ext
        out.mkdir()
        animate(str(rest), str(track_file), str(out / f"nod_####.{ext}"), frames=[2, 5])
        assert sorted(os.listdir(out)) == [f"nod_0002.{ext}", f"nod_0005.{ext}"]
        for f in (2, 5):
            exported = tmp_path / f"export_{f}.{ext}"
            arap_gs.save_splats(cache.scene(f, loaded), exported)
            assert (out / f"nod_{f:04d}.{ext}").read_bytes() == exported.read_bytes(), (ext, f)


def run_cli(*args, cwd):
    return subprocess.run([sys.executable, "-m", "arap_gs", *map(str, args)], cwd=cwd, capture_output=True, text=True,
                          timeout=120, env=dict(os.environ, PYTHONPATH=str(ROOT / "addon")))


def test_the_animate_command(nod, tmp_path):
    scene, track = nod
    arap_gs.save_ply(scene, tmp_path / "rest.ply")
    track.save(tmp_path / "nod.json")
    (tmp_path / "frames").mkdir()
    proc = run_cli("animate", "rest.ply", "--track", "nod.json", "-o", "frames/nod_###.ply", "--start", 2, "--end", 6,
                   "--step", 2, "--report", "report.json", cwd=tmp_path)
    assert proc.returncode == 0, proc.stderr
    assert sorted(os.listdir(tmp_path / "frames")) == ["nod_002.ply", "nod_004.ply", "nod_006.ply"]
    assert "frame 4 (2/3): solved in" in proc.stderr and "made 3 frames" in proc.stderr
    report = json.loads((tmp_path / "report.json").read_text())
    assert [r["frame"] for r in report["frames"]] == [2, 4, 6] and report["scene_sha256"] == track.scene_sha256
    written = arap_gs.load_ply(tmp_path / "frames" / "nod_004.ply")
    assert differing_attributes(written, fresh_deform(scene, nod_recipe(4, region=True))) == []
    before = (tmp_path / "frames" / "nod_004.ply").stat().st_mtime_ns
    proc = run_cli("animate", "rest.ply", "--track", "nod.json", "-o", "frames/nod_###.ply", cwd=tmp_path)
    assert proc.returncode == 0 and "3 frames were already complete" in proc.stderr and "made 3 frames" in proc.stderr
    assert (tmp_path / "frames" / "nod_004.ply").stat().st_mtime_ns == before
    proc = run_cli("animate", "rest.ply", "--track", "nod.json", "--bake", "bake", "--end", 2, cwd=tmp_path)
    assert proc.returncode == 0, proc.stderr
    assert BakeCache(tmp_path / "bake").status(track)["complete"] == [1, 2]


def test_animate_errors_are_one_line_with_status_2(nod, tmp_path):
    scene, track = nod
    arap_gs.save_ply(scene, tmp_path / "rest.ply")
    arap_gs.save_ply(nod_scene(2000), tmp_path / "other.ply")
    data = dict(track.data)
    data["frames"] = [dict(f) for f in data["frames"]]
    data["frames"][3] = {"frame": 4, "handles": [{"rotate": {"axis": [1, 0, 0]}}]}
    (tmp_path / "bad.json").write_text(json.dumps(data))
    track.save(tmp_path / "nod.json")
    cases = [
        (("rest.ply", "--track", "bad.json", "-o", "f_####.ply"),
         "bad.json: frames[3] (frame 4).handles[0].rotate: needs 'axis' and 'degrees' (or 'quaternion')"),
        (("other.ply", "--track", "nod.json", "-o", "f_####.ply"), "other.ply: its SHA-256 is "),
        (("rest.ply", "--track", "nod.json", "-o", "f.ply"), "the file name needs one run of # for the frame number"),
        (("rest.ply", "--track", "nod.json", "-o", "f_####.txt"), "cannot tell the format from the name"),
        (("rest.ply", "--track", "nod.json", "-o", "none/f_####.ply"), "does not exist"),
        (("rest.ply", "--track", "nod.json", "-o", "f_####.ply", "--start", 50), "no frame of the track (1..6)"),
        (("rest.ply", "--track", "nod.json", "-o", "f_####.ply", "--step", 0), "step: must be >= 1, got 0"),
        (("rest.ply", "--track", "nod.json", "-o", "f_####.ply", "--scheduler", "localhost:8786"),
         "scheduler: expected a Dask scheduler address tcp://HOST:PORT, got 'localhost:8786'"),
    ]
    for args, message in cases:
        proc = run_cli("animate", *args, cwd=tmp_path)
        assert proc.returncode == 2, (args, proc.stderr)
        lines = proc.stderr.strip().splitlines()
        assert lines[-1].startswith("arap_gs animate: error: ") and message in lines[-1], (args, proc.stderr)
    assert not any(n.startswith("f_") for n in os.listdir(tmp_path))
    proc = run_cli("animate", "other.ply", "--track", "nod.json", "-o", "f_####.ply", "--skip-scene-check",
                   "--end", 1, cwd=tmp_path)
    assert proc.returncode == 0, proc.stderr
    assert os.path.exists(tmp_path / "f_0001.ply")


def test_free_removes_the_cache_and_only_it(nod, tmp_path):
    scene, track = nod
    folder = tmp_path / "bake"
    bake(scene, track, folder, frames=[1])
    (folder / "notes.txt").write_text("mine")
    cache = BakeCache(folder)
    size = cache.size_bytes()
    assert cache.free() == size > 0
    assert os.listdir(folder) == ["notes.txt"] and cache.manifest is None
    os.remove(folder / "notes.txt")
    bake(scene, track, folder, frames=[1])
    BakeCache(folder).free()
    assert not folder.exists()
