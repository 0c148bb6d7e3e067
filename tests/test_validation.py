"""The façade's argument checks (arap_gs._validate): each validator, and that every public function
refuses the same bad input with the same message ("NAME: expected ..., got ...").

One rule for whole numbers: a Python or numpy integer; 3.0, "3" and True are refused everywhere.
"""

import re

import numpy as np
import pytest

import arap_gs
from arap_gs import _validate as check
from arap_gs.cli import main
from helpers import random_scene

SCENE = random_scene(20, degree=1, seed=3)
CAMERA = arap_gs.look_at((0, 0, -4), (0, 0, 0), up=(0, -1, 0), width=24, height=20)


def message_of(call):
    with pytest.raises(ValueError) as info:
        call()
    return str(info.value)


# --- each validator ----------------------------------------------------------------------------

@pytest.mark.parametrize("value", [1, 7, np.int64(3), np.uint8(2)])
def test_positive_int_takes_integers_and_returns_ints(value):
    out = check.positive_int(value, "n")
    assert out == int(value) and type(out) is int


@pytest.mark.parametrize("value", [0, -2, 3.0, 2.5, "3", True, np.bool_(True), None, np.float64(4.0), [1]])
def test_positive_int_refuses_the_rest(value):
    expected = f"count: expected a positive integer, got {value!r}"
    assert message_of(lambda: check.positive_int(value, "count")) == expected


def test_non_negative_int():
    assert check.non_negative_int(0, "seed") == 0 and check.non_negative_int(np.int32(5), "seed") == 5
    for value in (-1, 1.0, "0", False):
        assert message_of(lambda: check.non_negative_int(value, "seed")) == \
            f"seed: expected a non-negative integer, got {value!r}"


def test_integer_with_bounds():
    assert check.integer(-7, "bits") == -7 and check.integer(3, "sh_degree", 0, 3) == 3
    assert message_of(lambda: check.integer(4, "sh_degree", 0, 3)) == "sh_degree: expected an integer in 0..3, got 4"
    assert message_of(lambda: check.integer(2.0, "sh_degree", 0, 3)) == \
        "sh_degree: expected an integer in 0..3, got 2.0"
    assert message_of(lambda: check.integer(16.0, "bits")) == "bits: expected an integer, got 16.0"
    assert message_of(lambda: check.integer(1, "k", 2)) == "k: expected an integer >= 2, got 1"
    assert message_of(lambda: check.integer(9, "k", maximum=8)) == "k: expected an integer <= 8, got 9"


def test_number_and_number_between():
    assert check.number(2, "radius") == 2.0 and check.number(np.float32(0.5), "radius") == 0.5
    for value in ("1", True, np.nan, np.inf, None):
        assert message_of(lambda: check.number(value, "radius")) == f"radius: expected a finite number, got {value!r}"
    assert check.number_between(50, "fov_x_deg", 0, 180) == 50.0
    for value in (0, 180, -5.0, np.nan, "50"):
        assert message_of(lambda: check.number_between(value, "fov_x_deg", 0, 180)) == \
            f"fov_x_deg: expected a number in (0, 180), got {value!r}"


def test_vector3():
    out = check.vector3((1, 2, 3), "up")
    assert out.dtype == np.float64 and out.tolist() == [1.0, 2.0, 3.0]
    assert message_of(lambda: check.vector3((0, 0), "up")) == "up: expected 3 finite numbers, got shape (2,)"
    assert message_of(lambda: check.vector3([[1, 2, 3]], "up")) == "up: expected 3 finite numbers, got shape (1, 3)"
    assert message_of(lambda: check.vector3("red", "up")) == "up: expected 3 finite numbers, got 'red'"
    assert message_of(lambda: check.vector3((np.nan, 0, 0), "up")) == \
        "up: expected 3 finite numbers, got [nan, 0.0, 0.0]"
    assert check.vector((1, 2), "xy", 2).shape == (2,)


