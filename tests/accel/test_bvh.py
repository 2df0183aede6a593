"""The BVH: build invariants, options, and the same (t, pid) as brute force for every ray."""

from __future__ import annotations

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from scanray import stats
from scanray.accel import BVH, brute, bvh
from scanray.accel.bvh_build import MAX_DEPTH, prim_boxes
from scanray.accel.traverse import specialised
from scanray.errors import SceneError
from scanray.raycaster import closest_batch, occluded_batch
from scanray.scene import layout as L
from scanray.scene import model as m
from scanray.scene.pack import pack


def random_scene(rng: np.random.Generator, n: int = 24, planes: bool = True) -> m.Scene:
    """Spheres, boxes, polygons and triangles at log-uniform scales, with the awkward cases
    mixed in: coincident copies, tiny and huge primitives, axis-aligned flat ones."""
    objs: list[m.Object] = []
    scale = 10.0 ** rng.uniform(-3, 3)
    centre = rng.normal(size=3) * scale * rng.choice([0.0, 1.0, 100.0])

    def pt(k=1):
        return centre + rng.normal(size=(k, 3)) * scale

    for _ in range(n):
        kind = rng.integers(0, 6)
        size = scale * 10.0 ** rng.uniform(-4, 0.5)
        mat = "glass" if rng.random() < 0.2 else "default"
        if kind == 0:
            objs.append(m.Sphere("sphere", material=mat, center=tuple(pt()[0]), radius=size))
        elif kind == 1:
            lo = pt()[0]
            ext = size * rng.uniform(0.01, 1.0, 3)
            if rng.random() < 0.3:
                ext[rng.integers(0, 3)] = 0.0  # flat box
            objs.append(m.Box("box", material=mat, min=tuple(lo), max=tuple(lo + ext)))
        elif kind == 2:
            c = pt()[0]
            ang = np.sort(rng.uniform(0, 2 * np.pi, rng.integers(3, 7)))
            ax = rng.integers(0, 3)
            v = np.zeros((len(ang), 3))
            v[:, (ax + 1) % 3] = np.cos(ang) * size
            v[:, (ax + 2) % 3] = np.sin(ang) * size
            if rng.random() < 0.5:  # tilt it out of the axis plane
                v[:, ax] = v[:, (ax + 1) % 3] * rng.normal()
            objs.append(m.Polygon("polygon", material=mat, vertices=v + c))
        else:
            k = int(rng.integers(1, 6))
            v = pt(3 * k).reshape(k, 3, 3)
            v = v[:, :1] + (v - v[:, :1]) * (size / scale)
            if rng.random() < 0.3:
                v[..., rng.integers(0, 3)] = v[0, 0, 0]  # axis-aligned flat
            if rng.random() < 0.3:
                v = np.concatenate([v, v[:1]])  # a coincident duplicate
            objs.append(m.Mesh("mesh", material=mat, vertices=v.reshape(-1, 3),
                               faces=np.arange(3 * len(v)).reshape(-1, 3)))
    if rng.random() < 0.3 and objs:
        objs.append(objs[int(rng.integers(0, len(objs)))])  # a coincident object
    if planes and rng.random() < 0.5:
        objs.append(m.Plane("plane", point=tuple(pt()[0]), normal=tuple(rng.normal(size=3))))
    return m.Scene(materials={"default": m.Material(), "glass": m.Material(kt=0.5)},
                   objects=objs)


def random_rays(rng: np.random.Generator, packed, n: int = 256):
    """Rays from all over, from inside boxes and at vertices, in random, axis-parallel and
    partly zero directions, many aimed straight at vertices (edge and corner hits)."""
    S = packed.arrays
    lo, hi = packed.bounds
    span = np.maximum(hi - lo, 1e-12)
    o = lo + (rng.random((n, 3)) * 1.4 - 0.2) * span
    d = rng.normal(size=(n, 3))
    pts = np.concatenate([S[L.S_VERTS], S[L.S_POLY_VERTS],
                          S[L.S_BOX][:, :3], S[L.S_BOX][:, 3:], S[L.S_SPH][:, :3],
                          (S[L.S_BOX][:, :3] + S[L.S_BOX][:, 3:]) / 2])
    for i in range(n):
        r = rng.random()
        if r < 0.2 and len(pts):
            d[i] = pts[rng.integers(0, len(pts))] - o[i]  # aimed at a vertex
        elif r < 0.35:
            d[i] = 0.0
            d[i, rng.integers(0, 3)] = rng.choice([-1.0, 1.0])  # axis-parallel
        elif r < 0.45:
            d[i, rng.integers(0, 3)] = rng.choice([0.0, -0.0])  # one zero component
        if rng.random() < 0.2 and len(pts):
            o[i] = pts[rng.integers(0, len(pts))]  # starting on a vertex / box centre
    bad = ~(np.abs(d).max(axis=1) > 0)
    d[bad] = (1.0, 0.0, 0.0)
    return np.ascontiguousarray(o), np.ascontiguousarray(d)


