"""The BVH's compact storage: float32 boxes that always contain the float64 ones, and the
arrays read back through the views the traversal uses."""

from __future__ import annotations

import numpy as np
from hypothesis import given, settings
from hypothesis import strategies as st

from scanray.accel.bvh import outward_f32

finite = st.floats(-1e30, 1e30, allow_nan=False, allow_infinity=False)


@settings(max_examples=200, deadline=None, derandomize=True)
@given(lo=st.lists(finite, min_size=3, max_size=3), ext=st.lists(st.floats(0, 1e30),
       min_size=3, max_size=3), scale=st.integers(-40, 30))
def test_outward_f32_contains_and_is_tight(lo, ext, scale):
    lo = np.array(lo) * 10.0 ** scale
    box = np.concatenate([lo, lo + np.array(ext) * 10.0 ** scale]).reshape(1, 6)
    f = outward_f32(box)
    assert f.dtype == np.float32
    assert (f[0, :3] <= box[0, :3]).all() and (f[0, 3:] >= box[0, 3:]).all()
    # the largest float32 at or below (smallest at or above): one step more is past it
    with np.errstate(over="ignore"):
        up = np.nextafter(f[0, :3], np.float32(np.inf))
        down = np.nextafter(f[0, 3:], np.float32(-np.inf))
    assert (up.astype(np.float64) > box[0, :3]).all()
    assert (down.astype(np.float64) < box[0, 3:]).all()


def test_outward_f32_keeps_empty_slots_and_columns():
    box = np.array([[np.inf, 0.1, -0.1, 5.0, -np.inf, 0.1, 0.3, 7.0]])  # 4 min, 4 max
    f = outward_f32(box)
    assert f[0, 0] == np.inf and f[0, 4] == -np.inf
    assert f[0, 1] <= 0.1 and f[0, 2] <= -0.1 and f[0, 3] <= 5.0
    assert f[0, 5] >= 0.1 and f[0, 6] >= 0.3 and f[0, 7] >= 7.0
    assert f[0, 1] < f[0, 5]  # 0.1 is no float32: rounded down as a min, up as a max