def test_comma_separated_numbers():
    assert check.comma_separated_numbers("1,2.5,-3", 3, "--up") == [1.0, 2.5, -3.0]
    for text in ("0,1", "a,b,c", "1,2,nan", "1,2,3,4"):
        assert message_of(lambda: check.comma_separated_numbers(text, 3, "--up")) == \
            f"--up: expected 3 comma-separated numbers, got {text!r}"


def test_integers():
    assert check.integers((0, np.int64(1), 2, 3), "rect", 4, "four integers") == [0, 1, 2, 3]
    for value in ((1, 2, 3), (0.5, 0, 3, 3), 7, (True, 0, 1, 1)):
        assert message_of(lambda: check.integers(value, "rect", 4, "four integers")) == \
            f"rect: expected four integers, got {value!r}"


def test_indices():
    out = check.indices([2, 0], "subset", 3)
    assert out.dtype == np.int64 and out.flags.c_contiguous and out.tolist() == [2, 0]
    assert check.indices([], "subset", 3).size == 0
    assert message_of(lambda: check.indices([[0]], "subset", 3)) == \
        "subset: expected a 1-D array of integer indices, got shape (1, 1) int64"
    assert message_of(lambda: check.indices([0.5], "subset", 3)) == \
        "subset: expected a 1-D array of integer indices, got shape (1,) float64"
    assert message_of(lambda: check.indices([-1, 3], "subset", 3)) == \
        "subset: expected indices in 0..2, got indices from -1 to 3"


def test_numeric_array_and_array_of_shape():
    out = check.numeric_array([[1, 2]], "v_rgb")
    assert out.dtype == np.float32 and out.shape == (1, 2)
    assert message_of(lambda: check.numeric_array([["a"]], "v_rgb")) == "v_rgb: expected a numeric array, got dtype <U1"
    assert check.array_of_shape(np.zeros((4, 3)), "means", (None, 3)).dtype == np.float32
    assert message_of(lambda: check.array_of_shape(np.zeros((4, 2)), "means", (None, 3))) == \
        "means: expected an array of shape (N, 3), got shape (4, 2)"
    assert message_of(lambda: check.array_of_shape(np.zeros(3), "opacity", (4,))) == \
        "opacity: expected an array of shape (4,), got shape (3,)"


def test_optional_dict_scene_and_camera():
    assert check.optional_dict(None, "out") is None and check.optional_dict({}, "out") == {}
    assert message_of(lambda: check.optional_dict([], "out")) == \
        "out: expected a dict returned by an earlier call, got list"
    assert check.scene(SCENE) is SCENE and check.camera(CAMERA) is CAMERA
    assert message_of(lambda: check.scene({}, "original")) == "original: expected an arap_gs.Scene, got dict"
    assert message_of(lambda: check.camera(SCENE)) == "camera: expected an arap_gs.Camera, got Scene"


def test_refuse_shows_large_arrays_by_shape():
    assert message_of(lambda: check.refuse("x", "something", np.zeros(20))) == \
        "x: expected something, got an array of shape (20,)"
    assert message_of(lambda: check.refuse("x", "something", np.zeros(2))) == "x: expected something, got [0.0, 0.0]"


# --- every public function refuses the same inputs the same way --------------------------------

def _orbit(**kw):
    return arap_gs.orbit_cameras(**{"center": (0, 0, 0), "radius": 2.0, **kw})


def _orbit_radius(**kw):
    return arap_gs.orbit_radius(**{"box_min": (-1, -1, -1), "box_max": (1, 1, 1), **kw})


def _look_at(**kw):
    return arap_gs.look_at(**{"eye": (0, 0, -3), "target": (0, 0, 0), **kw})


def _resize(**kw):
    return arap_gs.resize_camera(**{"camera": CAMERA, "width": 10, "height": 10, **kw})


def _render(**kw):
    return arap_gs.render(**{"scene": SCENE, "camera": CAMERA, **kw})


def _moved_original():
    original = SCENE.copy()
    original.means = original.means - np.float32([0.5, 0, 0])
    return original


def _orbit_around_edit(**kw):
    return arap_gs.orbit_around_edit(**{"deformed": SCENE, "original": _moved_original(), **kw})


