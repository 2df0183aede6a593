"""The octree: leaf contents, the split rule, exact child tiling, options, front-to-back walk."""

from __future__ import annotations

import numpy as np
import pytest
from accel_cast import cast

from scanray import stats
from scanray.accel import OCTREE, octree
from scanray.accel.cells import padded_boxes
from scanray.errors import SceneError
from scanray.scene import model as m
from scanray.scene.pack import pack


def _scene(objs):
    return pack(m.Scene(materials={"default": m.Material()}, objects=objs))


def _random_scene(seed, n=80):
    rng = np.random.default_rng(seed)
    objs = []
    for _ in range(n):
        c = rng.uniform(-1, 1, 3)
        if rng.random() < 0.5:
            objs.append(m.Sphere("sphere", center=tuple(c), radius=float(rng.uniform(0.01, 0.2))))
        else:
            objs.append(m.Box("box", min=tuple(c), max=tuple(c + rng.uniform(0, 0.3, 3))))
    return _scene(objs)


def _leaves(A):
    """(node, depth) of every leaf, by walking the tree from the root."""
    ia = A[2]
    out, todo = [], [(0, 0)]
    while todo:
        node, depth = todo.pop()
        if ia[node, 0] < 0:
            out.append((node, depth))
        else:
            todo += [(ia[node, 0] + c, depth + 1) for c in range(8)]
    return out


@pytest.mark.parametrize("opts", [{}, {"max_prims": 1}, {"max_prims": 3, "octree_depth": 2}])
def test_leaves_hold_every_overlapping_primitive(opts):
    packed = _random_scene(5)
    A = octree.build(packed, **opts)
    boxes, pids, _, _, _ = padded_boxes(packed)
    fa, ia, prims = A[1], A[2], A[3]
    for node, _ in _leaves(A):
        got = prims[ia[node, 1]:ia[node, 1] + ia[node, 2]]
        assert list(got) == sorted(got)
        ov = np.all((boxes[:, :3] <= fa[node, 3:]) & (boxes[:, 3:] >= fa[node, :3]), axis=1)
        assert set(got) == set(pids[ov])


@pytest.mark.parametrize("mp, depth", [(1, 40), (2, 16), (8, 16), (4, 3)])
def test_leaves_respect_max_prims_unless_the_split_rule_or_depth_stops(mp, depth):
    packed = _random_scene(7, 120)
    A = octree.build(packed, max_prims=mp, octree_depth=depth)
    boxes, _, _, _, _ = padded_boxes(packed)
    fa, ia, prims = A[1], A[2], A[3]
    over = 0
    for node, d in _leaves(A):
        n = ia[node, 2]
        if n <= mp or d == depth:
            continue
        over += 1
        # a full leaf below the limit: splitting it would not have paid (surface-area rule)
        mine = np.searchsorted(packed.arrays[13], prims[ia[node, 1]:ia[node, 1] + n])
        lo, hi = fa[node, :3], fa[node, 3:]
        mid = (lo + hi) * 0.5
        copies = octree._children_overlap(boxes[mine], np.broadcast_to(mid, (n, 3))).sum()
        assert copies >= 4.0 * (n - octree.TRAVERSAL_COST)
    assert max(d for _, d in _leaves(A)) <= depth
    if mp == 8:
        assert over < len(_leaves(A)) / 10


def test_children_tile_their_parent_exactly():
    A = octree.build(_random_scene(2), max_prims=2)
    fa, ia = A[1], A[2]
    for node in np.flatnonzero(ia[:, 0] >= 0):
        c0 = ia[node, 0]
        mid = fa[c0, 3:]
        assert np.all(mid == (fa[node, :3] + fa[node, 3:]) * 0.5)
        for c in range(8):
            b = fa[c0 + c]
            for a in range(3):
                if (c >> a) & 1:
                    assert b[a] == mid[a] and b[3 + a] == fa[node, 3 + a]
                else:
                    assert b[a] == fa[node, a] and b[3 + a] == mid[a]


