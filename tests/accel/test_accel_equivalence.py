"""Every accelerator returns brute force's answer, exactly, on random scenes and rays.

Closest hit: the same pid and bit-for-bit the same t (tie rule of scanray.accel: smaller t,
then smaller pid). Any hit: blocked or not, the same (which blocker may differ).

Scenes mix spheres, boxes, polygons, triangles, cylinders, cones and discs with the awkward
cases -- coincident copies (ties), tiny and huge primitives, axis-aligned flat boxes,
polygons and triangles, degenerate triangles, open and capped cylinders and cones, apexes,
discs with holes, planes -- at log-uniform scales 1e-3..1e3 and offsets. Rays start
outside, inside boxes and cylinders and on the grid's cell planes; directions are random, aimed at
vertices, edges and centres, axis-parallel or with zero components; tmin/tmax vary.
"""

from __future__ import annotations

import numpy as np
import pytest
from accel_cast import cast
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from scanray import stats
from scanray.accel import KINDS, traverse
from scanray.scene import layout as L
from scanray.scene import model as m
from scanray.scene.pack import pack

#: options each kind gets (drawn per example), to stress fine and coarse structures too
OPTION_CHOICES = {
    "grid": [{}, {"grid_lambda": 0.3}, {"grid_lambda": 40.0}, {"grid_resolution": 1},
             {"grid_resolution": (1, 9, 3)}, {"grid_resolution": 17}],
    "octree": [{}, {"max_prims": 1}, {"max_prims": 2, "octree_depth": 3},
               {"octree_depth": 0}, {"max_prims": 1, "octree_depth": 40}],
}


def _star_polygon(rng, centre, size, axis_aligned):
    """A simple (possibly concave) planar polygon: a star of 3..9 vertices around centre."""
    k = int(rng.integers(3, 10))
    ang = np.sort(rng.uniform(0, 2 * np.pi, k))
    ang += np.arange(k) * 1e-3  # distinct angles: a simple polygon
    r = size * rng.uniform(0.2, 1.0, k)
    if axis_aligned:
        ax = rng.permutation(3)
        e1, e2 = np.eye(3)[ax[0]], np.eye(3)[ax[1]]
    else:
        q, _ = np.linalg.qr(rng.normal(size=(3, 3)))
        e1, e2 = q[:, 0], q[:, 1]
    return centre + (r * np.cos(ang))[:, None] * e1 + (r * np.sin(ang))[:, None] * e2


