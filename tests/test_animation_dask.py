"""Frames on a real Dask cluster: a scheduler and two worker processes started here on 127.0.0.1.

A distributed run writes the bytes a local run writes; a worker killed in the middle of a bake
loses nothing (its frames are made again by the other, no partial file stays); a scheduler that
does not answer is a clear, quick error naming its address."""

import os
import socket
import subprocess
import sys
import time

import pytest

import arap_gs
from animation_scenes import nod_scene, nod_track
from arap_gs.animation import BakeCache, animate, bake
from conftest import ROOT
from dask_local import LocalDaskCluster

import distributed  # noqa: F401  (a set-up package, scripts/packages.txt: missing, these tests fail)


@pytest.fixture(scope="module")
def cluster():
    with LocalDaskCluster(workers=2) as c:
        yield c


@pytest.fixture(scope="module")
def shared(tmp_path_factory):
    """The rest scene and the track in a folder every worker sees (here: this machine's)."""
    folder = tmp_path_factory.mktemp("shared")
    scene = nod_scene(20000)
    track = nod_track(scene, range(0, 24), nodes=500, region=True)
    arap_gs.save_ply(scene, folder / "rest.ply")
    track.save(folder / "nod.track.json")
    return folder, scene, track


def folder_bytes(folder):
    return {name: (folder / name).read_bytes() for name in sorted(os.listdir(folder)) if name != "manifest.json"}


def test_a_distributed_run_writes_the_local_bytes(cluster, shared):
    folder, scene, track = shared
    (folder / "here").mkdir()
    (folder / "there").mkdir()
    animate(str(folder / "rest.ply"), track, str(folder / "here" / "nod_####.spz"), frames=range(0, 6))
    report = animate(str(folder / "rest.ply"), track, str(folder / "there" / "nod_####.spz"), frames=range(0, 6),
                     scheduler=cluster.address)
    assert report["workers"] == 2
    assert folder_bytes(folder / "there") == folder_bytes(folder / "here") != {}
    local = bake(scene, track, folder / "bake_here")
    remote = bake(scene, track, folder / "bake_there", scheduler=cluster.address)  # the scene handed over in memory
    assert os.path.exists(folder / "bake_there" / "rest.ply")
    workers = {r["worker"] for r in remote["frames"]}
    assert len(workers) == 2, workers  # both workers made frames
    assert len(local["frames"]) == len(remote["frames"]) == 24
    here, there = folder_bytes(folder / "bake_here"), folder_bytes(folder / "bake_there")
    there.pop("rest.ply")
    assert here == there
    assert BakeCache(folder / "bake_there").status(track)["complete"] == list(range(24))


def test_a_worker_killed_mid_bake_loses_nothing(cluster, shared):
    folder, scene, track = shared
    target = folder / "bake_killed"
    events, killed = [], {}

    def kill_the_other_worker(event):
        events.append(event)
        if killed:
            return
        pid = int(event["worker"].rsplit(":", 1)[1])
        victim = next(i for i, proc in enumerate(cluster.workers) if proc.pid != pid and proc.poll() is None)
        with cluster.client() as client:
            address = next(a for a, w in client.scheduler_info()["workers"].items()
                           if w["name"] == cluster.workers[victim].dask_name)
            processing = client.processing()
            killed.update(pid=cluster.workers[victim].pid, assigned=len(processing[address]),
                          after=len(events))
        cluster.kill_worker(victim)  # in the middle of a frame: it was given frames it has not finished

    report = bake(str(folder / "rest.ply"), track, target, scheduler=cluster.address, progress=kill_the_other_worker)
    assert killed["after"] == 1 and killed["assigned"] >= 1
    assert sorted(r["frame"] for r in report["frames"]) == list(range(24))
    assert sorted(os.listdir(target)) == sorted(["manifest.json", "rows.npy"] +
                                                [f"frame_{f:07d}.bin" for f in range(24)])  # no temporary left
    reference = folder / "bake_reference"
    bake(scene, track, reference)
    assert folder_bytes(target) == folder_bytes(reference)
    cluster.start_worker()  # back to two for the tests after this one
    cluster.wait_for_workers(2)


def free_port():
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        return s.getsockname()[1]


def test_an_unreachable_scheduler_is_a_quick_clear_error(shared):
    folder, scene, track = shared
    address = f"tcp://127.0.0.1:{free_port()}"  # nothing listens there
    t0 = time.monotonic()
    proc = subprocess.run([sys.executable, "-m", "arap_gs", "animate", "rest.ply", "--track", "nod.track.json",
                           "-o", "nod_####.ply", "--scheduler", address, "--connect-timeout", "2"],
                          cwd=folder, capture_output=True, text=True, timeout=60,
                          env=dict(os.environ, PYTHONPATH=str(ROOT / "addon")))
    assert proc.returncode == 1, proc.stderr
    assert time.monotonic() - t0 < 20
    last = proc.stderr.strip().splitlines()[-1]
    assert last.startswith(f"arap_gs animate: error: {address}: no Dask scheduler answered within 2 s"), proc.stderr
    assert not any(name.startswith("nod_") and name.endswith(".ply") for name in os.listdir(folder))
