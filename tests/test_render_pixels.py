"""bridge.render_pixels: the rasterizer's image converted for Blender's render result, against the
float64 definition (bridge.display.srgb_to_linear) computed element by element."""

import numpy as np
import pytest

from arap_gs.bridge import display as disp
from arap_gs.bridge import render_pixels as rp


def reference(rgb, alpha, transparent):
    """The definition: straight colour clipped to [0, 1], sRGB -> linear in float64, premultiplied, rows flipped."""
    rgb, alpha = rgb.astype(np.float64), alpha.astype(np.float64)
    h, w = alpha.shape
    out = np.zeros((h, w, 4))
    if transparent:
        straight = np.clip(rgb / np.maximum(alpha, 1e-8)[..., None], 0.0, 1.0)
        out[..., :3] = disp.srgb_to_linear(straight).astype(np.float64) * alpha[..., None]
        out[..., 3] = alpha
    else:
        out[..., :3] = disp.srgb_to_linear(np.clip(rgb, 0.0, 1.0))
        out[..., 3] = 1.0
    return out[::-1].reshape(-1, 4)


@pytest.mark.parametrize("transparent", [False, True])
def test_matches_the_float64_definition(transparent):
    rng = np.random.default_rng(3)
    rgb = rng.uniform(-0.2, 1.3, size=(37, 53, 3)).astype(np.float32)
    rgb[0, :5] = np.array([0.0, 0.04045, 0.04046, 1.0, 0.5])[:, None]  # the curve's ends and its knee
    alpha = rng.uniform(0.0, 1.0, size=(37, 53)).astype(np.float32)
    alpha[3, :4] = 0.0
    got = rp.to_render_pixels(rgb, alpha, transparent)
    assert got.dtype == np.float32 and got.shape == (37 * 53, 4) and got.flags.c_contiguous
    np.testing.assert_allclose(got, reference(rgb, alpha, transparent), rtol=2e-6, atol=2e-7)


def test_bottom_row_comes_first_and_input_is_kept():
    rgb = np.zeros((2, 3, 3), np.float32)
    rgb[0] = 1.0  # the top row white
    alpha = np.ones((2, 3), np.float32)
    before = rgb.copy()
    got = rp.to_render_pixels(rgb, alpha, False).reshape(2, 3, 4)
    assert np.all(got[1, :, :3] == 1.0)
    assert np.all(got[0, :, :3] == 0.0)
    assert np.array_equal(rgb, before)
