"""Camera loaders on the real snowmiku capture: the same 97 poses stored as a
COLMAP text model, a NeRF transforms.json and a full-resolution 3DGS cameras.json.

The text model is read as shipped (sparse_8/0, COLMAP's world-to-camera
quaternions); the binary model is converted from it by an independent writer
(colmap_files.py), so the binary reader is checked against the text reader.
"""

import pathlib
import re

import numpy as np
import pytest

import arap_gs
from colmap_files import read_text_model, text_model_to_binary
from conftest import data_file


@pytest.fixture(scope="module")
def snow():
    return data_file("snowmiku")


@pytest.fixture(scope="module")
def text_model(snow):
    return snow / "sparse_8" / "0"


@pytest.fixture(scope="module")
def binary_model(text_model, tmp_path_factory):
    folder = tmp_path_factory.mktemp("snow_bin") / "sparse" / "0"
    text_model_to_binary(text_model, folder)
    return folder


@pytest.fixture(scope="module")
def loaded(snow, text_model, binary_model):
    images = snow / "input_8"
    return {
        "text": arap_gs.load_cameras(text_model, images_dir=images),
        "binary": arap_gs.load_cameras(binary_model, images_dir=images),
        "nerf": arap_gs.load_cameras(snow / "transforms_input_8.json"),
        "3dgs": arap_gs.load_cameras(snow / "cameras_fullres_3dgs.json"),
    }


@pytest.fixture(scope="module")
def k1(snow):
    (camera,) = read_text_model(snow / "sparse_8" / "0")["cameras"]
    assert camera["model"] == "SIMPLE_RADIAL"
    return camera["params"][3]


@pytest.fixture(scope="module")
def sfm(snow):
    return arap_gs.read_colmap(snow / "sparse_8" / "0")["points"]


@pytest.fixture(scope="module")
def photos(loaded):
    _, info = loaded["nerf"]
    return [arap_gs.read_image(p) for p in info["image_paths"]]


def stem(name):
    return pathlib.PurePath(name).stem


def test_formats_detected(loaded):
    assert loaded["text"][1]["format"] == "colmap-text"
    assert loaded["binary"][1]["format"] == "colmap-binary"
    assert loaded["nerf"][1]["format"] == "nerf-transforms"
    assert loaded["3dgs"][1]["format"] == "3dgs-cameras"
    for cameras, _ in loaded.values():
        assert len(cameras) == 97


def test_all_loaders_agree_on_poses(loaded):
    reference, _ = loaded["nerf"]
    for key in ("text", "binary", "3dgs"):
        cameras, _ = loaded[key]
        assert [stem(c.name) for c in cameras] == [stem(c.name) for c in reference]
        for a, b in zip(cameras, reference):
            np.testing.assert_allclose(a.R_wc, b.R_wc, rtol=0, atol=1e-9, err_msg=key)
            np.testing.assert_allclose(a.t_wc, b.t_wc, rtol=0, atol=1e-9, err_msg=key)
            np.testing.assert_allclose(a.center, b.center, rtol=0, atol=1e-9, err_msg=key)


def test_colmap_and_nerf_intrinsics_are_identical(loaded):
    for key in ("text", "binary"):
        for a, b in zip(loaded[key][0], loaded["nerf"][0]):
            assert (a.width, a.height, a.fx, a.fy, a.cx, a.cy) == (b.width, b.height, b.fx, b.fy, b.cx, b.cy)


def test_full_resolution_cameras_differ_by_focal_scale_8_and_a_centred_crop(loaded):
    small, full = loaded["text"][0][0], loaded["3dgs"][0][0]
    assert (small.width, small.height) == (504, 378) and (full.width, full.height) == (3958, 2968)
    # The focal length scales by exactly 8 (504 x 8 = 4032 px originals) ...
    assert full.fx / small.fx == pytest.approx(8.0, abs=1e-12)
    assert full.fy / small.fy == pytest.approx(8.0, abs=1e-12)
    # ... while the image scales by 7.853 x 7.852: undistortion cropped 74 x 56 px,
    # centred, so the principal points agree after scaling by the image size.
    assert full.width / small.width == pytest.approx(7.8532, abs=1e-4)
    assert full.height / small.height == pytest.approx(7.8519, abs=1e-4)
    assert full.cx * small.width / full.width == pytest.approx(small.cx, abs=1e-9)
    assert full.cy * small.height / full.height == pytest.approx(small.cy, abs=1e-9)


def test_binary_model_reads_like_the_text_model(text_model, binary_model):
    t, b = arap_gs.read_colmap(text_model), arap_gs.read_colmap(binary_model)
    assert (t["binary"], b["binary"]) == (False, True)
    assert t["cameras"] == b["cameras"]
    for x, y in zip(t["images"], b["images"]):
        assert (x["id"], x["camera_id"], x["name"]) == (y["id"], y["camera_id"], y["name"])
        np.testing.assert_array_equal(x["qvec"], y["qvec"])
        np.testing.assert_array_equal(x["tvec"], y["tvec"])
    for key in ("ids", "xyz", "rgb", "error", "track_offsets", "track_image_ids", "track_point2d_index"):
        np.testing.assert_array_equal(t["points"][key], b["points"][key], err_msg=key)
    assert t["points"]["xyz"].shape == (25784, 3)


