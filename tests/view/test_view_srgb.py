"""The viewer's one-pass sRGB conversion gives the bytes of ``tonemap.to_8bit``."""

import numpy as np

from scanray.image import tonemap
from scanray.view import srgb


def test_same_bytes_as_to_8bit_everywhere():
    rng = np.random.default_rng(7)
    # log-uniform magnitudes, values at and around the table steps, and the specials
    x = np.concatenate([
        10.0 ** rng.uniform(-9, 1, 20000), rng.uniform(-1, 2, 20000),
        np.arange(65536) / 65535.0, (np.arange(65536) + 0.5) / 65535.0,
        [0.0, -0.0, 1.0, np.nextafter(1.0, 2.0), np.nan, np.inf, -np.inf, -1e30, 1e30]])
    img = x.astype(np.float32)
    assert np.array_equal(srgb.to_8bit(img), tonemap.to_8bit(img))
    # float64 and an image's rows (not the whole buffer) as the viewer passes them
    frame = rng.uniform(-0.1, 1.1, (20, 30, 3))
    assert np.array_equal(srgb.to_8bit(frame), tonemap.to_8bit(frame))
    band = frame.astype(np.float32)[5:9]
    got = srgb.to_8bit(band)
    assert got.shape == (4, 30, 3) and np.array_equal(got, tonemap.to_8bit(band))
    cols = frame.astype(np.float32)[:, ::2]  # not contiguous
    assert np.array_equal(srgb.to_8bit(cols), tonemap.to_8bit(cols))
