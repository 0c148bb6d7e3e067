"""COLMAP models: tracks and 2D points (text and binary), distortion warnings,
format detection, and the errors for malformed files."""

import re
import shutil
import struct

import numpy as np
import pytest

import arap_gs
from colmap_files import read_text_model, write_binary_model, write_text_model
from conftest import data_file

NOISE_PX = 0.2


def snow_model():
    """The snowmiku text model as shipped (COLMAP's world-to-camera quaternions)."""
    return read_text_model(data_file("snowmiku/sparse_8/0"))


def project_with_k1(camera, xyz, k1):
    pc = xyz @ np.asarray(camera.R_wc).T + np.asarray(camera.t_wc)
    x, y = pc[:, 0] / pc[:, 2], pc[:, 1] / pc[:, 2]
    radial = 1 + k1 * (x * x + y * y)
    return np.stack([camera.fx * x * radial + camera.cx, camera.fy * y * radial + camera.cy], 1), pc[:, 2]


@pytest.fixture(scope="module")
def tracked(tmp_path_factory):
    """The real poses and 1500 real SfM points, with tracks and 2D observations
    made here: the SIMPLE_RADIAL projection plus uniform noise of +-NOISE_PX."""
    model = snow_model()
    k1 = model["cameras"][0]["params"][3]
    folder = tmp_path_factory.mktemp("tracked")
    write_text_model(folder / "plain", dict(model, points=[]))
    cameras, _ = arap_gs.load_cameras(folder / "plain")
    rng = np.random.default_rng(0)
    points = [p for i, p in enumerate(model["points"]) if i % 17 == 0][:1500]
    xyz = np.array([p["xyz"] for p in points])
    for image, cam in zip(model["images"], cameras):
        uv, z = project_with_k1(cam, xyz, k1)
        seen = np.flatnonzero((z > 0) & (uv[:, 0] >= 0) & (uv[:, 0] < 504) & (uv[:, 1] >= 0) & (uv[:, 1] < 378))
        for j in seen[rng.random(len(seen)) < 0.3]:
            points[j]["track"].append((image["id"], len(image["xy"])))
            image["xy"].append(tuple(uv[j] + rng.uniform(-NOISE_PX, NOISE_PX, 2)))
            image["point3d_ids"].append(points[j]["id"])
        image["xy"].append((1.5, 2.5))  # a keypoint without a 3D point
        image["point3d_ids"].append(-1)
    model["points"] = points
    write_text_model(folder / "text", model)
    write_binary_model(folder / "binary", model)
    return {"text": folder / "text", "binary": folder / "binary", "k1": k1, "model": model}


@pytest.mark.parametrize("form", ["text", "binary"])
def test_tracks_link_points_to_their_observations(tracked, form):
    m = arap_gs.read_colmap(tracked[form])
    pts = m["points"]
    images = {im["id"]: im for im in m["images"]}
    assert len(pts["ids"]) == 1500 and pts["track_offsets"][-1] == len(pts["track_image_ids"]) > 3000
    for i in range(0, 1500, 7):
        for k in range(pts["track_offsets"][i], pts["track_offsets"][i + 1]):
            image = images[pts["track_image_ids"][k]]
            assert image["points2d_point3d_id"][pts["track_point2d_index"][k]] == pts["ids"][i]
    assert all(im["points2d_point3d_id"][-1] == -1 for im in m["images"])
    expected = tracked["model"]["images"][3]["xy"]
    np.testing.assert_array_equal(m["images"][3]["points2d_xy"], np.array(expected))


@pytest.mark.parametrize("form", ["text", "binary"])
def test_reprojection_of_every_observation(tracked, form):
    m = arap_gs.read_colmap(tracked[form])
    cams = {im["id"]: cam for im, cam in zip(m["images"], m["pinhole_cameras"])}
    images = {im["id"]: im for im in m["images"]}
    pts, k1 = m["points"], tracked["k1"]
    owner = np.repeat(np.arange(len(pts["ids"])), np.diff(pts["track_offsets"]))
    with_k1, pinhole_only = [], []
    for image_id, cam in cams.items():
        sel = pts["track_image_ids"] == image_id
        xyz = pts["xyz"][owner[sel]]
        observed = images[image_id]["points2d_xy"][pts["track_point2d_index"][sel]]
        uv, _ = project_with_k1(cam, xyz, k1)
        with_k1.append(np.linalg.norm(uv - observed, axis=1))
        uvz = cam.project(xyz)
        assert np.all(uvz[:, 2] > 0) and np.all((uvz[:, :2] >= 0) & (uvz[:, :2] < [cam.width, cam.height]))
        pinhole_only.append(np.linalg.norm(uvz[:, :2] - observed, axis=1))
    with_k1, pinhole_only = np.concatenate(with_k1), np.concatenate(pinhole_only)
    assert len(with_k1) == len(owner)
    # With the test's own k1 the error is the noise put in; the pinhole
    # approximation alone is off by up to the distortion the warning reports.
    assert max(with_k1) <= NOISE_PX * np.sqrt(2) + 1e-9
    (warning,) = m["warnings"]
    bound = float(re.search(r"up to ([0-9.]+) px", warning).group(1))
    assert 1.0 < max(pinhole_only) <= bound + NOISE_PX * np.sqrt(2)


