"""Image I/O through OpenImageIO, checked against a PNG codec written here."""

import os

import numpy as np
import pytest

import arap_gs
from png_files import decode_png, encode_png


@pytest.fixture
def rng():
    return np.random.default_rng(0)


def test_png_8bit_round_trip_matches_an_independent_decoder(tmp, rng):
    levels = rng.integers(0, 256, (13, 17, 3))
    path = tmp / "a.png"
    arap_gs.write_image(levels / 255.0, path)
    decoded, bits = decode_png(path.read_bytes())
    assert bits == 8 and np.array_equal(decoded, levels)
    back, info = arap_gs.read_image(path, return_info=True)
    assert back.dtype == np.float32 and back.shape == (13, 17, 3)
    assert np.array_equal(np.round(back * 255), levels)
    assert np.abs(back - levels / 255.0).max() < 1e-7
    assert info == {"width": 17, "height": 13, "channels": 3, "bits_per_sample": 8, "is_float": False,
                    "has_alpha": False, "format": "png"}


def test_png_16bit_round_trip(tmp, rng):
    levels = rng.integers(0, 65536, (9, 11, 3))
    path = tmp / "a16.png"
    arap_gs.write_image(levels / 65535.0, path, bits=16)
    decoded, bits = decode_png(path.read_bytes())
    assert bits == 16 and np.array_equal(decoded, levels)
    back = arap_gs.read_image(path)
    assert np.array_equal(np.round(back.astype(np.float64) * 65535), levels)
    assert arap_gs.read_image_info(path)["bits_per_sample"] == 16


def test_rgba_png_keeps_straight_alpha(tmp, rng):
    levels = rng.integers(0, 256, (8, 10, 4))
    levels[0, 0] = (200, 100, 50, 0)  # colour under zero alpha must survive
    path = tmp / "rgba.png"
    arap_gs.write_image(levels / 255.0, path)
    assert np.array_equal(decode_png(path.read_bytes())[0], levels)
    back = arap_gs.read_image(path, alpha=True)
    assert np.array_equal(np.round(back * 255), levels)
    assert np.array_equal(arap_gs.read_image(path), back[:, :, :3])


@pytest.mark.parametrize("channels,bits", [(1, 8), (2, 16), (3, 16), (4, 8)])
def test_png_files_made_elsewhere_read_as_rgb(tmp, rng, channels, bits):
    top = 2**bits - 1
    levels = rng.integers(0, top + 1, (6, 7, channels))
    path = tmp / f"in{channels}.png"
    path.write_bytes(encode_png(levels, bits))
    rgb = levels[:, :, :1].repeat(3, 2) if channels <= 2 else levels[:, :, :3]
    alpha = levels[:, :, -1] if channels in (2, 4) else np.full((6, 7), top)
    back = arap_gs.read_image(path, alpha=True).astype(np.float64)
    assert np.array_equal(np.round(back[:, :, :3] * top), rgb)
    assert np.array_equal(np.round(back[:, :, 3] * top), alpha)
    assert arap_gs.read_image(path).shape == (6, 7, 3)


def test_quantisation_rounds_to_nearest_and_clamps(tmp):
    k = np.arange(0, 250, 10, dtype=np.float64)
    values = np.stack([(k + 0.49) / 255, (k + 0.51) / 255, np.linspace(-0.5, 1.5, len(k))], 1)[None]
    path = tmp / "q.png"
    arap_gs.write_image(values, path)
    decoded = decode_png(path.read_bytes())[0][0]
    assert np.array_equal(decoded[:, 0], k) and np.array_equal(decoded[:, 1], k + 1)
    # Ties round up; the writer sees float32 values.
    clamped = np.clip(values[0, :, 2].astype(np.float32).astype(np.float64), 0, 1)
    assert np.array_equal(decoded[:, 2], np.floor(clamped * 255 + 0.5))


def test_uint8_arrays_and_grey_images_are_written(tmp, rng):
    levels = rng.integers(0, 256, (5, 6, 3)).astype(np.uint8)
    arap_gs.write_image(levels, tmp / "u8.png")
    assert np.array_equal(decode_png((tmp / "u8.png").read_bytes())[0], levels)
    grey = rng.random((5, 6))
    arap_gs.write_image(grey, tmp / "grey.png")
    decoded = decode_png((tmp / "grey.png").read_bytes())[0]
    assert decoded.shape == (5, 6, 1)
    assert np.array_equal(decoded[:, :, 0], np.floor(grey.astype(np.float32).astype(np.float64) * 255 + 0.5))


