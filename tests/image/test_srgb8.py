"""8-bit sRGB output (image/srgb8.py, behind ``tonemap.to_8bit``): the table's bytes for
every input, the direct formula's wherever a value is not at a rounding boundary."""

import numpy as np

from scanray.image import srgb8, tonemap


def reference(img):
    """The same steps in NumPy: clip (NaN -> 0, +inf -> 1), scale to the table, look up."""
    idx = np.fmax(np.asarray(img, dtype=np.float32), np.float32(0.0))
    np.fmin(idx, np.float32(1.0), out=idx)
    idx *= np.float32(65535)
    return tonemap.lut8()[idx.astype(np.uint16)]


def test_same_bytes_as_the_numpy_steps_everywhere():
    rng = np.random.default_rng(7)
    # log-uniform magnitudes, values at and around the table steps, and the specials
    x = np.concatenate([
        10.0 ** rng.uniform(-9, 1, 20000), rng.uniform(-1, 2, 20000),
        np.arange(65536) / 65535.0, (np.arange(65536) + 0.5) / 65535.0,
        [0.0, -0.0, 1.0, np.nextafter(1.0, 2.0), np.nan, np.inf, -np.inf, -1e30, 1e30]])
    img = x.astype(np.float32)
    assert np.array_equal(tonemap.to_8bit(img), reference(img))
    # float64 and an image's rows (not the whole buffer) as the viewer passes them
    frame = rng.uniform(-0.1, 1.1, (20, 30, 3))
    assert np.array_equal(srgb8.to_8bit(frame), reference(frame))
    band = frame.astype(np.float32)[5:9]
    got = srgb8.to_8bit(band)
    assert got.shape == (4, 30, 3) and np.array_equal(got, reference(band))
    cols = frame.astype(np.float32)[:, ::2]  # not contiguous
    assert np.array_equal(srgb8.to_8bit(cols), reference(cols))


def test_the_direct_formula_away_from_rounding_boundaries():
    x = np.linspace(0.0, 1.0, 100_001)
    exact = tonemap.linear_to_srgb(x) * 255.0 + 0.5
    away = np.abs(exact - np.round(exact)) > 0.05  # not within a table step of a boundary
    got = tonemap.to_8bit(x.astype(np.float32))
    assert away.mean() > 0.8
    assert np.array_equal(got[away], np.floor(exact[away]).astype(np.uint8))
    assert tonemap.to_8bit(np.array([np.nan, -np.inf, np.inf], np.float32)).tolist() == [0, 0, 255]
