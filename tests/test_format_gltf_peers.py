"""glTF splats written by the engine, read by third parties: three.js's own GLTFLoader with its
KHR_gaussian_splatting plugin, run in Node (tests/tools/three_gltf_read.mjs), and the Khronos glTF
validator (tests/tools/gltf_validate.mjs); both pinned in scripts/setup.sh and installed into the
model cache. (splat-transform 2.7.1 writes GLB but has no GLB reader: its GLB read by ours is in
test_format_gltf.py.) What three.js made of each file is compared with the scene: centres,
covariances (its rotation and scale combined), colour and opacity bytes.
"""

import json
import math
import shutil
import subprocess

import numpy as np
import pytest

from arap_gs.refinement import model_cache_dir
from arap_gs.scene import load_splats, save_splats
import gltf_files as gf
import splat_transform
from conftest import ROOT, data_file
from gltf_files import EXT
from test_format_gltf import FLIP, covariances, sigmoid

SOURCES = ["fruit_drops/fruit_drops_minimal.ply", "donut/donut.ply"]  # SH degree 3 and 0


def _package(name, version_variable):
    folder = model_cache_dir() / name / "node_modules" / name
    if not (folder / "package.json").exists():
        pytest.fail(f"{name} missing at {folder}: run 'bash scripts/setup.sh' (installs the version "
                    f"{version_variable} names, with npm, into the model cache)")
    if shutil.which("node") is None:
        pytest.fail("Node.js is not installed (scripts/packages.txt)")
    return folder


def _node(script, package, path):
    proc = subprocess.run(["node", str(ROOT / "tests" / "tools" / script), str(package), str(path)],
                          capture_output=True, text=True, timeout=300)
    if proc.returncode != 0:
        pytest.fail(f"{script} {path} failed ({proc.returncode}):\n{proc.stderr[-4000:]}")
    return json.loads(proc.stdout)


def _three(path):
    return _node("three_gltf_read.mjs", _package("three", "ARAPGS_THREE_VERSION"), path)


def _validate(path):
    return _node("gltf_validate.mjs", _package("gltf-validator", "ARAPGS_GLTF_VALIDATOR_VERSION"), path)


def _covariance_terms(scene):
    F = np.diag(FLIP)
    c = F @ covariances(scene) @ F
    return np.column_stack([c[:, 0, 0], c[:, 0, 1], c[:, 0, 2], c[:, 1, 1], c[:, 1, 2], c[:, 2, 2]])


@pytest.mark.parametrize("source", SOURCES)
@pytest.mark.parametrize("suffix", [".glb", ".gltf"])
def test_three_js_reads_ours(tmp_path, source, suffix):
    scene = load_splats(data_file(source))
    path = tmp_path / ("scene" + suffix)
    save_splats(scene, path)
    out = _three(path)
    assert len(out["splats"]) == 1
    splat = out["splats"][0]
    assert splat["matrixWorld"] == [1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1]
    n = len(scene)
    centres = np.asarray(splat["centers"], np.float32).reshape(n, 3)
    assert np.array_equal(centres, (np.asarray(scene.means, np.float64) * FLIP).astype(np.float32))
    cov = np.asarray(splat["covariances"], np.float64).reshape(n, 6)
    expected = _covariance_terms(scene)
    scale = np.abs(expected).max(axis=1, keepdims=True)
    assert np.all(np.abs(cov - expected) <= 1e-5 * scale + 1e-30)
    colours = np.asarray(splat["colors"], np.float64).reshape(n, 4)
    _, att = gf.read_file(path)
    sh0 = att[f"{EXT}:SH_DEGREE_0_COEF_0"].astype(np.float64)
    # three.js: (SH0 * C0 + 0.5) * 255 into a Uint8ClampedArray (round half to even, clamp).
    assert np.array_equal(colours[:, :3], np.clip(np.rint((sh0 * 0.2820947917738781 + 0.5) * 255), 0, 255))
    assert np.all(np.abs(colours[:, 3] / 255 - sigmoid(scene.opacity)) <= 0.5 / 255 + 1e-6)


def _errors(report):
    """(KHR_gaussian_splatting attribute-name errors, every other error or warning) of a report."""
    known, other = 0, []
    for m in report["issues"]["messages"]:
        if m["severity"] > 1:
            continue  # information and hints (the validator says it cannot check the extension)
        if (m["code"] == "MESH_PRIMITIVE_INVALID_ATTRIBUTE" and m["severity"] == 0
                and m["pointer"].split("/")[-1].startswith(EXT + ":")):
            known += 1
        else:
            other.append(m)
    return known, other


@pytest.mark.parametrize("suffix, options", [(".glb", {}), (".gltf", {}), (".glb", {"gltf_rotation": "short"}),
                                             (".glb", {"gltf_compression": "spz"})])
def test_validator_finds_nothing_but_the_extensions_names(tmp_path, suffix, options):
    scene = load_splats(data_file(SOURCES[0]))
    path = tmp_path / ("scene" + suffix)
    save_splats(scene, path, **options)
    known, other = _errors(_validate(path))
    assert other == []
    assert known == 4 + 15  # rotation, scale, opacity, SH0 and the 15 higher coefficients


def test_validator_says_the_same_of_splat_transforms_glb(tmp_path):
    path = tmp_path / "st.glb"
    splat_transform.convert(data_file(SOURCES[0]), path)
    known, other = _errors(_validate(path))
    assert other == [] and known == 19


def test_three_js_places_a_node_where_ours_does(tmp_path):
    """A node's translation, rotation and scale: three.js keeps the centres local and puts the node's
    matrix on the object; its world centres are our means (in glTF's axes)."""
    from test_format_gltf import _gltf_splats

    b = gf.Builder()
    b.node(mesh=b.splat_mesh(**_gltf_splats(40, 1, seed=12)), translation=[1, -2, 3],
           rotation=[0.2, 0.3, 0.1, math.sqrt(1 - 0.14)], scale=[1.5, 1.5, 1.5])
    path = b.glb(tmp_path / "node.glb")
    splat = _three(path)["splats"][0]
    m = np.asarray(splat["matrixWorld"], np.float64).reshape(4, 4).T  # three.js stores column-major
    local = np.asarray(splat["centers"], np.float64).reshape(-1, 3)
    world = local @ m[:3, :3].T + m[:3, 3]
    ours = load_splats(path)
    assert np.allclose(world, np.asarray(ours.means, np.float64) * FLIP, atol=1e-5)
