"""python3 -m arap_gs convert: every format in, the format the output's name asks for out,
checked by reading the output back with the engine and with splat-transform."""

import hashlib
import json

import numpy as np
import pytest

import arap_gs
import splat_transform
from conftest import data_file
from scene_compare import differences
from test_cli import run_cli

FRUIT = "fruit_drops/fruit_drops_minimal.ply"   # SH degree 3


def digest(path):
    return hashlib.sha256(path.read_bytes()).hexdigest()


def test_convert_ply_to_ply_cuts_sh_and_reports(tmp_path):
    source = data_file(FRUIT)
    before = digest(source)
    out = tmp_path / "low.ply"
    report = json.loads(run_cli("convert", source, out, "--sh-degree", "1", "-q").stdout)
    assert report["input"]["format"] == "ply" and report["output"]["format"] == "ply"
    assert report["count"] == 4721 and digest(source) == before
    original, converted = arap_gs.load_ply(source), arap_gs.load_ply(out)
    assert converted.sh_degree == 1
    np.testing.assert_array_equal(converted.means, original.means)
    np.testing.assert_array_equal(converted.f_rest.reshape(-1, 3, 3), original.f_rest.reshape(-1, 3, 15)[:, :, :3])


@pytest.mark.parametrize("ending, fmt", [(".compressed.ply", "compressed-ply"), (".spz", "spz"), (".sog", "sog"),
                                         (".splat", "splat")])
def test_convert_writes_the_format_the_name_asks_for(tmp_path, ending, fmt):
    out = tmp_path / ("scene" + ending)
    report = json.loads(run_cli("convert", data_file(FRUIT), out, "-q").stdout)
    assert report["output"]["format"] == fmt and arap_gs.splat_format(out) == fmt
    back = arap_gs.load_splats(out)
    assert len(back) == 4721 and back.sh_degree == (0 if fmt == "splat" else 3)
    # What splat-transform reads from the converted file is what the engine reads from it.
    theirs = tmp_path / "theirs.ply"
    splat_transform.convert(out, theirs)
    d = differences(arap_gs.load_ply(theirs), back)
    # Two decoders of the same bytes: float rounding only (the rotation angle of two unit quaternions
    # that agree to 1e-7 reads up to about 1e-3 rad through arccos).
    assert d["position"] < 1e-5 and d["opacity"] < 1e-5 and d["f_dc"] < 1e-5 and d["log_scale"] < 1e-5, d
    assert d["rotation"] < 2e-3 and d["f_rest"] < 1e-5, d


def test_convert_format_option_overrides_the_name(tmp_path):
    out = tmp_path / "named.ply"
    run_cli("convert", data_file(FRUIT), out, "--format", "spz", "-q")
    assert arap_gs.splat_format(out) == "spz"


@pytest.mark.parametrize("args, message", [
    (["OUT/x.obj"], "cannot tell the format from the name"),
    (["OUT/missing/x.spz"], "does not exist"),
    (["OUT/x.ply", "--sh-degree", "4"], "sh_degree: expected an integer in 0..3"),
])
def test_convert_refuses_bad_output_clearly(tmp_path, args, message):
    args = [a.replace("OUT", str(tmp_path)) for a in args]
    proc = run_cli("convert", data_file(FRUIT), *args, check=False)
    assert proc.returncode == 2 and message in proc.stderr, proc.stderr
    assert list(tmp_path.iterdir()) == []


def test_convert_names_an_unreadable_input(tmp_path):
    bad = tmp_path / "bad.spz"
    bad.write_bytes(b"not a splat file at all")
    proc = run_cli("convert", bad, tmp_path / "out.ply", check=False)
    assert proc.returncode == 2 and "bad.spz" in proc.stderr and "out.ply" not in {p.name for p in tmp_path.iterdir()}
