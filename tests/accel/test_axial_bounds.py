"""The bounds every accelerator builds for cylinders, cones and discs: the boxes (scene.pack
for the grid and octree, the BVH builder's own kernel) agree, are tight, and hold every
surface point; the bounding spheres hold them too and are minimal where that is known."""

import math

import numpy as np
import pytest

from scanray.accel.bsphere import bounding_spheres
from scanray.accel.bvh_build import prim_boxes
from scanray.scene import layout as L
from scanray.scene import model as m
from scanray.scene.pack import pack


def random_shapes(seed, n=40):
    rng = np.random.default_rng(seed)
    objs = []
    for _ in range(n):
        s = 10.0 ** rng.uniform(-2, 2)
        b = tuple(rng.normal(size=3) * s)
        ax = np.eye(3)[rng.integers(3)] if rng.random() < 0.3 else rng.normal(size=3)
        c = tuple(np.add(b, ax * s))
        r0, r1 = rng.uniform(0.01, 1.0, 2) * s
        u = rng.random()
        if u < 0.33:
            objs.append(m.Cylinder("cylinder", base=b, cap=c, radius=float(r0)))
        elif u < 0.66:
            objs.append(m.Cone("cone", base=b, base_radius=float(r0), cap=c,
                               cap_radius=float(r1) if rng.random() < 0.7 else 0.0))
        else:
            objs.append(m.Disc("disc", center=b, normal=tuple(ax), radius=float(r0),
                               hole_radius=float(r0 * 0.5)))
    return pack(m.Scene(materials={"default": m.Material()}, objects=objs))


def surface_points(S, pid, k=400):
    """Points on the rims of the end circles (where the extremes are) and on the side."""
    kind, ref = S[L.S_PRIM_KIND][pid], S[L.S_PRIM_REF][pid]
    if kind == L.DISC:
        row = S[L.S_DISC][ref]
        b, a, h = row[0:3], row[3:6], 0.0
        r0 = r1 = row[L.DISC_RADIUS]
        e1 = row[L.DISC_REF:L.DISC_REF + 3]
    elif kind == L.CYLINDER:
        row = S[L.S_CYL][ref]
        b, a, h = row[0:3], row[3:6], row[L.CYL_HEIGHT]
        r0 = r1 = row[L.CYL_RADIUS]
        e1 = row[L.CYL_REF:L.CYL_REF + 3]
    else:
        row = S[L.S_CONE][ref]
        b, a, h = row[0:3], row[3:6], row[L.CONE_HEIGHT]
        r0, r1 = row[L.CONE_R0], row[L.CONE_R1]
        e1 = row[L.CONE_REF:L.CONE_REF + 3]
    e2 = np.cross(a, e1)
    phi = np.tile(np.linspace(0, 2 * np.pi, k // 2), 2)  # both rims all the way round
    z = np.concatenate([np.zeros(k // 2), np.ones(k // 2)])
    z[::7] = np.linspace(0, 1, len(z[::7]))
    rad = (r0 + (r1 - r0) * z)[:, None] * (np.cos(phi)[:, None] * e1 + np.sin(phi)[:, None] * e2)
    return b + (z * h)[:, None] * a + rad


@pytest.mark.parametrize("seed", [0, 1, 2])
def test_boxes_agree_hold_the_surface_and_are_tight(seed):
    pk = random_shapes(seed)
    S = pk.arrays
    numpy_boxes = pk.prim_bounds()
    np.testing.assert_array_equal(numpy_boxes, prim_boxes(S))
    for k, pid in enumerate(S[L.S_BOUNDED]):
        pts = surface_points(S, pid)
        lo, hi = numpy_boxes[k, :3], numpy_boxes[k, 3:]
        size = np.abs(numpy_boxes[k]).max()
        assert np.all(pts >= lo - 1e-12 * size) and np.all(pts <= hi + 1e-12 * size)
        # tight: the sampled rims reach the box's faces to within the sampling's sagitta
        span = hi - lo
        np.testing.assert_allclose(pts.min(0), lo, atol=1e-3 * span.max())
        np.testing.assert_allclose(pts.max(0), hi, atol=1e-3 * span.max())


@pytest.mark.parametrize("seed", [0, 1, 2])
def test_bounding_spheres_hold_the_surface(seed):
    pk = random_shapes(seed)
    S = pk.arrays
    bs = bounding_spheres(S)
    for k, pid in enumerate(S[L.S_BOUNDED]):
        pts = surface_points(S, pid)
        dist = np.linalg.norm(pts - bs[k, :3], axis=1)
        assert dist.max() <= bs[k, 3] * (1 + 1e-12)
        # minimal: some rim point lies on the sphere
        assert dist.max() >= bs[k, 3] * (1 - 1e-3)


def test_known_bounding_spheres():
    objs = [m.Cylinder("cylinder", base=(0, 0, 0), cap=(0, 2, 0), radius=1.0),
            m.Disc("disc", center=(1, 2, 3), normal=(1, 1, 0), radius=2.0),
            # a cone whose base circle dominates: the sphere is the base circle's own
            m.Cone("cone", base=(0, 0, 0), base_radius=3.0, cap=(0, 1, 0), cap_radius=0.0)]
    bs = bounding_spheres(pack(m.Scene(materials={"default": m.Material()},
                                       objects=objs)).arrays)
    np.testing.assert_allclose(bs[0], [0, 1, 0, math.sqrt(2.0)])
    np.testing.assert_allclose(bs[1], [1, 2, 3, 2.0])
    np.testing.assert_allclose(bs[2], [0, 0, 0, 3.0])