def test_coincident_primitives_do_not_blow_up_the_tree():
    objs = [m.Sphere("sphere", center=(0.3, 0.1, 0.2), radius=0.5)] * 6 + \
           [m.Box("box", min=(-1, -1, -1), max=(1, 1, 1))] * 3
    A = octree.build(_scene(objs), max_prims=1, octree_depth=40)
    assert len(A[1]) < 100


def _cast(A, packed, O, D):
    n = len(O)
    cnt = stats.new(1)[0]
    out = cast(A, packed.arrays, np.asarray(O, dtype=float), np.asarray(D, dtype=float),
               np.zeros(n), np.full(n, np.inf), False, False, cnt)
    return out, cnt


def test_walk_is_front_to_back_and_stops_at_the_first_hit():
    # a row along x, kept off the root's mid-planes by a speck far above it
    row = [m.Sphere("sphere", center=(i + 0.5, 0.5, 0.5), radius=0.2) for i in range(16)]
    packed = _scene(row + [m.Sphere("sphere", center=(0.5, 15.0, 15.0), radius=0.01)])
    A = octree.build(packed, max_prims=1)
    (t, pid, _), cnt = _cast(A, packed, [[-1.0, 0.5, 0.5]], [[1.0, 0.0, 0.0]])
    assert pid[0] == 0 and t[0] == pytest.approx(1.3)
    first = cnt[stats.TESTS]
    (t, pid, _), cnt = _cast(A, packed, [[17.0, 0.5, 0.5]], [[-1.0, 0.0, 0.0]])
    assert pid[0] == 15 and t[0] == pytest.approx(17.0 - 15.7)
    assert first <= 3 and cnt[stats.TESTS] <= 3  # one or two tests per query, not 16


def test_hits_on_mid_planes_from_rays_along_them():
    # boxes touching the root's mid-plane x = 0 from either side; rays run inside that plane
    objs = [m.Box("box", min=(-1, -1, -1), max=(0, -0.5, 1)),
            m.Box("box", min=(0, 0.5, -1), max=(1, 1, 1)),
            m.Box("box", min=(-1, -2, -2), max=(-0.9, -1.9, -1.9)),
            m.Box("box", min=(0.9, 1.9, 1.9), max=(1, 2, 2))]
    packed = _scene(objs)
    none = _cast(octree.build(packed, octree_depth=0), packed,
                 [[0.0, -3.0, 0.0], [0.0, 3.0, 0.0]], [[0.0, 1.0, 0.0], [0.0, -1.0, 0.0]])[0]
    for depth in (1, 2, 5):
        A = octree.build(packed, max_prims=1, octree_depth=depth)
        got = _cast(A, packed, [[0.0, -3.0, 0.0], [0.0, 3.0, 0.0]],
                    [[0.0, 1.0, 0.0], [0.0, -1.0, 0.0]])[0]
        assert list(got[1]) == list(none[1]) == [0, 1]
        assert list(got[0]) == list(none[0]) == [2.0, 2.0]


@pytest.mark.parametrize("name, bad", [("max_prims", 0), ("max_prims", 2.5),
                                       ("max_prims", True), ("octree_depth", -1),
                                       ("octree_depth", octree.MAX_DEPTH + 1),
                                       ("octree_depth", "8")])
def test_bad_options_are_scene_errors(name, bad):
    with pytest.raises(SceneError, match=f"{name}: must be an integer"):
        octree.build(_random_scene(0, 5), **{name: bad})


def test_options_of_other_accelerators_are_ignored():
    packed = _random_scene(1, 30)
    A = octree.build(packed, leaf_size=4, bins=12, grid_lambda=2.0, grid_resolution=8)
    B = octree.build(packed)
    assert A[0] == OCTREE
    assert all(np.array_equal(a, b) for a, b in zip(A[1:], B[1:], strict=True))


def test_describe_and_depth_limit():
    d = octree.describe(octree.build(_random_scene(3), max_prims=1, octree_depth=2))
    assert d["kind"] == "octree" and d["depth"] <= 2 and d["octree_depth"] == 2
    assert d["nodes"] <= 1 + 8 + 64 and d["memory_bytes"] > 0
    d = octree.describe(octree.build(_random_scene(3), octree_depth=0))
    assert d["nodes"] == 1 and d["leaves"] == 1 and d["references"] == 80
