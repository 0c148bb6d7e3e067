"""Image priors of the refinement: each backend works, each misconfiguration is a
clear ValueError naming the prior."""

import json
import shutil
import subprocess
import sys

import numpy as np
import pytest

from arap_gs.refinement import load_prior, model_cache_dir


def _image(h=20, w=28, seed=0):
    rng = np.random.default_rng(seed)
    y, x = np.mgrid[0:h, 0:w] / max(h, w)
    smooth = np.stack([x, y, 0.5 + 0 * x], axis=-1)
    return np.clip(smooth + rng.normal(0, 0.02, smooth.shape), 0, 1).astype(np.float32)


def _box_down(img, s):
    h, w, c = img.shape
    return img.reshape(h // s, s, w // s, s, c).mean(axis=(1, 3))


def _slim_package():
    package = model_cache_dir() / "esrgan-slim"
    if not (package / "models" / "x2" / "model.json").exists():
        pytest.fail(f"@upscalerjs/esrgan-slim missing at {package}: run 'bash scripts/setup.sh'")
    return package


# --- esrgan -----------------------------------------------------------------------------------

def test_esrgan_default_upscales_twice_and_keeps_content():
    _slim_package()
    prior = load_prior()
    assert prior.scale == 2 and prior.description.startswith("esrgan:slim")
    img = _image()
    (out,) = prior.enhance([img])
    assert out.shape == (40, 56, 3) and out.dtype == np.float32
    assert out.min() >= 0 and out.max() <= 1
    # Super-resolution keeps the low-resolution content: box-downsampled output ~ input.
    assert np.abs(_box_down(out, 2) - img).mean() < 0.03


def test_esrgan_missing_model_says_how_to_fetch(tmp_path):
    with pytest.raises(ValueError, match=r"esrgan:medium: model not found.*setup\.sh.*npm pack"):
        load_prior("esrgan:medium", model_cache=tmp_path)


def _copy_model(tmp_path):
    src = _slim_package() / "models" / "x2"
    dst = tmp_path / "x2"
    shutil.copytree(src, dst)
    return dst


def test_esrgan_truncated_weights_are_rejected(tmp_path):
    dst = _copy_model(tmp_path)
    shard = dst / "group1-shard1of1.bin"
    shard.write_bytes(shard.read_bytes()[:-100])
    with pytest.raises(ValueError, match="shorter than the manifest"):
        load_prior(f"esrgan:{dst / 'model.json'}")


def test_esrgan_missing_shard_is_rejected(tmp_path):
    dst = _copy_model(tmp_path)
    (dst / "group1-shard1of1.bin").unlink()
    with pytest.raises(ValueError, match="weight shard.*cannot be opened"):
        load_prior(f"esrgan:{dst / 'model.json'}")


@pytest.mark.parametrize("edit, message", [
    (lambda layers: layers[3].update(class_name="Dense"), "unsupported layer class 'Dense'"),
    (lambda layers: layers[1]["config"].update(strides=[2, 2]), "only strides"),
    (lambda layers: layers[3]["config"].update(activation="tanh"), "unsupported activation 'tanh'"),
    (lambda layers: layers[2].update(inbound_nodes=[[["nowhere", 0, 0, {}]]]), "input 'nowhere' is not defined"),
])
def test_esrgan_unsupported_topology_is_rejected(tmp_path, edit, message):
    dst = _copy_model(tmp_path)
    model = json.loads((dst / "model.json").read_text())
    edit(model["modelTopology"]["model_config"]["config"]["layers"])
    (dst / "model.json").write_text(json.dumps(model))
    with pytest.raises(ValueError, match=message):
        load_prior(f"esrgan:{dst / 'model.json'}")


def test_esrgan_malformed_json_is_rejected(tmp_path):
    dst = _copy_model(tmp_path)
    (dst / "model.json").write_text("{not json")
    with pytest.raises(ValueError, match=r"model\.json: not valid JSON \(parse error"):
        load_prior(f"esrgan:{dst / 'model.json'}")


def test_esrgan_path_that_does_not_exist(tmp_path):
    with pytest.raises(ValueError, match="no such model file"):
        load_prior(f"esrgan:{tmp_path / 'model.json'}")


# --- torchscript ------------------------------------------------------------------------------

# forward(x) bodies of the TorchScript modules the tests use.
MODULES = {
    "up2": "return F.interpolate(x, scale_factor=2.0, mode='nearest') * 0.5 + 0.25",
    "gain": "return x * 3.0 - 1.0",
    "crop": "return x[:, :, :-1, :]",
    "gray": "return x.mean(dim=1, keepdim=True)",
    "fails": "raise RuntimeError('weights not found')",
    "fixed": "return F.interpolate(x, size=[32, 32], mode='nearest')",  # right size for the 16x16 probe only
    "nan": "return x * float('nan') if x.shape[2] != 16 else x",
}


@pytest.fixture(scope="module")
def scripted(tmp_path_factory):
    """Saves every module in MODULES with Debian's python3-torch, in one subprocess (so the test
    process itself does not depend on torch's Python package). Returns name -> path."""
    folder = tmp_path_factory.mktemp("torchscript")
    lines = ["import torch, torch.nn.functional as F"]
    for name, body in MODULES.items():
        lines += [f"class M_{name}(torch.nn.Module):", "    def forward(self, x):", f"        {body}",
                  f"torch.jit.script(M_{name}()).save({str(folder / (name + '.pt'))!r})"]
    script = folder / "make_modules.py"
    script.write_text("\n".join(lines) + "\n")
    subprocess.run([sys.executable, str(script)], check=True, capture_output=True, timeout=120)
    return {name: folder / f"{name}.pt" for name in MODULES}


def test_torchscript_prior_runs_the_module(scripted):
    prior = load_prior(f"torchscript:{scripted['up2']}")
    assert prior.scale == 2
    img = _image(9, 13)
    (out,) = prior.enhance([img])
    expected = np.repeat(np.repeat(img, 2, 0), 2, 1) * 0.5 + 0.25
    np.testing.assert_allclose(out, expected, atol=1e-6)


def test_torchscript_prior_of_scale_one_clamps_to_unit_range(scripted):
    prior = load_prior(f"torchscript:{scripted['gain']}")
    assert prior.scale == 1
    img = _image(8, 8)
    (out,) = prior.enhance([img])
    np.testing.assert_allclose(out, np.clip(img * 3 - 1, 0, 1), atol=1e-6)


def test_torchscript_not_a_module(tmp_path):
    bad = tmp_path / "bad.pt"
    bad.write_bytes(b"this is not a TorchScript archive")
    with pytest.raises(ValueError, match="cannot be loaded as a TorchScript module"):
        load_prior(f"torchscript:{bad}")


def test_torchscript_missing_file(tmp_path):
    with pytest.raises(ValueError, match="no such file"):
        load_prior(f"torchscript:{tmp_path / 'nothing.pt'}")


@pytest.mark.parametrize("name, message", [
    ("crop", "scaled by one integer factor"),
    ("gray", r"must return a \(1, 3, H, W\) tensor"),
    ("fails", "weights not found"),
])
def test_torchscript_contract_is_checked_at_load(scripted, name, message):
    with pytest.raises(ValueError, match=message):
        load_prior(f"torchscript:{scripted[name]}")


def test_torchscript_wrong_output_size_at_enhance(scripted):
    prior = load_prior(f"torchscript:{scripted['fixed']}")
    with pytest.raises(ValueError, match=r"returned a 32x32x3 image for a 13x9 input; expected 26x18x3"):
        prior.enhance([_image(9, 13)])


def test_torchscript_nan_output_is_rejected(scripted):
    prior = load_prior(f"torchscript:{scripted['nan']}")
    with pytest.raises(ValueError, match="NaN"):
        prior.enhance([_image(9, 13)])


# --- none and spec errors -----------------------------------------------------------------------

def test_none_prior_is_identity():
    prior = load_prior("none")
    assert prior.scale == 1 and prior.description == "none"
    img = _image()
    (out,) = prior.enhance([img])
    np.testing.assert_array_equal(out, img)


@pytest.mark.parametrize("spec, message", [
    ("stablesr", "unknown kind"),
    ("none:x", "unknown kind"),
    ("torchscript:", "path is missing"),
    ("", "expected a spec string"),
])
def test_bad_prior_specs(spec, message):
    with pytest.raises(ValueError, match=message):
        load_prior(spec)


def test_bad_command_scale():
    with pytest.raises(ValueError, match="prior_scale"):
        load_prior("none", command_scale=0)
