"""The native ESRGAN (libtorch) against the reference implementation: TensorFlow.js
(@tensorflow/tfjs, pure-JavaScript CPU backend) on Node, same model.json, same input.

The JavaScript side (tests/tools/esrgan_reference.js) takes the custom layers and the
value ranges from the model package's own code, so it shares nothing with the native
loader but the files. Tolerance: 1e-3 on the 0..255 scale, raw prediction and final
(clipped, rescaled) output.
"""

import json
import shutil
import subprocess

import numpy as np
import pytest

from conftest import ROOT
from arap_gs.native import refine_core
from arap_gs.refinement import model_cache_dir

TOLERANCE_255 = 1e-3
REFERENCE_JS = ROOT / "tests" / "tools" / "esrgan_reference.js"


def _test_pixels(height, width):
    """A smooth gradient with a disc and noise on top, in 0..255 (odd, non-square sizes)."""
    rng = np.random.default_rng(7)
    y, x = np.mgrid[0:height, 0:width].astype(np.float32)
    base = np.stack([255 * x / (width - 1), 255 * y / (height - 1), 128 + 0 * x], axis=-1)
    disc = ((x - width / 2) ** 2 + (y - height / 2) ** 2) < (min(width, height) / 3) ** 2
    base[disc] = [230, 40, 60]
    return np.clip(base + rng.normal(0, 12, base.shape), 0, 255).astype(np.float32)


def _require(path, what):
    if not path.exists():
        pytest.fail(f"{what} missing at {path}: run 'bash scripts/setup.sh' (fetches it with npm into the model "
                    "cache) or set ARAPGS_MODEL_CACHE")
    return path


def _tfjs_reference(package, pixels, tmp_path):
    node = shutil.which("node")
    if node is None:
        pytest.skip("Node.js is not installed: the TensorFlow.js reference cannot run")
    modules = _require(model_cache_dir() / "tfjs" / "node_modules", "@tensorflow/tfjs")
    _require(modules / "@tensorflow" / "tfjs" / "package.json", "@tensorflow/tfjs")
    h, w, _ = pixels.shape
    src = tmp_path / "in.f32"
    pixels.astype("<f4").tofile(src)
    out = tmp_path / "tfjs"
    run = subprocess.run([node, str(REFERENCE_JS), str(modules), str(package), "2", str(src), str(h), str(w),
                          str(out)], capture_output=True, text=True, timeout=300)
    assert run.returncode == 0, run.stderr
    info = json.loads(run.stdout.strip().splitlines()[-1])
    assert info["backend"] == "cpu"
    raw = np.fromfile(f"{out}.raw.f32", dtype="<f4").reshape(2 * h, 2 * w, 3)
    final = np.fromfile(f"{out}.final.f32", dtype="<f4").reshape(2 * h, 2 * w, 3)
    return raw, final, info


@pytest.mark.parametrize("size", ["slim", "medium", "thick"])
def test_native_esrgan_equals_tfjs(size, tmp_path):
    package = _require(model_cache_dir() / f"esrgan-{size}", f"@upscalerjs/esrgan-{size}")
    model_json = _require(package / "models" / "x2" / "model.json", f"@upscalerjs/esrgan-{size}")
    pixels = _test_pixels(13, 18)
    raw_js, final_js, info = _tfjs_reference(package, pixels, tmp_path)
    raw = refine_core().esrgan_upscale_255(str(model_json), pixels, raw=True)
    final = refine_core().esrgan_upscale_255(str(model_json), pixels, raw=False)
    assert raw.shape == final.shape == (26, 36, 3)
    top = info["outputRange"][1]  # the raw prediction is in the model's own range
    assert np.abs(raw - raw_js).max() * (255.0 / top) <= TOLERANCE_255
    assert np.abs(final - final_js).max() <= TOLERANCE_255
    # The comparison has teeth: the model does more than interpolate its input.
    nearest = np.repeat(np.repeat(pixels, 2, 0), 2, 1)
    assert np.abs(final_js - nearest).max() > 20