def cast(A, S, o, d, tmin=0.0, tmax=np.inf, cull=False):
    n = len(o)
    t, p, u, v = np.empty(n), np.empty(n, np.int64), np.empty(n), np.empty(n)
    c = stats.new(-(-n // 256))
    lo = np.full(n, tmin)
    hi = np.full(n, tmax)
    specialised(closest_batch, A)(A, S, o, d, lo, hi, cull, t, p, u, v, c)
    return t, p, u, v, c


def blocked(A, S, o, d, tmin, tmax, opaque_only):
    n = len(o)
    b = np.empty(n, np.bool_)
    c = stats.new(-(-n // 256))
    specialised(occluded_batch, A)(A, S, o, d, np.full(n, tmin), np.full(n, tmax), opaque_only,
                                   b, c)
    return b


def check_tree(A, packed) -> None:
    """Every pid in exactly one leaf, every box around what it holds, the depth as told."""
    box, kids, sizes, prims = bvh.unpack(A)
    S = packed.arrays
    assert A[0] == BVH
    bounded = S[L.S_BOUNDED]
    assert sorted(prims.tolist()) == sorted(bounded.tolist())  # each pid in one leaf
    boxes = dict(zip(bounded.tolist(), packed.prim_bounds(), strict=True))
    leaf_cover = np.zeros(len(prims), np.int64)
    depth = np.zeros(len(box), np.int64)
    depth[0] = 1
    for i in range(len(box)):
        for c in range(bvh.WIDTH):
            lo, hi = box[i, :3, c], box[i, 3:, c]
            if not (lo <= hi).all():
                assert kids[i, c] == -1 and sizes[i, c] == 0  # an empty slot
                continue
            if sizes[i, c] == 0:
                j = kids[i, c]
                assert i < j < len(box)  # children after their parent
                depth[j] = depth[i] + 1
                cb = box[j][:, (box[j, :3] <= box[j, 3:]).all(axis=0)]  # its used slots
                assert cb.shape[1] >= 2
                assert (cb[:3] >= lo[:, None]).all() and (cb[3:] <= hi[:, None]).all()
            else:
                first, count = kids[i, c], sizes[i, c]
                leaf_cover[first:first + count] += 1
                for pid in prims[first:first + count]:
                    b = boxes[int(pid)]
                    assert (lo <= b[:3]).all() and (hi >= b[3:]).all()
    assert (leaf_cover == 1).all()
    assert depth.max() == A[5][0] <= MAX_DEPTH
    # a sphere's record points at its centre and radius, kept in leaf order in A[3]
    rec = A[2].view(np.int32)
    kind, ref = S[L.S_PRIM_KIND][rec[:, 0]], S[L.S_PRIM_REF][rec[:, 0]]
    sph = kind == L.SPHERE
    assert (rec[sph, 1] == bvh.SPHERE_RECORD).all()
    assert (rec[sph, 2] == np.arange(np.count_nonzero(sph))).all()
    np.testing.assert_array_equal(A[3].view(np.float64).reshape(-1, 4), S[L.S_SPH][ref[sph]])
    assert (rec[~sph & (kind != L.TRIANGLE), 1:] == -1).all()


@settings(max_examples=60, deadline=None, derandomize=True)
@given(seed=st.integers(0, 2**32 - 1), leaf_size=st.sampled_from([1, 2, 4, 8]),
       bins=st.sampled_from([2, 12, 16, 32]))
def test_same_hits_as_brute_force(seed, leaf_size, bins):
    rng = np.random.default_rng(seed)
    packed = pack(random_scene(rng, n=int(rng.integers(1, 40))))
    S = packed.arrays
    A = bvh.build(packed, leaf_size=leaf_size, bins=bins)
    check_tree(A, packed)
    o, d = random_rays(rng, packed)
    tmin = float(rng.choice([0.0, 1e-9, -1.0]))
    tmax = float(rng.choice([np.inf, rng.uniform(0.1, 3.0) * np.abs(d).sum(1).mean()]))
    cull = bool(rng.random() < 0.3)
    ref = cast(brute.build(packed), S, o, d, tmin, tmax, cull)
    got = cast(A, S, o, d, tmin, tmax, cull)
    np.testing.assert_array_equal(got[1], ref[1])  # same pid
    np.testing.assert_array_equal(got[0], ref[0])  # same t, bit for bit
    np.testing.assert_array_equal(got[2], ref[2])
    np.testing.assert_array_equal(got[3], ref[3])
    for opaque_only in (False, True):
        np.testing.assert_array_equal(blocked(A, S, o, d, tmin, tmax, opaque_only),
                                      blocked(brute.build(packed), S, o, d, tmin, tmax,
                                              opaque_only))


def test_prunes_work():
    """Fewer primitive tests than brute force (also catches a stale kernel cache that still
    holds the brute-force placeholder)."""
    rng = np.random.default_rng(3)
    packed = pack(random_scene(rng, n=300, planes=False))
    o, d = random_rays(rng, packed, 512)
    _, _, _, _, c_ref = cast(brute.build(packed), packed.arrays, o, d)
    _, _, _, _, c = cast(bvh.build(packed), packed.arrays, o, d)
    assert c[:, stats.TESTS].sum() * 4 < c_ref[:, stats.TESTS].sum()
    assert c[:, stats.NODES].sum() > 0


def test_coincident_primitives_are_split_and_tie_by_pid():
    tri = np.array([[0.0, 0, 0], [1, 0, 0], [0, 1, 0]])
    n = 100
    mesh = m.Mesh("mesh", vertices=np.tile(tri, (n, 1)), faces=np.arange(3 * n).reshape(-1, 3))
    packed = pack(m.Scene(materials={"default": m.Material()}, objects=[mesh]))
    A = bvh.build(packed, leaf_size=2)
    check_tree(A, packed)
    assert bvh.describe(A)["max_leaf_size"] <= 2
    o = np.array([[0.25, 0.25, 1.0], [0.0, 0.0, 1.0], [2.0, 2.0, 1.0]])
    d = np.array([[0.0, 0.0, -1.0]] * 3)
    t, p, _, _, _ = cast(A, packed.arrays, o, d)
    assert p.tolist() == [0, 0, -1]
    assert t[0] == 1.0 and t[1] == 1.0 and t[2] == np.inf


def test_only_unbounded():
    sc = m.Scene(materials={"default": m.Material()},
                 objects=[m.Plane("plane", point=(0.0, 0, 0), normal=(0.0, 1, 0))])
    packed = pack(sc)
    A = bvh.build(packed)
    assert len(A[1]) == 0 and bvh.describe(A)["nodes"] == 0
    t, p, _, _, _ = cast(A, packed.arrays, np.array([[0.0, 2, 0]]), np.array([[0.0, -1, 0]]))
    assert p[0] == 0 and t[0] == 2.0
    assert blocked(A, packed.arrays, np.array([[0.0, 2, 0]]), np.array([[0.0, -1, 0]]),
                   0.0, 3.0, False)[0]


def test_prim_boxes_match_pack():
    packed = pack(random_scene(np.random.default_rng(5), n=60))
    np.testing.assert_array_equal(prim_boxes(packed.arrays), packed.prim_bounds())


def test_describe():
    packed = pack(random_scene(np.random.default_rng(7), n=50, planes=False))
    A = bvh.build(packed, leaf_size=3, bins=12)
    info = bvh.describe(A)
    assert info["binary_nodes"] == 2 * info["leaves"] - 1
    assert info["nodes"] == len(A[1]) <= info["binary_nodes"] // 2
    assert info["primitives"] == len(packed.arrays[L.S_BOUNDED])
    assert 1 <= info["depth"] <= MAX_DEPTH
    assert info["memory_bytes"] >= A[1].nbytes + A[2].nbytes
    assert info["build_seconds"] >= 0.0 and info["bins"] == 12 and info["leaf_size"] == 3


@pytest.mark.parametrize("opts", [{"leaf_size": 0}, {"leaf_size": 2.5}, {"bins": 1},
                                  {"bins": True}, {"traversal_cost": -1.0},
                                  {"traversal_cost": float("nan")}])
def test_bad_options(opts):
    packed = pack(random_scene(np.random.default_rng(1), n=3))
    with pytest.raises(SceneError, match="accel.bvh"):
        bvh.build(packed, **opts)


def test_other_accelerators_options_ignored_typos_refused():
    # every build gets every accelerator option; names are checked once, by the API
    packed = pack(random_scene(np.random.default_rng(1), n=3))
    bvh.build(packed, grid_lambda=2.0, max_prims=4)
    import scanray

    with pytest.raises(SceneError, match="unknown option"):
        scanray.render(width=8, height=6, leafsize=4)
