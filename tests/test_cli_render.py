"""The `render` command: the images it writes are the API's renders of the same cameras."""

import json

import numpy as np
import pytest

import arap_gs
from arap_gs.cli import main
from arap_gs.commands.render import orbit_views
from conftest import data_file


def blob_scene(center, count=300, spread=0.3, seed=0):
    rng = np.random.default_rng(seed)
    return arap_gs.scene_from_arrays(
        means=(np.asarray(center) + spread * rng.standard_normal((count, 3))).astype(np.float32),
        f_dc=rng.standard_normal((count, 3)).astype(np.float32),
        opacity=np.full(count, 2.0, np.float32),
        log_scales=np.full((count, 3), np.log(0.04), np.float32),
        rotations=np.tile(np.float32([1, 0, 0, 0]), (count, 1)),
    )


def as_png_values(rgb):
    return np.floor(np.clip(rgb, 0, 1) * 255 + 0.5) / 255  # 8-bit PNG, ties rounded up


def test_render_dataset_camera_equals_the_api(tmp, capsys):
    cams_file = data_file("snowmiku") / "transforms_input_8.json"
    cameras, _ = arap_gs.load_cameras(cams_file)
    cam = cameras[5]
    # A blob 3 units in front of camera 5 (camera centre C = -R^T t, viewing axis = third row of R).
    R, t = np.asarray(cam.R_wc), np.asarray(cam.t_wc)
    scene = blob_scene(-R.T @ t + 3.0 * R[2])
    arap_gs.save_ply(scene, tmp / "blob.ply")
    assert main(["render", str(tmp / "blob.ply"), "--camera", str(cams_file), "--index", "5",
                 "--background", "0.2,0.3,0.4", "-o", str(tmp / "view.png"), "--quiet"]) == 0
    out = json.loads(capsys.readouterr().out)
    assert out["images"] == [{"path": str(tmp / "view.png"), "camera": cam.name, "width": cam.width,
                              "height": cam.height}]
    expected = arap_gs.render(arap_gs.load_ply(tmp / "blob.ply"), cam, background=(0.2, 0.3, 0.4))["rgb"]
    got = arap_gs.read_image(tmp / "view.png")
    assert np.abs(got - as_png_values(expected)).max() <= 0.5 / 255 + 1e-6
    assert expected.std() > 0.05  # the blob is in view, not a flat background

    assert main(["render", str(tmp / "blob.ply"), "--camera", str(cams_file), "--index", "5", "--width", "252",
                 "-o", str(tmp / "small.png"), "--quiet"]) == 0
    assert arap_gs.read_image(tmp / "small.png").shape == (189, 252, 3)  # 504x378 at half width


def test_render_orbit_writes_numbered_views(tmp, capsys):
    scene = blob_scene([1.0, -2.0, 0.5])
    arap_gs.save_ply(scene, tmp / "blob.ply")
    assert main(["render", str(tmp / "blob.ply"), "--orbit", "3", "--width", "48", "-o", str(tmp / "orbit.png"),
                 "--quiet"]) == 0
    paths = [img["path"] for img in json.loads(capsys.readouterr().out)["images"]]
    assert paths == [str(tmp / f"orbit_{i:03d}.png") for i in range(3)]
    cameras = orbit_views(arap_gs.load_ply(tmp / "blob.ply"), 3, 48, 48, (0, -1, 0), 15.0, 50.0)
    for path, cam in zip(paths, cameras):
        expected = arap_gs.render(scene, cam)["rgb"]
        assert np.abs(arap_gs.read_image(path) - as_png_values(expected)).max() <= 0.5 / 255 + 1e-6
        # The ring looks at the blob: its centre pixel is covered.
        assert arap_gs.render(scene, cam)["alpha"][24, 24] > 0.9


@pytest.mark.parametrize("args, message", [
    (["--camera", "CAMS", "--index", "97"], "--index: "),
    (["--orbit", "0"], "--orbit: expected a positive integer, got 0"),
    (["--orbit", "2", "--index", "1"], "--index selects a dataset camera"),
    (["--orbit", "2", "--background", "1,2"], "--background: expected 3 comma-separated numbers, got '1,2'"),
    (["--orbit", "2", "--width", "-4"], "--width: expected a positive integer, got -4"),
])
def test_render_bad_arguments_name_the_problem(tmp, capsys, args, message):
    arap_gs.save_ply(blob_scene([0, 0, 0], count=10), tmp / "blob.ply")
    args = [str(data_file("snowmiku") / "transforms_input_8.json") if a == "CAMS" else a for a in args]
    assert main(["render", str(tmp / "blob.ply"), *args, "-o", str(tmp / "x.png"), "--quiet"]) == 2
    assert message in capsys.readouterr().err
    assert not list(tmp.glob("x*.png"))


def test_render_refuses_an_unknown_extension_and_a_missing_scene(tmp, capsys):
    arap_gs.save_ply(blob_scene([0, 0, 0], count=10), tmp / "blob.ply")
    assert main(["render", str(tmp / "blob.ply"), "--orbit", "1", "-o", str(tmp / "x.tif"), "--quiet"]) == 2
    assert "x.tif: the extension must be" in capsys.readouterr().err
    assert main(["render", str(tmp / "nope.ply"), "--orbit", "1", "-o", str(tmp / "x.png"), "--quiet"]) == 2
    assert "nope.ply" in capsys.readouterr().err
