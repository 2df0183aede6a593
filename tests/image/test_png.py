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