def _refine(**kw):
    # The arguments are checked before any prior is loaded or anything is rendered.
    return arap_gs.refine(**{"deformed": SCENE, "original": _moved_original(), "prior": "none", **kw})


def _write_image(tmp_path, **kw):
    return arap_gs.write_image(**{"image": np.zeros((4, 4, 3), np.float32), "path": tmp_path / "x.png", **kw})


POSITIVE = [  # (call taking the argument as a keyword, keyword, name in the message)
    (_orbit, "count", "count"), (_orbit, "width", "width"), (_orbit, "height", "height"),
    (_orbit_radius, "width", "width"), (_orbit_radius, "height", "height"),
    (_look_at, "width", "width"), (_look_at, "height", "height"),
    (_resize, "width", "width"), (_resize, "height", "height"),
    (_render, "width", "width"), (_render, "height", "height"),
    (_orbit_around_edit, "count", "orbit"), (_orbit_around_edit, "size", "size"),
    (_refine, "iterations", "iterations"), (_refine, "orbit", "orbit"), (_refine, "size", "size"),
    (lambda **kw: arap_gs.load_prior("none", **kw), "command_scale", "prior_scale"),
]


@pytest.mark.parametrize("value", [0, -3, 3.0, "3", True])
@pytest.mark.parametrize("call, keyword, name", POSITIVE, ids=lambda p: p if isinstance(p, str) else None)
def test_whole_number_arguments_are_refused_alike(call, keyword, name, value):
    expected = f"{name}: expected a positive integer, got {value!r}"
    assert message_of(lambda: call(**{keyword: value})) == expected
    assert message_of(lambda: check.positive_int(value, name)) == expected


@pytest.mark.parametrize("value", [-1, 1.0, "0", False])
@pytest.mark.parametrize("call, keyword", [(_render, "threads"), (_refine, "seed")])
def test_non_negative_arguments_are_refused_alike(call, keyword, value):
    assert message_of(lambda: call(**{keyword: value})) == f"{keyword}: expected a non-negative integer, got {value!r}"


def test_a_whole_number_given_as_a_float_is_refused_where_it_used_to_pass():
    # cameras.py once accepted 3.0 for a count or a size; now every function refuses it.
    for call in (lambda: _orbit(count=3.0), lambda: _look_at(width=24.0), lambda: _resize(height=10.0)):
        assert re.fullmatch(r"\w+: expected a positive integer, got \d+\.0", message_of(call))


VECTORS = [
    (_orbit, "center"), (_orbit, "up"), (_orbit_radius, "box_min"), (_orbit_radius, "box_max"),
    (_look_at, "eye"), (_look_at, "target"), (_look_at, "up"), (_render, "background"),
]


@pytest.mark.parametrize("value, shown", [((0, 0), "shape (2,)"), ([[0, 0, 1]], "shape (1, 3)"), ("red", "'red'"),
                                          ((np.inf, 0, 1), "[inf, 0.0, 1.0]")])
@pytest.mark.parametrize("call, keyword", VECTORS)
def test_three_number_arguments_are_refused_alike(call, keyword, value, shown):
    assert message_of(lambda: call(**{keyword: value})) == f"{keyword}: expected 3 finite numbers, got {shown}"


@pytest.mark.parametrize("value", [0, 180, "50", np.nan])
@pytest.mark.parametrize("call", [_orbit_radius, _look_at])
def test_field_of_view_is_refused_alike(call, value):
    assert message_of(lambda: call(fov_x_deg=value)) == f"fov_x_deg: expected a number in (0, 180), got {value!r}"