def test_jpeg_round_trip_is_close(tmp):
    y, x = np.mgrid[0:48, 0:64] / 64.0
    image = np.stack([x, y, 0.5 + 0.4 * np.sin(6 * x) * np.cos(5 * y)], 2).astype(np.float32)
    arap_gs.write_image(image, tmp / "a.jpg", quality=95)
    arap_gs.write_image(image, tmp / "low.jpeg", quality=20)
    assert (tmp / "a.jpg").read_bytes()[:2] == b"\xff\xd8"
    back = arap_gs.read_image(tmp / "a.jpg")
    assert np.abs(back - image).mean() < 0.01 and np.abs(back - image).max() < 0.08
    assert arap_gs.psnr(back, image) > 35
    assert arap_gs.psnr(arap_gs.read_image(tmp / "low.jpeg"), image) < arap_gs.psnr(back, image)
    assert arap_gs.read_image_info(tmp / "a.jpg")["format"] == "jpeg"


def test_exr_keeps_floats_exactly(tmp, rng):
    image = (rng.standard_normal((7, 9, 4)) * 3).astype(np.float32)
    image[0, 0, :3] = (1e-30, -0.0, 65504.0)
    arap_gs.write_image(image, tmp / "a.exr")
    assert (tmp / "a.exr").read_bytes()[:4] == b"\x76\x2f\x31\x01"
    back, info = arap_gs.read_image(tmp / "a.exr", alpha=True, return_info=True)
    assert np.array_equal(back, image)
    assert info["is_float"] and info["bits_per_sample"] == 32 and info["format"] == "openexr"
    arap_gs.write_image(image[:, :, :3], tmp / "half.exr", bits=16)
    half = arap_gs.read_image(tmp / "half.exr")
    assert np.array_equal(half, image[:, :, :3].astype(np.float16).astype(np.float32))
    assert arap_gs.read_image_info(tmp / "half.exr")["bits_per_sample"] == 16


def test_real_photo_reads_as_stored(tmp):
    from conftest import data_file

    path = data_file("snowmiku/input_8/20240212_003919.jpg")
    image, info = arap_gs.read_image(path, return_info=True)
    assert image.shape == (378, 504, 3) and info["bits_per_sample"] == 8
    # 8-bit values are v / 255, not linearised.
    assert np.allclose(image * 255, np.round(image * 255), atol=1e-4)
    arap_gs.write_image(image, tmp / "copy.png")
    assert np.array_equal(arap_gs.read_image(tmp / "copy.png"), image)


def test_bad_files_are_reported(tmp):
    with pytest.raises(ValueError, match=r"missing\.png: file not found"):
        arap_gs.read_image(tmp / "missing.png")
    (tmp / "junk.png").write_bytes(b"this is not an image")
    with pytest.raises(ValueError, match=r"junk\.png: cannot read image"):
        arap_gs.read_image(tmp / "junk.png")
    arap_gs.write_image(np.random.default_rng(1).random((40, 40, 3)), tmp / "whole.png")
    data = (tmp / "whole.png").read_bytes()
    (tmp / "cut.png").write_bytes(data[: len(data) // 2])
    with pytest.raises(ValueError, match=r"cut\.png: cannot read image \(corrupt or truncated\?\)"):
        arap_gs.read_image(tmp / "cut.png")
    with pytest.raises(ValueError, match=r"is a folder, not an image"):
        arap_gs.read_image(tmp)


def test_bad_writes_are_reported_and_leave_nothing_behind(tmp):
    image = np.zeros((4, 4, 3), np.float32)
    arap_gs.write_image(image + 0.5, tmp / "keep.png")
    before = (tmp / "keep.png").read_bytes()
    nan = image.copy()
    nan[1, 1, 1] = np.nan
    with pytest.raises(ValueError, match=r"keep\.png: image has non-finite values"):
        arap_gs.write_image(nan, tmp / "keep.png")
    assert (tmp / "keep.png").read_bytes() == before
    with pytest.raises(ValueError, match=r"unsupported image format '\.bmp' \(use \.png, \.jpg, \.jpeg or \.exr\)"):
        arap_gs.write_image(image, tmp / "a.bmp")
    with pytest.raises(ValueError, match=r"PNG takes 8 or 16 bits, got 12"):
        arap_gs.write_image(image, tmp / "a.png", bits=12)
    with pytest.raises(ValueError, match=r"JPEG cannot store alpha"):
        arap_gs.write_image(np.zeros((4, 4, 4)), tmp / "a.jpg")
    with pytest.raises(ValueError, match=r"JPEG quality must be in 1\.\.100, got 0"):
        arap_gs.write_image(image, tmp / "a.jpg", quality=0)
    with pytest.raises(ValueError, match=r"EXR takes 16 \(half\) or 32 \(float\) bits, got 8"):
        arap_gs.write_image(image, tmp / "a.exr", bits=8)
    with pytest.raises(ValueError, match=r"expected 1, 3 or 4 channels, got 5"):
        arap_gs.write_image(np.zeros((4, 4, 5)), tmp / "a.png")
    with pytest.raises(OSError, match=r"no_such_folder/a\.png: cannot create output file"):
        arap_gs.write_image(image, tmp / "no_such_folder" / "a.png")
    assert sorted(os.listdir(tmp)) == ["keep.png"]
