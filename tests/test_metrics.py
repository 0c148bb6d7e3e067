"""PSNR, SSIM (value and gradient) and DAI against references written here."""

import numpy as np
import pytest
from scipy import ndimage

import arap_gs
from conftest import data_file

C1, C2 = 0.01**2, 0.03**2


def gaussian_window():
    g = np.exp(-((np.arange(11) - 5.0) ** 2) / (2 * 1.5**2))
    g /= g.sum()
    return np.outer(g, g)


def reference_ssim(a, b, mode="constant"):
    """float64 SSIM with the full 11x11 window (scipy.ndimage.correlate), zero padding."""
    a = np.atleast_3d(np.asarray(a, np.float64))
    b = np.atleast_3d(np.asarray(b, np.float64))
    w = gaussian_window()
    maps = []
    for c in range(a.shape[2]):
        x, y = a[:, :, c], b[:, :, c]

        def f(v):
            return ndimage.correlate(v, w, mode=mode, cval=0.0)

        m1, m2 = f(x), f(y)
        s11, s22, s12 = f(x * x) - m1 * m1, f(y * y) - m2 * m2, f(x * y) - m1 * m2
        maps.append(((2 * m1 * m2 + C1) * (2 * s12 + C2)) / ((m1 * m1 + m2 * m2 + C1) * (s11 + s22 + C2)))
    return float(np.mean(maps))


def image_pair(rng, shape, noise=0.1):
    a = rng.random(shape).astype(np.float32)
    b = np.clip(a + noise * rng.standard_normal(shape), 0, 1).astype(np.float32)
    return a, b


@pytest.mark.parametrize("shape", [(32, 48, 3), (11, 11, 3), (7, 5, 3), (40, 30, 1), (17, 23)])
def test_ssim_matches_reference(shape):
    rng = np.random.default_rng(1)
    for noise in (0.02, 0.3):
        a, b = image_pair(rng, shape, noise)
        assert arap_gs.ssim(a, b) == pytest.approx(reference_ssim(a, b), abs=1e-9)


def test_ssim_matches_reference_on_real_photos():
    photos = sorted(data_file("snowmiku/input_8").glob("*.jpg"))[:2]
    a, b = (arap_gs.read_image(p)[:128, :160] for p in photos)
    assert arap_gs.ssim(a, b) == pytest.approx(reference_ssim(a, b), abs=1e-9)


def test_ssim_matches_the_3dgs_torch_code():
    torch = pytest.importorskip("torch")
    import torch.nn.functional as F

    rng = np.random.default_rng(2)
    a, b = image_pair(rng, (37, 45, 3))
    w = torch.from_numpy(gaussian_window())[None, None].expand(3, 1, 11, 11)
    ta = torch.from_numpy(a.astype(np.float64).transpose(2, 0, 1))[None]
    tb = torch.from_numpy(b.astype(np.float64).transpose(2, 0, 1))[None]

    def conv(x):
        return F.conv2d(x, w, padding=5, groups=3)

    m1, m2 = conv(ta), conv(tb)
    s11, s22, s12 = conv(ta * ta) - m1 * m1, conv(tb * tb) - m2 * m2, conv(ta * tb) - m1 * m2
    expected = (((2 * m1 * m2 + C1) * (2 * s12 + C2)) / ((m1 * m1 + m2 * m2 + C1) * (s11 + s22 + C2))).mean()
    assert arap_gs.ssim(a, b) == pytest.approx(float(expected), abs=1e-9)


def test_ssim_borders_are_zero_padded():
    # A flat image: with zero padding the window straddling the border sees a
    # step, so SSIM against a slightly brighter copy differs from 'reflect'.
    a = np.full((24, 24, 3), 0.6, np.float32)
    b = a + np.float32(0.05)
    ours = arap_gs.ssim(a, b)
    assert ours == pytest.approx(reference_ssim(a, b, "constant"), abs=1e-9)
    assert abs(ours - reference_ssim(a, b, "reflect")) > 1e-4


def test_ssim_properties():
    rng = np.random.default_rng(3)
    a, b = image_pair(rng, (20, 30, 3))
    assert arap_gs.ssim(a, a) == pytest.approx(1.0, abs=1e-12)
    assert arap_gs.ssim(a, b) == pytest.approx(arap_gs.ssim(b, a), abs=1e-12)
    assert arap_gs.ssim(a, b) < 1
    assert arap_gs.ssim(a, 1 - a) < 0.1


