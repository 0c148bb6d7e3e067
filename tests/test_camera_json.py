"""transforms.json and 3DGS cameras.json loaders, and the orbit / look-at cameras."""

import json
import math

import numpy as np
import pytest

import arap_gs


def gl_camera_to_world(eye, target, up):
    """OpenGL camera-to-world (x right, y up, looking along -z), built here."""
    eye, target, up = (np.asarray(v, float) for v in (eye, target, up))
    back = eye - target
    back /= np.linalg.norm(back)
    right = np.cross(up, back)
    right /= np.linalg.norm(right)
    m = np.eye(4)
    m[:3, 0], m[:3, 1], m[:3, 2], m[:3, 3] = right, np.cross(back, right), back, eye
    return m


def write_json(path, data):
    path.write_text(json.dumps(data))
    return path


def test_transforms_json_axes_and_intrinsics(tmp):
    m = gl_camera_to_world((0, -4, 3), (0, 0, 0), (0, 0, 1))
    path = write_json(tmp / "transforms.json", {
        "w": 200, "h": 100, "fl_x": 150.0, "cx": 101.0,
        "frames": [{"file_path": "a.png", "transform_matrix": m.tolist()},
                   {"file_path": "b.png", "transform_matrix": m[:3].tolist(), "fl_x": 90.0, "fl_y": 80.0, "cy": 40.0}]})
    (a, b), info = arap_gs.load_cameras(path)
    assert info["format"] == "nerf-transforms" and info["warnings"] == []
    assert (a.width, a.height, a.fx, a.fy, a.cx, a.cy) == (200, 100, 150, 150, 101, 50)
    assert (b.fx, b.fy, b.cx, b.cy) == (90, 80, 101, 40)
    np.testing.assert_allclose(a.center, (0, -4, 3), atol=1e-12)
    # The target lands on the principal point in front; world up is image up.
    u, v, z = a.project(np.array([[0.0, 0, 0], [0, 0, 1]]))[:, :3].T
    assert (u[0], v[0]) == pytest.approx((101, 50), abs=1e-9) and z[0] == pytest.approx(5)
    assert v[1] < v[0] and u[1] == pytest.approx(u[0], abs=1e-9)
    np.testing.assert_allclose(a.R_wc, b.R_wc, atol=0)


def test_transforms_json_sizes_from_images_and_angle(tmp):
    (tmp / "train").mkdir()
    arap_gs.write_image(np.zeros((30, 40, 3)), tmp / "train" / "r_0.png")
    m = gl_camera_to_world((0, 0, 4), (0, 0, 0), (0, 1, 0))
    path = write_json(tmp / "transforms_train.json", {
        "camera_angle_x": 0.8, "frames": [{"file_path": "./train/r_0", "transform_matrix": m.tolist()}]})
    (cam,), info = arap_gs.load_cameras(path, require_images=True)
    assert (cam.width, cam.height) == (40, 30)
    assert cam.fx == pytest.approx(20 / math.tan(0.4)) and cam.fy == cam.fx
    assert info["image_paths"] == [str(tmp / "train" / "r_0.png")]
    # A folder holding it is found too.
    assert arap_gs.load_cameras(tmp)[1]["source"] == str(path)


def test_transforms_json_distortion_is_reported(tmp):
    m = gl_camera_to_world((0, 0, 4), (0, 0, 0), (0, 1, 0)).tolist()
    path = write_json(tmp / "t.json", {"camera_model": "OPENCV", "w": 100, "h": 80, "fl_x": 90, "k1": -0.05,
                                       "p1": 0.001, "frames": [{"file_path": "a", "transform_matrix": m}] * 3})
    (warning,) = arap_gs.load_cameras(path)[1]["warnings"]
    assert "3 frame(s) have camera model OPENCV with distortion: approximated by the pinhole part" in warning
    assert "up to" in warning
    path = write_json(tmp / "f.json", {"camera_model": "OPENCV_FISHEYE", "w": 100, "h": 80, "fl_x": 90,
                                       "frames": [{"file_path": "a", "transform_matrix": m}]})
    assert "fisheye projection" in arap_gs.load_cameras(path)[1]["warnings"][0]


GOOD = gl_camera_to_world((0, 0, 4), (0, 0, 0), (0, 1, 0)).tolist()