def distorted_pixels(camera, points, k1):
    """Reference projection written here: pinhole plus COLMAP's SIMPLE_RADIAL k1."""
    pc = points @ np.asarray(camera.R_wc).T + np.asarray(camera.t_wc)
    x, y = pc[:, 0] / pc[:, 2], pc[:, 1] / pc[:, 2]
    radial = 1 + k1 * (x * x + y * y)
    return np.stack([camera.fx * x * radial + camera.cx, camera.fy * y * radial + camera.cy], 1), pc[:, 2]


def inside(camera, uv, z):
    return (z > 0) & (uv[:, 0] >= 0) & (uv[:, 0] < camera.width) & (uv[:, 1] >= 0) & (uv[:, 1] < camera.height)


def test_every_sfm_point_is_in_front_of_and_inside_at_least_two_cameras(loaded, sfm, k1):
    # The fixture keeps no tracks, but a triangulated point needs two views.
    cameras, _ = loaded["text"]
    seen = np.zeros(len(sfm["xyz"]), int)
    for cam in cameras:
        seen += inside(cam, *distorted_pixels(cam, sfm["xyz"], k1))
    assert seen.min() >= 2


def colour_agreement(cameras, photos, sfm, k1):
    """Fraction of SfM points whose colour matches the photos (max channel
    difference < 0.05) in at least two views: their second-best view."""
    xyz, rgb = sfm["xyz"], sfm["rgb"] / 255.0
    errors = np.full((len(cameras), len(xyz)), np.inf)
    for i, (cam, photo) in enumerate(zip(cameras, photos)):
        uv, z = distorted_pixels(cam, xyz, k1)
        ok = inside(cam, uv, z)
        px = np.floor(uv[ok]).astype(int)
        errors[i, ok] = np.abs(photo[px[:, 1], px[:, 0]] - rgb[ok]).max(axis=1)
    return float((np.sort(errors, axis=0)[1] < 0.05).mean())


def test_sfm_point_colours_match_their_images(loaded, photos, sfm, k1):
    agree = colour_agreement(loaded["text"][0], photos, sfm, k1)
    assert agree > 0.8
    # Controls: the conjugate quaternions (each rotation transposed, the usual
    # mistake with COLMAP's world-to-camera convention), and transforms.json read
    # without the OpenGL -> OpenCV axis flip, agree no better than chance.
    transposed = [arap_gs.Camera(c.width, c.height, c.fx, c.fy, c.cx, c.cy, np.asarray(c.R_wc).T, c.t_wc)
                  for c in loaded["text"][0]]
    raw = colour_agreement(transposed, photos, sfm, k1)
    unflipped = []
    for cam in loaded["nerf"][0]:
        c = arap_gs.Camera(cam.width, cam.height, cam.fx, cam.fy, cam.cx, cam.cy,
                           np.diag([1.0, -1.0, -1.0]) @ cam.R_wc, np.diag([1.0, -1.0, -1.0]) @ cam.t_wc)
        unflipped.append(c)
    assert raw < 0.55 and colour_agreement(unflipped, photos, sfm, k1) < 0.55


def test_distortion_is_reported_with_its_size(loaded, k1):
    for key in ("text", "binary", "nerf"):
        (warning,) = loaded[key][1]["warnings"]
        assert "SIMPLE_RADIAL" in warning and "pinhole" in warning
        reported = float(re.search(r"up to ([0-9.]+) px", warning).group(1))
        cam = loaded[key][0][0]
        corners = np.array([[0, 0], [cam.width, 0], [0, cam.height], [cam.width, cam.height]], float)
        x, y = (corners[:, 0] - cam.cx) / cam.fx, (corners[:, 1] - cam.cy) / cam.fy
        r2 = x * x + y * y
        assert reported == pytest.approx(np.max(cam.fx * np.sqrt(r2) * k1 * r2), abs=0.006)
    assert loaded["3dgs"][1]["warnings"] == []


def test_images_are_found_and_checked(snow, text_model, tmp_path):
    images = snow / "input_8"
    cameras, info = arap_gs.load_cameras(text_model, images_dir=images, require_images=True)
    assert all(pathlib.Path(p).is_file() for p in info["image_paths"])
    assert [pathlib.Path(p).name for p in info["image_paths"]] == [c.name for c in cameras]
    # One image missing.
    partial = tmp_path / "images"
    partial.mkdir()
    for p in sorted(images.iterdir())[1:]:
        (partial / p.name).symlink_to(p)
    with pytest.raises(ValueError, match=r"1 of 97 images not found in .*images \(20240212_003919\.jpg\)"):
        arap_gs.load_cameras(text_model, images_dir=partial, require_images=True)
    # Without require_images the gap is reported as an empty path.
    _, info = arap_gs.load_cameras(text_model, images_dir=partial)
    assert info["image_paths"][0] == "" and all(info["image_paths"][1:])


def test_image_size_must_match_its_camera(snow):
    with pytest.raises(ValueError, match=r"image is 504x378 but its camera .* is 3958x2968 \(inconsistent sizes\)"):
        arap_gs.load_cameras(snow / "cameras_fullres_3dgs.json", images_dir=snow / "input_8", require_images=True)