@pytest.mark.parametrize("call, keyword, expected", [
    (_render, "scene", "an arap_gs.Scene"), (_render, "camera", "an arap_gs.Camera"),
    (_resize, "camera", "an arap_gs.Camera"), (_refine, "deformed", "an arap_gs.Scene"),
    (_refine, "original", "an arap_gs.Scene"), (_refine, "out", "an arap_gs.Scene"),
    (_orbit_around_edit, "deformed", "an arap_gs.Scene"),
    (lambda **kw: arap_gs.moved_mask(**{"deformed": SCENE, "original": SCENE, **kw}), "original", "an arap_gs.Scene"),
    (lambda **kw: arap_gs.save_ply(path="unused.ply", **kw), "scene", "an arap_gs.Scene"),
    (lambda **kw: arap_gs.scene_info(**kw), "scene", "an arap_gs.Scene"),
])
def test_object_arguments_are_refused_alike(call, keyword, expected):
    assert message_of(lambda: call(**{keyword: "x"})) == f"{keyword}: expected {expected}, got str"


def test_refine_names_each_camera():
    message = message_of(lambda: _refine(cameras=[CAMERA, "x"]))
    assert message == "cameras[1]: expected an arap_gs.Camera, got str"


def test_render_arguments():
    assert message_of(lambda: _render(rect=(0, 0, 4))) == \
        "rect: expected four integers (x0, y0, x1, y1), got (0, 0, 4)"
    assert message_of(lambda: _render(sh_degree=4)) == "sh_degree: expected an integer in 0..3, got 4"
    assert message_of(lambda: _render(subset=[SCENE.count])) == \
        f"subset: expected indices in 0..{SCENE.count - 1}, got indices from {SCENE.count} to {SCENE.count}"
    assert message_of(lambda: arap_gs.Renderer().render(SCENE, CAMERA, out=[])) == \
        "out: expected a dict returned by an earlier call, got list"
    renderer = arap_gs.Renderer()
    renderer.render(SCENE, CAMERA)
    assert message_of(lambda: renderer.backward([["a"]])) == "v_rgb: expected a numeric array, got dtype <U1"


def test_write_image_whole_numbers(tmp_path):
    assert message_of(lambda: _write_image(tmp_path, bits=16.0)) == "bits: expected an integer, got 16.0"
    assert message_of(lambda: _write_image(tmp_path, quality="95")) == "quality: expected an integer, got '95'"
    assert message_of(lambda: _write_image(tmp_path, image=np.zeros((4, 4, 5)))) == \
        "image: expected 1, 3 or 4 channels, got 5"
    assert not (tmp_path / "x.png").exists()
    _write_image(tmp_path, bits=np.int64(16))
    assert (tmp_path / "x.png").exists()


def test_scene_from_arrays_shapes():
    n = 4
    args = dict(f_dc=np.zeros((n, 3)), opacity=np.zeros(n), log_scales=np.zeros((n, 3)),
                rotations=np.tile([1.0, 0, 0, 0], (n, 1)))
    assert message_of(lambda: arap_gs.scene_from_arrays(np.zeros((n, 2)), **args)) == \
        "means: expected an array of shape (N, 3), got shape (4, 2)"
    assert message_of(lambda: arap_gs.scene_from_arrays(np.zeros((n, 3)), f_rest=np.zeros((n, 10)), **args)) == \
        "f_rest: expected 0, 9, 24 or 45 columns, got 10"


@pytest.mark.parametrize("option, value, expected", [
    ("--orbit", "0", "--orbit: expected a positive integer, got 0"),
    ("--width", "-4", "--width: expected a positive integer, got -4"),
    ("--height", "0", "--height: expected a positive integer, got 0"),
    ("--background", "1,2", "--background: expected 3 comma-separated numbers, got '1,2'"),
    ("--up", "0,x,1", "--up: expected 3 comma-separated numbers, got '0,x,1'"),
])
def test_the_cli_refuses_in_the_same_format(tmp_path, capsys, option, value, expected):
    arap_gs.save_ply(SCENE, tmp_path / "s.ply")
    args = ["render", str(tmp_path / "s.ply"), "-o", str(tmp_path / "x.png"), "--quiet"]
    args += [option, value] if option == "--orbit" else ["--orbit", "2", option, value]
    assert main(args) == 2
    assert capsys.readouterr().err.strip() == f"arap_gs render: error: {expected}"
    assert not list(tmp_path.glob("x*.png"))