def random_scene(seed: int):
    """A random scene (model objects) and the interesting points of its geometry."""
    rng = np.random.default_rng(seed)
    scale = 10.0 ** rng.uniform(-3, 3)
    offset = rng.uniform(-1, 1, 3) * scale * rng.choice([0.0, 1.0, 100.0])

    def p(x):
        return tuple(float(v) for v in np.asarray(x) * scale + offset)

    def size():
        return float(10.0 ** rng.uniform(-3, 0.3))

    objs, points = [], []
    mats = ["default", "glass"]
    for _ in range(int(rng.integers(0, 12))):
        c = rng.uniform(-1, 1, 3)
        r = size() if rng.random() > 0.1 else 3.0
        objs.append(m.Sphere("sphere", center=p(c), radius=r * scale,
                             material=str(rng.choice(mats))))
        points.append(objs[-1].center)
    for _ in range(int(rng.integers(0, 10))):
        lo = rng.uniform(-1, 1, 3)
        ext = np.array([size() for _ in range(3)])
        if rng.random() < 0.3:
            ext[rng.integers(3)] = 0.0  # flat box
        if rng.random() < 0.1:
            ext[:] = 3.0  # huge
        objs.append(m.Box("box", min=p(lo), max=p(lo + ext), material=str(rng.choice(mats))))
        points += [p(lo), p(lo + ext), p(lo + ext / 2)]
    for _ in range(int(rng.integers(0, 5))):
        v = _star_polygon(rng, rng.uniform(-1, 1, 3), size(), rng.random() < 0.5)
        objs.append(m.Polygon("polygon", vertices=np.array([p(x) for x in v]),
                              material=str(rng.choice(mats))))
        points += [p(x) for x in v]
    nt = int(rng.integers(0, 25))
    if nt:
        verts = []
        for _ in range(nt):
            a = rng.uniform(-1, 1, 3)
            tri = a + rng.normal(size=(3, 3)) * size()
            u = rng.random()
            if u < 0.25:
                tri[:, rng.integers(3)] = a[0]  # axis-aligned flat
            elif u < 0.3:
                tri[2] = (tri[0] + tri[1]) / 2  # degenerate: never hit
            elif u < 0.4 and verts:
                tri = verts[-1].copy()  # coincident with the previous one
            elif u < 0.45 and verts:
                tri[:2] = verts[-1][1:]  # shares an edge with the previous one
            verts.append(tri)
        v = np.array([p(x) for x in np.concatenate(verts)])
        objs.append(m.Mesh("mesh", vertices=v, faces=np.arange(3 * nt).reshape(-1, 3),
                           closed=bool(rng.random() < 0.5), material=str(rng.choice(mats))))
        points += [tuple(x) for x in v] + [tuple(x) for x in (v[0::3] + v[1::3]) / 2]
    # cylinders, cones and discs: axis-aligned or not, open or capped, apexes, holes, huge
    for _ in range(int(rng.integers(0, 8))):
        b = rng.uniform(-1, 1, 3)
        ax = np.eye(3)[rng.integers(3)] if rng.random() < 0.4 else rng.normal(size=3)
        ax = ax / np.linalg.norm(ax) * (3.0 if rng.random() < 0.1 else size())
        r0, r1 = size(), size()
        u = rng.random()
        mat = str(rng.choice(mats))
        is_open = bool(rng.random() < 0.4)
        if u < 0.35:
            r1 = r0
            objs.append(m.Cylinder("cylinder", base=p(b), cap=p(b + ax), radius=r0 * scale,
                                   open=is_open, material=mat))
        elif u < 0.7:
            if rng.random() < 0.4:
                r0, r1 = (0.0, r1) if rng.random() < 0.5 else (r0, 0.0)  # an apex
            objs.append(m.Cone("cone", base=p(b), base_radius=r0 * scale, cap=p(b + ax),
                               cap_radius=r1 * scale, open=is_open, material=mat))
        else:
            r1 = r0
            hole = r0 * rng.uniform(0.0, 0.9) if rng.random() < 0.5 else 0.0
            objs.append(m.Disc("disc", center=p(b), normal=tuple(ax), radius=r0 * scale,
                               hole_radius=hole * scale, material=mat))
        # aim at the ends, the middle and the rims (grazing rays, cap edges)
        e = np.cross(ax, rng.normal(size=3))
        e /= np.linalg.norm(e)
        points += [p(b), p(b + ax), p(b + ax / 2), p(b + r0 * e), p(b + ax + r1 * e)]
    # coincident copies of whole objects: ties broken by pid
    for _ in range(int(rng.integers(0, 4))):
        if objs:
            objs.append(objs[int(rng.integers(len(objs)))])
    for _ in range(int(rng.integers(0, 3))):
        n = np.eye(3)[rng.integers(3)] if rng.random() < 0.5 else rng.normal(size=3)
        objs.append(m.Plane("plane", point=p(rng.uniform(-2, 2, 3)), normal=tuple(n)))
    if not objs:
        objs.append(m.Sphere("sphere", center=p((0, 0, 0)), radius=scale))
        points.append(objs[-1].center)
    scene = m.Scene(materials={"default": m.Material(), "glass": m.Material(kt=0.6)},
                    objects=objs)
    return scene, np.array(points, dtype=float).reshape(-1, 3), scale, offset, rng


