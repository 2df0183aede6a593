"""The hand-written PNG encoder against an independent decoder (Pillow's)."""

import io

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st
from PIL import Image

from scanray.image.io import encode_png, png_bytes
from scanray.image.tonemap import to_8bit


def _decode(data: bytes) -> np.ndarray:
    with Image.open(io.BytesIO(data)) as im:
        return np.array(im)


@settings(max_examples=30, deadline=None)
@given(h=st.integers(1, 9), w=st.integers(1, 9), seed=st.integers(0, 2**32 - 1),
       level=st.integers(0, 9))
def test_8bit_round_trip(h, w, seed, level):
    a = np.random.default_rng(seed).integers(0, 256, (h, w, 3)).astype(np.uint8)
    np.testing.assert_array_equal(_decode(encode_png(a, level)), a)


@pytest.mark.parametrize("shape", [(1, 1, 3), (5, 7, 3), (16, 3, 3)])
def test_16bit_header_and_high_bytes(shape):
    a = np.random.default_rng(7).integers(0, 65536, shape).astype(np.uint16)
    data = encode_png(a)
    assert data[24] == 16 and data[25] == 2  # IHDR: bit depth 16, colour type RGB
    # Pillow reads 48-bit RGB as 8-bit RGB, keeping each sample's high byte
    np.testing.assert_array_equal(_decode(data), (a >> 8).astype(np.uint8))


def test_png_bytes_holds_the_tone_mapped_pixels():
    img = np.random.default_rng(3).uniform(-0.2, 1.3, (6, 10, 3)).astype(np.float32)
    img[0, 0] = np.nan
    np.testing.assert_array_equal(_decode(png_bytes(img)), to_8bit(img))


def test_to_8bit_maps_non_finite_and_out_of_range_values_like_nan_to_num_and_clip():
    """to_8bit clips with fmax / fmin: NaN and -inf go to 0, +inf to 1, as nan_to_num(nan=0,
    posinf=1, neginf=0) then clip(0, 1) did, byte for byte."""
    from scanray.image import tonemap

    rng = np.random.default_rng(11)
    img = rng.uniform(-0.3, 1.3, (40, 50, 3)).astype(np.float32)
    special = np.array([np.nan, np.inf, -np.inf, -0.0, 0.0, 1.0, 1e-30, -1e-30,
                        np.nextafter(np.float32(1), np.float32(2))], np.float32)
    img.flat[: special.size] = special
    to_8bit(img)  # the table
    x = np.nan_to_num(img, nan=0.0, posinf=1.0, neginf=0.0)
    ref = tonemap._LUT8[(np.clip(x, 0.0, 1.0) * np.float32(65535)).astype(np.uint16)]
    got = to_8bit(img)
    np.testing.assert_array_equal(got, ref)
    assert got.dtype == np.uint8 and got.shape == img.shape
    assert list(got.flat[:4]) == [0, 255, 0, 0]
