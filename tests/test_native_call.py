"""A parallel loop calling its body by address (scanray._native_call), as the render's tile
loop does: the body runs for every index with the arguments given, and an address is only
ever reused for arguments of the same types."""

import numpy as np
import pytest
from numba import config, prange

from scanray._jit import jit, one_at_a_time
from scanray._native_call import address, call_at

pytestmark = pytest.mark.skipif(config.DISABLE_JIT, reason="compiled code only")


@jit
def _body(out, scale, offsets, i):
    out[i] = scale[0] * i + offsets[i % offsets.shape[0]]


@jit(parallel=True)
def _loop(fn, out, scale, offsets):
    for i in prange(out.shape[0]):
        call_at(fn, (out, scale, offsets), i)


def test_every_index_runs_the_body_with_its_arguments():
    out = np.zeros(1000)
    scale = np.array([2.5])
    offsets = np.arange(7, dtype=np.float64)
    args = (out, scale, offsets)
    with one_at_a_time():
        _loop(address(_body, args), *args)
    i = np.arange(1000)
    np.testing.assert_array_equal(out, 2.5 * i + offsets[i % 7])


def test_an_address_is_reused_only_for_the_same_types():
    f8 = (np.zeros(4), np.ones(1), np.zeros(3))
    first = address(_body, f8)
    assert address(_body, (np.zeros(9), np.ones(1), np.ones(5))) == first
    # another dtype, a read-only array: other types, so other code
    f4 = (np.zeros(4, np.float32), np.ones(1), np.zeros(3))
    readonly = np.zeros(3)
    readonly.flags.writeable = False
    ro = (np.zeros(4), np.ones(1), readonly)
    assert len({first, address(_body, f4), address(_body, ro)}) == 3
    out = np.zeros(4, np.float32)
    _loop(address(_body, (out, np.ones(1), readonly)), out, np.ones(1), readonly)
    np.testing.assert_array_equal(out, np.arange(4))