def random_rays(rng, packed, points, scale, offset, n=160):
    """Rays (O, D, tmin, tmax) with the edge cases the accelerators must survive."""
    lo, hi = packed.bounds
    span = np.maximum(hi - lo, scale * 1e-3)
    O = lo + rng.uniform(-1.0, 2.0, (n, 3)) * span
    # origins inside boxes, and exactly on the scene's mid-planes (cell faces of a 2^k grid)
    boxes = list(packed.arrays[L.S_BOX])
    for i in range(0, n, 7):
        if boxes:
            b = boxes[int(rng.integers(len(boxes)))]
            O[i] = b[:3] + rng.uniform(0, 1, 3) * (b[3:] - b[:3])
    O[3::11, rng.integers(3)] = ((lo + hi) / 2)[0]
    # origins on the axes of cylinders and cones: inside them
    axial = [(r[L.CYL_BASE:L.CYL_BASE + 3], r[L.CYL_AXIS:L.CYL_AXIS + 3] * r[L.CYL_HEIGHT])
             for r in packed.arrays[L.S_CYL]]
    axial += [(r[L.CONE_BASE:L.CONE_BASE + 3], r[L.CONE_AXIS:L.CONE_AXIS + 3] *
               r[L.CONE_HEIGHT]) for r in packed.arrays[L.S_CONE]]
    for i in range(5, n, 9):
        if axial:
            b, a = axial[int(rng.integers(len(axial)))]
            O[i] = b + rng.uniform(0, 1) * a
    targets = np.concatenate([points, lo + rng.uniform(0, 1, (8, 3)) * span])
    T = targets[rng.integers(len(targets), size=n)]
    D = T - O
    rnd = rng.random(n)
    D[rnd < 0.25] = rng.normal(size=(int((rnd < 0.25).sum()), 3))
    ax = np.flatnonzero((rnd > 0.25) & (rnd < 0.4))
    D[ax] = np.eye(3)[rng.integers(3, size=len(ax))] * rng.choice([-1.0, 1.0], (len(ax), 1))
    zc = np.flatnonzero((rnd > 0.4) & (rnd < 0.55))
    D[zc, rng.integers(3, size=len(zc))] = 0.0
    # an aimed ray keeps its length sometimes (non-unit directions), else unit
    norm = np.linalg.norm(D, axis=1)
    bad = norm == 0.0
    D[bad] = (1.0, 0.0, 0.0)
    norm[bad] = 1.0
    unit = rng.random(n) < 0.7
    D[unit] /= norm[unit, None]
    tmin = np.where(rng.random(n) < 0.8, 0.0, rng.uniform(0, 1, n) * norm)
    tmax = np.where(rng.random(n) < 0.7, np.inf, tmin + rng.uniform(0, 2, n) * norm)
    return (np.ascontiguousarray(O), np.ascontiguousarray(D), np.ascontiguousarray(tmin),
            np.ascontiguousarray(tmax))


def run_all(A, packed, rays, cull, opaque_only):
    cnt = stats.new(1)[0]
    return cast(A, packed.arrays, *rays, cull, opaque_only, cnt)


@pytest.mark.parametrize("kind", sorted(KINDS))
@settings(max_examples=40, derandomize=True, deadline=None, database=None,
          suppress_health_check=[HealthCheck.too_slow])
@given(seed=st.integers(0, 2**32 - 1), choice=st.integers(0, 100), cull=st.booleans(),
       opaque_only=st.booleans())
def test_same_as_brute_force(kind, seed, choice, cull, opaque_only):
    scene, points, scale, offset, rng = random_scene(seed)
    packed = pack(scene)
    rays = random_rays(rng, packed, points, scale, offset)
    choices = OPTION_CHOICES.get(kind, [{}])
    A = traverse.build(packed, kind, **choices[choice % len(choices)])
    ref = run_all(traverse.build(packed, "none"), packed, rays, cull, opaque_only)
    got = run_all(A, packed, rays, cull, opaque_only)
    t_ref, pid_ref, blk_ref = ref
    t, pid, blk = got
    bad = np.flatnonzero((pid != pid_ref) | ~((t == t_ref) | (np.isinf(t) & np.isinf(t_ref))))
    assert len(bad) == 0, (f"{kind}: {len(bad)} of {len(t)} rays differ, first ray "
                           f"o={rays[0][bad[0]]} d={rays[1][bad[0]]}: got ({t[bad[0]]}, "
                           f"{pid[bad[0]]}), brute force ({t_ref[bad[0]]}, {pid_ref[bad[0]]})")
    np.testing.assert_array_equal(blk >= 0, blk_ref >= 0)
    # the blocker an accelerator names really blocks the ray (and is opaque if asked)
    S = packed.arrays
    for i in np.flatnonzero(blk >= 0)[:20]:
        assert _single(S, blk[i], rays, i) < np.inf
        if opaque_only:
            assert S[L.S_MAT][S[L.S_PRIM_MAT][blk[i]], L.MAT_KT] <= 0.0


