"""The BVH built on every thread (``bvh_build.build_kernel_parallel``) is the tree one
thread builds: the same 4-wide nodes, leaf order and records, whatever the size of the
subtrees the threads share."""

from __future__ import annotations

import numba
import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from scanray._jit import one_at_a_time
from scanray.accel import bvh
from scanray.accel.bvh_build import build_kernel, build_kernel_parallel, collapse4


def _boxes(rng: np.random.Generator, n: int, kind: str) -> np.ndarray:
    if kind == "random":
        c = rng.random((n, 3)) * 10
        r = rng.random((n, 1)) * 0.3
    elif kind == "flat":  # every centroid on one plane: two axes to bin, one not
        c = np.column_stack([rng.random((n, 2)) * 10, np.zeros(n)])
        r = np.full((n, 1), 0.01)
    else:  # few distinct boxes, each many times: ranges that cannot be binned
        c = np.repeat(rng.random((max(1, n // 40), 3)), 40, axis=0)[:n]
        r = np.full((len(c), 1), 0.1)
    return np.hstack([c - r, c + r])


def _both(boxes: np.ndarray, task: int) -> tuple[tuple, tuple]:
    b1, b2 = boxes.copy(), boxes.copy()
    fa, ia, o1, d1 = build_kernel(b1, 16, 4, 1.0)
    with one_at_a_time():
        ga, ja, o2, d2 = build_kernel_parallel(b2, 16, 4, 1.0, task)
    return ((len(fa), fa[0], o1, d1, b1, *collapse4(fa, ia)),
            (len(ga), ga[0], o2, d2, b2, *collapse4(ga, ja)))


@settings(max_examples=25, deadline=None)
@given(seed=st.integers(0, 2**32 - 1), n=st.integers(1, 3000),
       kind=st.sampled_from(["random", "flat", "repeated"]), task=st.integers(1, 700))
def test_parallel_build_is_the_serial_tree(seed, n, kind, task):
    one, every = _both(_boxes(np.random.default_rng(seed), n, kind), task)
    assert one[0] == every[0] and one[3] == every[3]  # binary nodes, depth
    for a, b in zip(one, every, strict=True):
        np.testing.assert_array_equal(a, b)


def test_build_uses_every_thread_from_parallel_min(monkeypatch):
    """bvh.build takes the parallel build from PARALLEL_MIN primitives: the accelerator's
    arrays are those of the one-thread build, bit for bit (the build's seconds aside)."""
    from scanray.scene.pack import single_mesh

    rng = np.random.default_rng(7)
    v = rng.random((3000, 3))
    f = rng.integers(0, len(v), (2000, 3))
    f = f[(f[:, 0] != f[:, 1]) & (f[:, 1] != f[:, 2]) & (f[:, 0] != f[:, 2])]
    packed = single_mesh(v, f)
    one = bvh.build(packed)
    monkeypatch.setattr(bvh, "PARALLEL_MIN", 64)
    calls = []
    real = bvh.build_kernel_parallel
    monkeypatch.setattr(bvh, "build_kernel_parallel",
                        lambda *a: calls.append(a[-1]) or real(*a))
    every = bvh.build(packed)
    if numba.get_num_threads() < 2:
        pytest.skip("one thread: the parallel build is not used")
    assert calls == [max(len(f) // bvh.PARALLEL_TASKS, 64 // 16)]
    for k, (a, b) in enumerate(zip(one, every, strict=True)):
        if k == 4:  # fp: build seconds first
            a, b = a[1:], b[1:]
        np.testing.assert_array_equal(a, b)
