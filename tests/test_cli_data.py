"""The `metrics` and `cameras` commands, run as a user runs them."""

import json
import os
import subprocess
import sys

import numpy as np
import pytest

import arap_gs
from arap_gs.cli import main
from conftest import ROOT, data_file


def run_cli(*args):
    env = dict(os.environ, PYTHONPATH=str(ROOT / "addon"))
    return subprocess.run([sys.executable, "-m", "arap_gs", *map(str, args)], capture_output=True, text=True, env=env)


@pytest.fixture
def pngs(tmp):
    rng = np.random.default_rng(0)
    a = rng.random((20, 30, 3))
    arap_gs.write_image(a, tmp / "a.png")
    arap_gs.write_image(np.clip(a + 0.05 * rng.standard_normal(a.shape), 0, 1), tmp / "b.png")
    arap_gs.write_image(rng.random((21, 30, 3)), tmp / "c.png")
    return tmp


def test_metrics_command(pngs):
    r = run_cli("metrics", pngs / "a.png", pngs / "b.png")
    assert r.returncode == 0, r.stderr
    out = json.loads(r.stdout)
    a, b = arap_gs.read_image(pngs / "a.png"), arap_gs.read_image(pngs / "b.png")
    assert out["psnr"] == pytest.approx(arap_gs.psnr(a, b), rel=1e-12)
    assert out["ssim"] == pytest.approx(arap_gs.ssim(a, b), rel=1e-12)
    assert (out["width"], out["height"], out["identical"]) == (30, 20, False)


def test_metrics_command_identical_images_and_errors(pngs, capsys):
    # In-process (the dispatcher the subprocess runs), to keep the suite fast.
    assert main(["metrics", str(pngs / "a.png"), str(pngs / "a.png")]) == 0
    same = json.loads(capsys.readouterr().out)
    assert same["psnr"] is None and same["identical"] and same["mse"] == 0 and same["ssim"] == pytest.approx(1)
    assert main(["metrics", str(pngs / "a.png"), str(pngs / "c.png")]) == 2
    err = capsys.readouterr().err
    assert "images differ in size" in err and "a.png is 30x20" in err and "c.png is 30x21" in err
    assert main(["metrics", str(pngs / "a.png"), str(pngs / "nope.png")]) == 2
    assert "nope.png: file not found" in capsys.readouterr().err


def test_cameras_command():
    snow = data_file("snowmiku")
    r = run_cli("cameras", snow / "transforms_input_8.json", "--require-images")
    assert r.returncode == 0, r.stderr
    out = json.loads(r.stdout)
    assert out["format"] == "nerf-transforms" and out["count"] == 97 and out["sizes"] == {"504x378": 97}
    assert out["images_found"] == 97 and out["intrinsics"]["cx"] == [252.0, 252.0]
    assert len(out["warnings"]) == 1 and "arap_gs cameras: warning:" in r.stderr and "SIMPLE_RADIAL" in r.stderr
    assert out["estimated_up"][1] < -0.9  # a y-down capture


def test_cameras_command_errors(capsys):
    snow = data_file("snowmiku")
    args = ["cameras", str(snow / "cameras_fullres_3dgs.json"), "--images", str(snow / "input_8"), "--require-images"]
    assert main(args) == 2 and "inconsistent sizes" in capsys.readouterr().err
    assert main(["cameras", str(snow / "LICENSE")]) == 2
    assert "LICENSE: not a camera file: expected a COLMAP model" in capsys.readouterr().err