def test_scenes_exercise_hits_and_ties():
    """The generator is not vacuous: rays hit things, ties between coincident copies occur,
    and some rays are blocked while others are not."""
    hits = ties = blocked = unblocked = 0
    for seed in range(12):
        scene, points, scale, offset, rng = random_scene(seed)
        packed = pack(scene)
        rays = random_rays(rng, packed, points, scale, offset)
        t, pid, blk = run_all(traverse.build(packed, "none"), packed, rays, False, False)
        hits += int((pid >= 0).sum())
        blocked += int((blk >= 0).sum())
        unblocked += int((blk < 0).sum())
        # a tie: some other primitive hits at exactly the same t
        S = packed.arrays
        for i in np.flatnonzero(pid >= 0)[:40]:
            for q in range(packed.n_prims):
                if q == pid[i]:
                    continue
                tq = _single(S, q, rays, i)
                if tq == t[i]:
                    ties += 1
                    break
    assert hits > 200 and blocked > 200 and unblocked > 200
    assert ties > 5


def test_scenes_exercise_the_axial_primitives():
    """Cylinders, cones and discs are hit -- sides and caps -- as the closest hit."""
    from scanray.accel.prims import intersect_prim

    kinds, caps = {}, 0
    for seed in range(12):
        scene, points, scale, offset, rng = random_scene(seed)
        packed = pack(scene)
        rays = random_rays(rng, packed, points, scale, offset)
        t, pid, _ = run_all(traverse.build(packed, "none"), packed, rays, False, False)
        S = packed.arrays
        for i in np.flatnonzero(pid >= 0):
            k = int(S[L.S_PRIM_KIND][pid[i]])
            kinds[k] = kinds.get(k, 0) + 1
            if k in (L.CYLINDER, L.CONE):
                _, u, _ = intersect_prim.py_func(S, pid[i], tuple(rays[0][i]), tuple(rays[1][i]),
                                                 rays[2][i], rays[3][i], False,
                                                 stats.new(1)[0])
                caps += u != L.PART_SIDE
    assert min(kinds.get(k, 0) for k in (L.CYLINDER, L.CONE, L.DISC)) > 20, kinds
    assert caps > 10


def _single(S, pid, rays, i):
    from scanray.accel.prims import intersect_prim

    O, D, tmin, tmax = rays
    cnt = stats.new(1)[0]
    t, _, _ = intersect_prim.py_func(S, pid, tuple(O[i]), tuple(D[i]), tmin[i], tmax[i],
                                     False, cnt)
    return t


def test_slivers_are_never_hit():
    """A triangle flat to rounding (its third vertex the rounded midpoint of the other two),
    far from the origin: Moller-Trumbore's determinant is noise there, and brute force
    "hit" it at t = 0.5, 1,400 units from it, where every hierarchy (whose boxes hold the
    sliver) saw nothing. It is held by no accelerator; a thin triangle that is not flat
    stays, and is hit."""
    a = np.array([23005.686080330823, 10968.312095027337, -24283.1858429471])
    b = np.array([23005.051834793383, 10969.284474250919, -24282.984747480525])

    def mesh(c):
        faces = np.array([[0, 1, 2]])
        return pack(m.Scene(materials={"default": m.Material()},
                            objects=[m.Mesh("m", vertices=np.array([a, b, c]), faces=faces)]))

    def first_hit(packed, o, d):
        t, pid, blk = cast(traverse.build(packed, "none"), packed.arrays, np.array([o]),
                           np.array([d]), np.zeros(1), np.full(1, np.inf), False, False,
                           stats.new(1)[0])
        return t[0], pid[0], blk[0]

    sliver = mesh((a + b) / 2)
    assert len(sliver.arrays[L.S_BOUNDED]) == 0
    o = (20598.580404780572, 10050.958089857646, -26029.080555545523)
    d = (2406.7885527815306, 917.8401947814818, 1745.9952603317106)
    assert first_hit(sliver, o, d) == (np.inf, -1, -1)
    # a needle 1e-3 wide is a triangle: kept, and hit where aimed
    thin = mesh(a + np.array([0.0, 0.0, 1e-3]))
    assert thin.arrays[L.S_BOUNDED].tolist() == [0]
    c = (2 * a + b + np.array([0.0, 0.0, 1e-3])) / 3
    t, pid, blk = first_hit(thin, c + (0.0, 3.0, 0.0), (0.0, -1.0, 0.0))
    assert pid == 0 and blk == 0 and abs(t - 3.0) < 1e-6
