"""Ray packets through the BVH (accel/bvh_packet.py) give every ray the answer of its own
walk (bvh.closest / bvh.any_hit) and brute force's: the same closest hit (pid and t bit
for bit) and the same blocked-or-not, for packets of any rays (random directions: mixed
signs, so one packet walks as several), any lanes left out, and coherent packets (a
camera's block of rays, which share the walk)."""

from __future__ import annotations

import numpy as np
import pytest
from accel_cast import cast, cast_packets
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st
from test_accel_equivalence import random_rays, random_scene

from scanray import stats
from scanray.accel import traverse
from scanray.accel.packet_simd import LANES
from scanray.scene.pack import pack


def _lanes(rng, n):
    """Lanes for n rays: packets of 1..LANES rays in increasing, random lanes."""
    out = []
    while len(out) < n:
        k = int(rng.integers(1, LANES + 1))
        out.extend(np.sort(rng.choice(LANES, size=k, replace=False)))
    return np.array(out[:n], np.int64)


def _check(packed, A, O, D, lanes, tmin, tmax, cull, opaque_only):
    S = packed.arrays
    n = len(O)
    cnt = stats.new(1)[0]
    t, pid, blk, done = cast_packets(A, S, O, D, lanes, tmin, tmax, cull, opaque_only, cnt)
    assert done
    ref_t, ref_pid, _ = cast(A, S, O, D, np.full(n, tmin), np.full(n, np.inf), cull,
                             opaque_only, stats.new(1)[0])
    bad = np.flatnonzero((pid != ref_pid) | ~((t == ref_t) | (np.isinf(t) & np.isinf(ref_t))))
    assert len(bad) == 0, (f"{len(bad)} of {n} rays differ, first o={O[bad[0]]} "
                           f"d={D[bad[0]]}: got ({t[bad[0]]}, {pid[bad[0]]}), single rays "
                           f"({ref_t[bad[0]]}, {ref_pid[bad[0]]})")
    _, _, ref_blk = cast(A, S, O, D, np.full(n, tmin), tmax, cull, opaque_only,
                         stats.new(1)[0])
    np.testing.assert_array_equal(blk, ref_blk >= 0)
    # and brute force's, as every accelerator's (tests/accel/test_accel_equivalence.py)
    b_t, b_pid, _ = cast(traverse.build(packed, "none"), S, O, D, np.full(n, tmin),
                         np.full(n, np.inf), cull, opaque_only, stats.new(1)[0])
    np.testing.assert_array_equal(pid, b_pid)
    np.testing.assert_array_equal(np.where(np.isinf(t), np.inf, t),
                                  np.where(np.isinf(b_t), np.inf, b_t))
    return cnt, t, pid


@settings(max_examples=40, derandomize=True, deadline=None, database=None,
          suppress_health_check=[HealthCheck.too_slow])
@given(seed=st.integers(0, 2**32 - 1), cull=st.booleans(), opaque_only=st.booleans(),
       leaf=st.sampled_from([1, 4, 16]), with_tmin=st.booleans())
def test_packets_give_brute_force_answers(seed, cull, opaque_only, leaf, with_tmin):
    scene, points, scale, offset, rng = random_scene(seed)
    packed = pack(scene)
    O, D, _, tmax = random_rays(rng, packed, points, scale, offset)
    tmin = float(rng.uniform(0, 1) * scale) if with_tmin else 0.0
    tmax = np.maximum(tmax, tmin)
    A = traverse.build(packed, "bvh", leaf_size=leaf)
    _check(packed, A, O, D, _lanes(rng, len(O)), tmin, tmax, cull, opaque_only)


@pytest.mark.parametrize("seed", range(6))
def test_coherent_packets_share_the_walk(seed):
    """Camera-like packets: one origin, directions in a narrow cone toward the scene; the
    answers stay exact while the packet visits far fewer nodes than its rays would."""
    scene, points, scale, offset, rng = random_scene(seed)
    packed = pack(scene)
    lo, hi = packed.bounds
    centre = (lo + hi) / 2
    eye = centre + (hi - lo) * np.array([0.3, 1.7, -1.9]) + scale
    n = 8 * LANES
    targets = points[rng.integers(len(points), size=n // LANES)]
    aim = np.repeat(targets - eye, LANES, axis=0)
    aim /= np.linalg.norm(aim, axis=1)[:, None]
    D = aim + rng.normal(scale=0.01, size=(n, 3))
    D /= np.linalg.norm(D, axis=1)[:, None]
    O = np.tile(eye, (n, 1))
    lanes = np.tile(np.arange(LANES), n // LANES)
    tmax = np.full(n, np.inf)
    A = traverse.build(packed, "bvh")
    cnt, t, pid = _check(packed, A, O, D, lanes, 0.0, tmax, False, False)
    assert (pid >= 0).any()  # the packets hit things
    single = stats.new(1)[0]
    cast(A, packed.arrays, O, D, np.zeros(n), tmax, False, False, single)
    assert cnt[stats.NODES] < single[stats.NODES]


@pytest.mark.parametrize("kind", ["grid"])
def test_other_accelerators_walk_no_packets(kind):
    """They say so, and the tile loop traces their rays one by one (that every kernel of
    theirs calls the stub is test_specialised.py's)."""
    scene, points, scale, offset, rng = random_scene(1)
    packed = pack(scene)
    O, D, _, tmax = random_rays(rng, packed, points, scale, offset, n=10)
    lanes = np.arange(10)
    *_, done = cast_packets(traverse.build(packed, kind), packed.arrays, O, D, lanes, 0.0,
                            tmax, False, False, stats.new(1)[0])
    assert not done