def test_psnr_matches_numpy_and_handles_identical_images():
    rng = np.random.default_rng(4)
    a, b = image_pair(rng, (16, 24, 3))
    mse = np.mean((a.astype(np.float64) - b) ** 2)
    assert arap_gs.mse(a, b) == pytest.approx(mse, rel=1e-12)
    assert arap_gs.psnr(a, b) == pytest.approx(10 * np.log10(1 / mse), rel=1e-12)
    assert arap_gs.psnr(a, a) == float("inf")
    half = np.full((4, 4, 3), 0.25, np.float32)
    assert arap_gs.psnr(half, half + np.float32(0.25)) == pytest.approx(20 * np.log10(4), rel=1e-9)


def test_uint8_images_are_scaled():
    rng = np.random.default_rng(5)
    a = rng.integers(0, 256, (12, 12, 3), dtype=np.uint8)
    b = rng.integers(0, 256, (12, 12, 3), dtype=np.uint8)
    assert arap_gs.psnr(a, b) == pytest.approx(arap_gs.psnr(a / 255.0, b / 255.0), rel=1e-6)


def test_metric_inputs_are_validated():
    a = np.zeros((8, 8, 3), np.float32)
    with pytest.raises(ValueError, match=r"images differ in size: a is 8x8x3, b is 9x8x3"):
        arap_gs.ssim(a, np.zeros((8, 9, 3), np.float32))
    with pytest.raises(ValueError, match=r"images differ in size"):
        arap_gs.psnr(a, np.zeros((8, 8, 4), np.float32))
    with pytest.raises(ValueError, match=r"expected an image array of shape \(H, W\) or \(H, W, C\)"):
        arap_gs.ssim(np.zeros(5), np.zeros(5))
    with pytest.raises(ValueError, match=r"expected a float, uint8 or uint16 array"):
        arap_gs.psnr(a.astype(np.int32), a.astype(np.int32))


# --- SSIM gradient ---------------------------------------------------------------


def test_ssim_backward_matches_finite_differences():
    rng = np.random.default_rng(6)
    a, b = image_pair(rng, (20, 26, 3), noise=0.15)
    value, grad = arap_gs.ssim_backward(a, b)
    assert value == pytest.approx(arap_gs.ssim(a, b), abs=1e-14)
    assert grad.shape == a.shape and grad.dtype == np.float32
    picks = [(0, 0, 0), (0, 25, 1), (19, 0, 2), (19, 25, 0), (3, 4, 1), (10, 13, 2), (5, 0, 0), (0, 7, 2)]
    picks += [tuple(int(v) for v in rng.integers((20, 26, 3))) for _ in range(24)]
    for y, x, c in picks:
        plus, minus = a.copy(), a.copy()
        plus[y, x, c] += np.float32(1e-3)
        minus[y, x, c] -= np.float32(1e-3)
        step = float(plus[y, x, c]) - float(minus[y, x, c])  # the float32 step actually taken
        numeric = (arap_gs.ssim(plus, b) - arap_gs.ssim(minus, b)) / step
        assert grad[y, x, c] == pytest.approx(numeric, rel=1e-4, abs=1e-9), (y, x, c)


def test_ssim_backward_matches_torch_autograd_everywhere():
    torch = pytest.importorskip("torch")
    import torch.nn.functional as F

    rng = np.random.default_rng(7)
    a, b = image_pair(rng, (23, 31, 3), noise=0.2)
    w = torch.from_numpy(gaussian_window())[None, None].expand(3, 1, 11, 11)
    ta = torch.from_numpy(a.astype(np.float64).transpose(2, 0, 1))[None].requires_grad_(True)
    tb = torch.from_numpy(b.astype(np.float64).transpose(2, 0, 1))[None]

    def conv(x):
        return F.conv2d(x, w, padding=5, groups=3)

    m1, m2 = conv(ta), conv(tb)
    s11, s22, s12 = conv(ta * ta) - m1 * m1, conv(tb * tb) - m2 * m2, conv(ta * tb) - m1 * m2
    (((2 * m1 * m2 + C1) * (2 * s12 + C2)) / ((m1 * m1 + m2 * m2 + C1) * (s11 + s22 + C2))).mean().backward()
    expected = ta.grad[0].numpy().transpose(1, 2, 0)
    _, grad = arap_gs.ssim_backward(a, b)
    np.testing.assert_allclose(grad, expected, rtol=1e-5, atol=1e-9)
