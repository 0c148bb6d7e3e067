"""The command line: python3 -m arap_gs info / deform, and the demo main job."""

import json
import os
import subprocess
import sys

import pytest

import arap_gs
from conftest import ROOT, data_file
from helpers import bar_scene


def run_cli(*args, check=True):
    env = dict(os.environ, PYTHONPATH=str(ROOT / "addon"))
    proc = subprocess.run([sys.executable, "-m", "arap_gs", *map(str, args)], capture_output=True, text=True, env=env)
    if check and proc.returncode != 0:
        raise AssertionError(f"exit {proc.returncode}: {proc.stderr}")
    return proc


def test_info_prints_count_degree_and_bounds():
    path = data_file("playbot/playbot_lod4.ply")
    info = json.loads(run_cli("info", path).stdout)
    scene = arap_gs.load_ply(path)
    assert info["count"] == 8406 and info["sh_degree"] == 2
    assert info["format"] == "ply" and info["detail"] == "binary_little_endian" and info["lod_levels"] == 0
    assert info["bounds"]["min"] == pytest.approx(scene.means.min(0).tolist())
    assert info["bounds"]["max"] == pytest.approx(scene.means.max(0).tolist())


def test_info_reads_a_compressed_ply():
    info = json.loads(run_cli("info", data_file("guitar/guitar.compressed.ply")).stdout)
    assert info["format"] == "compressed-ply" and info["count"] == 90854 and info["sh_degree"] == 0


def test_info_reports_bad_files_in_one_line(tmp_path):
    bad = tmp_path / "bad.ply"
    bad.write_bytes(b"ply\nformat binary_little_endian 1.0\nelement vertex 10\nproperty float x\nend_header\n")
    proc = run_cli("info", bad, check=False)
    assert proc.returncode == 2
    assert proc.stderr.strip().count("\n") == 0
    assert "bad.ply" in proc.stderr


def write_inputs(tmp_path):
    scene = bar_scene(3000)
    arap_gs.save_ply(scene, tmp_path / "bar.ply")
    recipe = {"nodes": 800, "handles": [{"kind": "anchor", "center": [-0.9, 0, 0], "radius": 0.2},
                                        {"kind": "drag", "center": [0.9, 0, 0], "radius": 0.2,
                                         "translate": [0, 0.3, 0], "rotate": {"axis": [0, 0, 1], "degrees": 30}}]}
    (tmp_path / "edit.json").write_text(json.dumps(recipe))
    return scene, recipe


def test_deform_writes_the_scene_and_a_complete_report(tmp_path):
    scene, recipe = write_inputs(tmp_path)
    before = (tmp_path / "bar.ply").read_bytes()
    proc = run_cli("deform", tmp_path / "bar.ply", "--recipe", tmp_path / "edit.json", "-o", tmp_path / "out.ply",
                   "--report", tmp_path / "report.json")
    assert (tmp_path / "bar.ply").read_bytes() == before
    for stage in ["graph", "factorisation", "solve", "interpolation", "writing"]:
        assert stage in proc.stderr, f"progress for {stage} on stderr"
    report = json.loads((tmp_path / "report.json").read_text())
    assert report["parameters"]["nodes"] == 800 and report["parameters"]["k"] == 32
    for stage in ["load", "sampling", "graph", "binding", "factorisation", "solve", "interpolation", "save", "total"]:
        assert report["timings_s"][stage] >= 0
    assert len(report["energy"]) == report["iterations"] >= 1
    assert report["nodes"] == 800 and report["constrained_nodes"] > 0
    assert [h["kind"] for h in report["handles"]] == ["anchor", "drag"]
    assert 0 < report["moved_gaussians"] <= scene.count
    out = arap_gs.load_ply(tmp_path / "out.ply")
    expected, _ = arap_gs.deform(scene, recipe)
    assert out.means.tobytes() == expected.means.tobytes(), "the CLI and the API give the same bytes"


@pytest.mark.parametrize("recipe, message", [
    ('{"handles": [{"kind": "drag", "radius": 1}]}', "bad.json.handles[0]: needs 'center'"),
    ("[1, 2", "not valid JSON"),
])
def test_deform_reports_bad_recipes_naming_the_file(tmp_path, recipe, message):
    write_inputs(tmp_path)
    (tmp_path / "bad.json").write_text(recipe)
    proc = run_cli("deform", tmp_path / "bar.ply", "--recipe", tmp_path / "bad.json", "-o", tmp_path / "o.ply",
                   check=False)
    assert proc.returncode == 2
    assert "bad.json" in proc.stderr and message in proc.stderr
    assert not (tmp_path / "o.ply").exists()


def test_deform_refuses_to_overwrite_its_input(tmp_path):
    write_inputs(tmp_path)
    proc = run_cli("deform", tmp_path / "bar.ply", "--recipe", tmp_path / "edit.json", "-o", tmp_path / "bar.ply",
                   check=False)
    assert proc.returncode == 2 and "would overwrite the input" in proc.stderr
    proc = run_cli("deform", tmp_path / "bar.ply", "--recipe", tmp_path / "edit.json", "-o",
                   tmp_path / "nope" / "o.ply", check=False)
    assert proc.returncode == 2 and "does not exist" in proc.stderr


def test_demo_main_job_writes_its_results(tmp_path):
    env = dict(os.environ, PYTHONPATH=str(ROOT / "addon"))
    proc = subprocess.run([sys.executable, str(ROOT / "scripts" / "demo.py"), "--out", str(tmp_path), "--count",
                           "8000"], capture_output=True, text=True, env=env, check=True)
    for name in ["head_on_neck.ply", "look_up.json", "head_on_neck_look_up.ply", "report.json"]:
        assert (tmp_path / name).exists() and str(tmp_path / name) in proc.stdout
    report = json.loads((tmp_path / "report.json").read_text())
    assert report["energy"][-1] < report["initial_energy"]


@pytest.mark.parametrize("error,status,text", [
    (lambda: arap_gs.SolverError("ARAP: a connected piece has no fixed node"), 3, "the solve failed: ARAP"),
    (lambda: arap_gs.Cancelled("stopped"), 130, "cancelled"),
    (lambda: ImportError("arap_gs._refine could not be loaded"), 4, "error: arap_gs._refine could not be loaded"),
    (lambda: ValueError("bad.ply: truncated"), 2, "error: bad.ply: truncated"),
    (lambda: OSError("disk full"), 1, "error: disk full"),
])
def test_every_engine_error_is_one_line_with_its_status(monkeypatch, capsys, error, status, text):
    from arap_gs import cli
    from arap_gs.commands import info

    def failing(args):
        raise error()

    monkeypatch.setattr(info, "run", failing)
    assert cli.main(["info", "x.ply"]) == status
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and err.startswith("arap_gs info: ") and text in err