@pytest.mark.parametrize("text,message", [
    ('{"w": 10,\n "h": 10,\n "frames": [}', r"t\.json: not valid JSON \(parse error at line 3, column 13"),
    ('{"w": 10, "h": 10, "fl_x": 5}', r"t\.json: not a camera file: expected a transforms\.json object with 'frames'"),
    ('{"frames": [], "w": 1}', r"expected a non-empty 'frames' list"),
    ('{"fl_x": 5, "frames": [{"transform_matrix": %s}]}' % GOOD, r"frame 0: missing 'file_path'"),
    ('{"fl_x": 5, "frames": [{"file_path": "a"}]}', r"frame 0: no 'w'/'h' given and the image size cannot be read"),
    ('{"w": 10, "h": 10, "frames": [{"file_path": "a", "transform_matrix": %s}]}' % GOOD,
     r"frame 0: no focal length: give 'fl_x' or 'camera_angle_x'"),
    ('{"w": 10, "h": 10, "fl_x": "5", "frames": [{"file_path": "a"}]}', r"t\.json: 'fl_x' must be a number, got \"5\""),
    ('{"w": 10.5, "h": 10, "fl_x": 5, "frames": [{"file_path": "a", "transform_matrix": %s}]}' % GOOD,
     r"'w' must be a positive whole number of pixels"),
    ('{"w": 10, "h": 10, "camera_angle_x": 4, "frames": [{"file_path": "a", "transform_matrix": %s}]}' % GOOD,
     r"'camera_angle_x' must be a field of view in radians in \(0, pi\)"),
    ('{"w": 10, "h": 10, "fl_x": 5, "frames": [{"file_path": "a", "transform_matrix": [[1, 0], [0, 1]]}]}',
     r"frame 0: 'transform_matrix' must be a 4x4 nested list of numbers"),
    ('{"w": 10, "h": 10, "fl_x": 5, "frames": [{"file_path": "a", "transform_matrix": '
     '[[2, 0, 0, 0], [0, 2, 0, 0], [0, 0, 2, 0], [0, 0, 0, 1]]}]}',
     r"frame 0: 'transform_matrix': not a rotation matrix .*scaled or mirrored camera poses are not supported"),
    ('{"w": 10, "h": 10, "fl_x": 5, "frames": [{"file_path": "a", "transform_matrix": '
     '[[1, 0, 0, 0], [0, 1, 0, 0], [0, 0, 1, 0], [0, 0, 1, 1]]}]}', r"'transform_matrix' last row must be 0 0 0 1"),
    ('{"camera_model": "EQUIRECTANGULAR", "w": 10, "h": 10, "fl_x": 5, "frames": [{"file_path": "a"}]}',
     r"frame 0: unsupported camera_model 'EQUIRECTANGULAR'"),
    ('{"cameras": []}', r"t\.json: not a camera file"),
])
def test_bad_transforms_json(tmp, text, message):
    (tmp / "t.json").write_text(text)
    with pytest.raises(ValueError, match=message):
        arap_gs.load_cameras(tmp / "t.json")


def gs_entry(i, position, rotation, **extra):
    return dict({"id": i, "img_name": f"im{i}", "width": 80, "height": 60, "position": list(position),
                 "rotation": np.asarray(rotation).tolist(), "fx": 70.0, "fy": 71.0}, **extra)


def test_3dgs_cameras_json(tmp):
    R = arap_gs.look_at((1, 2, 3), (0, 0, 0), up=(0, -1, 0)).R_wc.T  # camera-to-world, OpenCV axes
    path = write_json(tmp / "cameras.json", [gs_entry(0, (1, 2, 3), R), gs_entry(1, (0, 0, -2), np.eye(3))])
    (a, b), info = arap_gs.load_cameras(tmp)
    assert info["format"] == "3dgs-cameras" and info["source"] == str(path)
    np.testing.assert_allclose(a.R_wc, R.T, atol=1e-12)
    np.testing.assert_allclose(a.center, (1, 2, 3), atol=1e-12)
    assert (a.name, a.width, a.height, a.fx, a.fy, a.cx, a.cy) == ("im0", 80, 60, 70, 71, 40, 30)
    assert a.project(np.zeros((1, 3)))[0, :2] == pytest.approx((40, 30), abs=1e-9)
    np.testing.assert_allclose(b.t_wc, (0, 0, 2), atol=1e-12)


@pytest.mark.parametrize("entry,message", [
    ({"fx": None}, r"cameras\.json: camera 0: missing 'fx'"),
    ({"rotation": [[1, 0, 0], [0, 1, 0]]}, r"camera 0: 'rotation' must be a 3x3 nested list of numbers"),
    ({"rotation": [[1, 0, 0], [0, 1, 0], [0, 0, -1]]}, r"camera 0: 'rotation': not a rotation matrix"),
    ({"position": [1, 2]}, r"camera 0: 'position' must be a list of 3 numbers"),
    ({"width": 0}, r"camera 0: 'width' must be a positive whole number of pixels, got 0"),
    ({"fy": -3.0}, r"camera 0: focal lengths must be positive and finite"),
])
def test_bad_3dgs_cameras_json(tmp, entry, message):
    write_json(tmp / "cameras.json", [dict(gs_entry(0, (0, 0, 0), np.eye(3)), **entry)])
    with pytest.raises(ValueError, match=message):
        arap_gs.load_cameras(tmp / "cameras.json")
    write_json(tmp / "cameras.json", [])
    with pytest.raises(ValueError, match=r"expected a non-empty list of cameras"):
        arap_gs.load_cameras(tmp / "cameras.json")