def test_distortion_warnings_per_model(tmp):
    w, h = 640, 480
    model = {"cameras": [
        {"id": 1, "model": "PINHOLE", "width": w, "height": h, "params": [500, 510, 320, 240]},
        {"id": 2, "model": "OPENCV", "width": w, "height": h, "params": [500, 510, 320, 240, -0.1, 0.02, 0.001, -0.002]},
        {"id": 3, "model": "OPENCV_FISHEYE", "width": w, "height": h, "params": [300, 300, 320, 240, 0.1, 0, 0, 0]},
        {"id": 4, "model": "RADIAL", "width": w, "height": h, "params": [500, 320, 240, 0, 0]}],
        "images": [{"id": i, "qvec": [1, 0, 0, 0], "tvec": [0, 0, 0], "camera_id": i, "name": f"{i}.png",
                    "xy": [], "point3d_ids": []} for i in (1, 2, 3, 4)],
        "points": []}
    write_text_model(tmp, model)
    cameras, info = arap_gs.load_cameras(tmp)
    assert [(c.fx, c.fy, c.cx, c.cy) for c in cameras] == [(500, 510, 320, 240), (500, 510, 320, 240),
                                                           (300, 300, 320, 240), (500, 500, 320, 240)]
    opencv, fisheye = info["warnings"]  # PINHOLE and a zero-distortion RADIAL give none
    assert "camera 2 is OPENCV (k1=-0.1, k2=0.02, p1=0.001, p2=-0.002)" in opencv
    k1, k2, p1, p2 = -0.1, 0.02, 0.001, -0.002
    worst = 0
    for u, v in ((0, 0), (w, 0), (0, h), (w, h)):
        x, y = (u - 320) / 500, (v - 240) / 510
        r2 = x * x + y * y
        radial = 1 + k1 * r2 + k2 * r2 * r2
        xd = x * radial + 2 * p1 * x * y + p2 * (r2 + 2 * x * x)
        yd = y * radial + p1 * (r2 + 2 * y * y) + 2 * p2 * x * y
        worst = max(worst, np.hypot((xd - x) * 500, (yd - y) * 510))
    assert float(re.search(r"up to ([0-9.]+) px", opencv).group(1)) == pytest.approx(worst, abs=0.006)
    assert "OPENCV_FISHEYE" in fisheye and "fisheye projection" in fisheye


def small_model():
    return {"cameras": [{"id": 1, "model": "SIMPLE_PINHOLE", "width": 64, "height": 48, "params": [50, 32, 24]}],
            "images": [{"id": 1, "qvec": [1, 0, 0, 0], "tvec": [0, 0, 2], "camera_id": 1, "name": "a.png",
                        "xy": [(10.0, 12.0)], "point3d_ids": [7]},
                       {"id": 2, "qvec": [0.9, 0.1, 0, 0], "tvec": [0, 0, 2], "camera_id": 1, "name": "b.png",
                        "xy": [], "point3d_ids": []}],
            "points": [{"id": 7, "xyz": [0.1, 0.2, 0.3], "rgb": [1, 2, 3], "error": 0.5, "track": [(1, 0)]}]}


def test_format_detection_and_default_image_folder(tmp):
    write_text_model(tmp / "scene" / "sparse" / "0", small_model())
    (tmp / "scene" / "images").mkdir()
    (tmp / "scene" / "images" / "a.png").write_bytes(b"")
    for path in (tmp / "scene", tmp / "scene" / "sparse" / "0", tmp / "scene" / "sparse" / "0" / "images.txt"):
        cameras, info = arap_gs.load_cameras(path)
        assert info["format"] == "colmap-text" and len(cameras) == 2
        assert info["image_paths"] == [str(tmp / "scene" / "images" / "a.png"), ""]
    # The quaternion is normalised.
    np.testing.assert_allclose(cameras[1].R_wc @ cameras[1].R_wc.T, np.eye(3), atol=1e-12)
    with pytest.raises(ValueError, match=r"1 of 2 images not found in .*scene/images \(b\.png\)"):
        arap_gs.load_cameras(tmp / "scene", require_images=True)


def write_lines(folder, name, text):
    folder.mkdir(parents=True, exist_ok=True)
    (folder / name).write_text(text)