# --- orbit and look-at cameras --------------------------------------------------------


@pytest.mark.parametrize("up", [(0, -1, 0), (0, 1, 0), (0, 0, 1), (0.3, -0.8, 0.5)])
def test_orbit_cameras_look_at_the_centre_with_the_requested_up(up):
    center, radius = np.array([0.5, -1.0, 2.0]), 3.0
    cams = arap_gs.orbit_cameras(center, radius, count=6, elevations_deg=(-30, 0, 20, 90), width=64, height=48,
                                 fov_x_deg=60, up=up)
    u = np.asarray(up, float) / np.linalg.norm(up)
    assert len(cams) == 24 and cams[7].name == "orbit_01_001"
    for i, cam in enumerate(cams):
        elevation = (-30, 0, 20, 90)[i // 6]
        assert cam.project(center[None])[0] == pytest.approx((32, 24, radius), abs=1e-9)
        offset = cam.center - center
        assert np.linalg.norm(offset) == pytest.approx(radius)
        height = offset @ u
        assert math.degrees(math.atan2(height, np.linalg.norm(offset - height * u))) == pytest.approx(elevation, abs=1e-9)
        R = np.asarray(cam.R_wc)
        np.testing.assert_allclose(R @ R.T, np.eye(3), atol=1e-12)
        assert np.linalg.det(R) == pytest.approx(1)
        if elevation != 90:
            assert abs(R[0] @ u) < 1e-12  # no roll: the image x axis is horizontal
            assert -R[1] @ u > 0          # the image's up points along `up`
            assert cam.project((center + 0.1 * u)[None])[0, 1] < 24
    ring = [c.center - center for c in cams[6:12]]
    for a, b in zip(ring, ring[1:] + ring[:1]):
        assert math.degrees(math.acos(a @ b / radius**2)) == pytest.approx(60, abs=1e-9)
    assert cams[6].fx == pytest.approx(32 / math.tan(math.radians(30))) and cams[6].fy == cams[6].fx
    np.testing.assert_allclose(arap_gs.estimate_up(cams[6:12]), u, atol=1e-12)


def test_orbit_radius_frames_the_box():
    lo, hi = np.array([-1.0, -0.5, -2.0]), np.array([1.0, 0.5, 0.0])
    radius = arap_gs.orbit_radius(lo, hi, fov_x_deg=50, width=80, height=40)
    cams = arap_gs.orbit_cameras((lo + hi) / 2, radius, count=8, elevations_deg=(-40, 0, 40), width=80, height=40,
                                 fov_x_deg=50, up=(0, 0, 1))
    corners = np.array([[x, y, z] for x in (lo[0], hi[0]) for y in (lo[1], hi[1]) for z in (lo[2], hi[2])])
    for cam in cams:
        uvz = cam.project(corners)
        assert np.all(uvz[:, 2] > 0) and np.all((uvz[:, 0] > 0) & (uvz[:, 0] < 80) & (uvz[:, 1] > 0) & (uvz[:, 1] < 40))


def test_resize_camera_scales_pixels():
    cam = arap_gs.look_at((0, -3, 1), (0, 0, 0), up=(0, 0, 1), width=100, height=50, fov_x_deg=40)
    small = arap_gs.resize_camera(cam, 25, 10)
    points = np.array([[0.1, 0.2, 0.3], [-0.4, 0.0, 0.2]])
    np.testing.assert_allclose(small.project(points)[:, :2], cam.project(points)[:, :2] * [0.25, 0.2], atol=1e-9)


@pytest.mark.parametrize("kwargs,message", [
    ({"radius": 0}, r"orbit: radius must be positive"),
    ({"count": 0}, r"count: expected a positive integer, got 0"),
    ({"fov_x_deg": 180}, r"orbit: fov_x_deg must be in \(0, 180\)"),
    ({"up": (0, 0, 0)}, r"orbit: up must be a finite non-zero vector"),
    ({"elevations_deg": (95,)}, r"orbit: elevations must be in \[-90, 90\] degrees"),
    ({"center": (0, 0)}, r"center: expected 3 finite numbers, got shape \(2,\)"),
    ({"width": 12.5}, r"width: expected a positive integer, got 12.5"),
])
def test_orbit_arguments_are_validated(kwargs, message):
    args = dict(center=(0, 0, 0), radius=1.0)
    args.update(kwargs)
    with pytest.raises(ValueError, match=message):
        arap_gs.orbit_cameras(**args)