@pytest.mark.parametrize("name,text,message", [
    ("cameras.txt", "# c\n1 PINHOLE 64 48 50 50 32 24\n2 EQUIRECT 64 48 1 2 3\n",
     r"cameras\.txt:3: unknown camera model 'EQUIRECT' \(known: SIMPLE_PINHOLE, PINHOLE, SIMPLE_RADIAL"),
    ("cameras.txt", "1 SIMPLE_RADIAL 64 48 50 32 24\n",
     r"cameras\.txt:1: SIMPLE_RADIAL has 4 parameters \(f, cx, cy, k\), got 3"),
    ("cameras.txt", "1 PINHOLE 64 -48 50 50 32 24\n", r"cameras\.txt:1: image size must be positive"),
    ("cameras.txt", "1 PINHOLE 64 48 50 fifty 32 24\n",
     r"cameras\.txt:1: camera parameter: expected a finite number, got 'fifty'"),
    ("images.txt", "1 1 0 0 0 0 0 2 1 a.png\n\n2 1 abc 0 0 0 0 2 1 b.png\n\n",
     r"images\.txt:3: quaternion: expected a finite number, got 'abc'"),
    ("images.txt", "1 1 0 0 0 0 0 2\n", r"images\.txt:1: expected IMAGE_ID QW QX QY QZ TX TY TZ CAMERA_ID NAME, got 8 values"),
    ("images.txt", "1 1 0 0 0 0 0 2 1 a.png\n1.0 2.0\n", r"images\.txt:2: POINTS2D must be triples X Y POINT3D_ID, got 2 values"),
    ("images.txt", "1 1 0 0 0 0 0 2 9 a.png\n\n", r"images\.txt: image 1 \('a\.png'\) uses camera 9, which the cameras file does not define"),
    ("images.txt", "1 1 0 0 0 0 0 2 1 a.png\n\n1 1 0 0 0 0 0 2 1 b.png\n\n", r"images\.txt: image id 1 appears twice"),
    ("images.txt", "1 0 0 0 0 0 0 2 1 a.png\n\n", r"image 1 \('a\.png'\): quaternion must be finite and non-zero"),
    ("points3D.txt", "7 0.1 0.2 0.3 1 2 3 0.5 1\n", r"points3D\.txt:1: expected POINT3D_ID X Y Z R G B ERROR followed by"),
    ("points3D.txt", "7 0.1 0.2 0.3 1 2 300 0.5\n", r"points3D\.txt:1: colour must be in 0\.\.255, got 300"),
    ("points3D.txt", "7 0.1 0.2 0.3 1 2 3 0.5 5 0\n", r"point 7 is tracked in image 5, which the images file does not have"),
    ("points3D.txt", "7 0.1 0.2 0.3 1 2 3 0.5 1 3\n", r"point 7 is tracked in image 1 at 2D point 3, but that image has 1 2D points"),
])
def test_malformed_text_models(tmp, name, text, message):
    write_text_model(tmp, small_model())
    write_lines(tmp, name, text)
    with pytest.raises(ValueError, match=message):
        arap_gs.read_colmap(tmp)


def test_missing_model_files(tmp):
    with pytest.raises(ValueError, match=r"nowhere: not found"):
        arap_gs.load_cameras(tmp / "nowhere")
    (tmp / "empty").mkdir()
    with pytest.raises(ValueError, match=r"empty: no cameras found: expected a COLMAP model"):
        arap_gs.load_cameras(tmp / "empty")
    write_text_model(tmp / "m", small_model())
    (tmp / "m" / "points3D.txt").unlink()
    assert len(arap_gs.load_cameras(tmp / "m")[0]) == 2  # cameras need no points
    with pytest.raises(ValueError, match=r"points3D\.txt not found"):
        arap_gs.read_colmap(tmp / "m")
    with pytest.raises(ValueError, match=r"not a folder"):
        arap_gs.read_colmap(tmp / "m" / "cameras.txt")


def test_binary_model_matches_text_and_detects_damage(tmp):
    write_text_model(tmp / "t", small_model())
    write_binary_model(tmp / "b", small_model())
    t, b = arap_gs.read_colmap(tmp / "t"), arap_gs.read_colmap(tmp / "b")
    assert t["cameras"] == b["cameras"] and b["binary"]
    np.testing.assert_array_equal(t["points"]["xyz"], b["points"]["xyz"])
    images = (tmp / "b" / "images.bin").read_bytes()
    for cut in (4, 40, 80, len(images) - 3):
        damaged = tmp / f"cut{cut}"
        shutil.copytree(tmp / "b", damaged)
        (damaged / "images.bin").write_bytes(images[:cut])
        with pytest.raises(ValueError, match=r"images\.bin: truncated file: ends at byte %d while reading" % cut):
            arap_gs.read_colmap(damaged)
    (tmp / "b" / "images.bin").write_bytes(images + b"\0\0")
    with pytest.raises(ValueError, match=r"images\.bin: 2 unexpected bytes after the last entry"):
        arap_gs.read_colmap(tmp / "b")
    (tmp / "b" / "images.bin").write_bytes(images)
    cameras = bytearray((tmp / "b" / "cameras.bin").read_bytes())
    cameras[12:16] = struct.pack("<i", 42)
    (tmp / "b" / "cameras.bin").write_bytes(bytes(cameras))
    with pytest.raises(ValueError, match=r"cameras\.bin: at byte 16: camera 0: unknown camera model id 42"):
        arap_gs.read_colmap(tmp / "b")
    (tmp / "b" / "cameras.bin").write_bytes(struct.pack("<Q", 10**15))
    with pytest.raises(ValueError, match=r"cameras\.bin: truncated file: ends at byte 8 while reading the camera count"):
        arap_gs.read_colmap(tmp / "b")
