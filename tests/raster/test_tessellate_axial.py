"""Cylinders, cones and discs as triangles: vertices on the true surfaces, normals the
quadric's own, wound outward, the circles' sagitta, and level of detail by projected size."""

from __future__ import annotations

import math

import numpy as np
import pytest

from scanray.raster.tessellate import circle_sagitta, circle_segments, tessellate
from scanray.scene import layout as L
from scanray.scene import model as m
from scanray.scene.pack import pack

SHAPES = [m.Cylinder("cylinder", base=(0.0, 0.0, 0.0), cap=(0.3, 2.0, 0.1), radius=0.5),
          m.Cylinder("cylinder", base=(2.0, 0.0, 0.0), cap=(2.0, 1.0, 0.0), radius=0.5,
                     open=True),
          m.Cone("cone", base=(-2.0, 0.0, 0.0), base_radius=0.8, cap=(-2.0, 1.5, 0.5),
                 cap_radius=0.0),
          m.Cone("cone", base=(0.0, 0.0, 3.0), base_radius=0.2, cap=(0.0, 1.0, 3.0),
                 cap_radius=0.6, open=True),
          m.Disc("disc", center=(0.0, 3.0, 0.0), normal=(0.0, 1.0, 1.0), radius=1.0,
                 hole_radius=0.4),
          m.Disc("disc", center=(0.0, -3.0, 0.0), normal=(1.0, 0.0, 0.0), radius=1.0)]


def soup(level=2, eye=(0.0, 1.0, -10.0), pixel_angle=None):
    pk = pack(m.Scene(materials={"default": m.Material()}, objects=SHAPES))
    return pk, tessellate(pk, np.array(eye), level, True, pixel_angle)


def radial(S, pid, p):
    """(distance from the axis - the radius there, z in [0, 1]) of points p (k, 3)."""
    kind, ref = S[L.S_PRIM_KIND][pid], S[L.S_PRIM_REF][pid]
    if kind == L.DISC:
        row = S[L.S_DISC][ref]
        q = p - row[0:3]
        return np.abs(q @ row[3:6]), None
    row = S[L.S_CYL][ref] if kind == L.CYLINDER else S[L.S_CONE][ref]
    r0, r1 = (row[L.CYL_RADIUS],) * 2 if kind == L.CYLINDER else (row[L.CONE_R0],
                                                                   row[L.CONE_R1])
    q = p - row[0:3]
    z = q @ row[3:6]
    rho = np.linalg.norm(q - z[:, None] * row[3:6], axis=1)
    h = row[6]
    return rho - (r0 + (r1 - r0) * z / h), z / h


def test_vertices_lie_on_the_surfaces_and_triangles_face_out():
    pk, s = soup()
    S = pk.arrays
    n = circle_segments(2)
    counts = np.bincount(s.PID, minlength=len(SHAPES))
    # capped cylinder: 2n side + 2n caps; open: 2n; apex cone: n side + n base cap;
    # open frustum: 2n; annulus: 2n; full disc: n
    assert list(counts) == [4 * n, 2 * n, 2 * n, 2 * n, 2 * n, n]
    fn = np.cross(s.P[:, 3:6] - s.P[:, 0:3], s.P[:, 6:9] - s.P[:, 0:3])
    assert np.all(np.linalg.norm(fn, axis=1) > 0)  # no degenerate triangles at apexes
    for pid in range(len(SHAPES)):
        sel = s.PID == pid
        pts = s.P[sel].reshape(-1, 3)
        nrm = s.N[sel].reshape(-1, 3)
        gap, z = radial(S, pid, pts)
        if z is None:  # discs: in their plane
            assert np.abs(gap).max() < 1e-12
        else:
            # side vertices are on the cone; cap vertices on the end planes, inside
            on_end = (np.abs(z) < 1e-12) | (np.abs(z - 1) < 1e-12)
            assert np.all(on_end | (np.abs(gap) < 1e-12))
            assert np.all(gap < 1e-12)
        np.testing.assert_allclose(np.linalg.norm(nrm, axis=1), 1.0)
        # every shading normal on its triangle's outward side (winding as the normals)
        f = fn[sel] / np.linalg.norm(fn[sel], axis=1, keepdims=True)
        assert np.all(np.sum(np.repeat(f, 3, axis=0) * nrm, axis=1) > 0.5)
        assert np.all((s.UV[sel] >= -1e-12) & (s.UV[sel] <= 1 + 1e-12))
    # capped ones are closed (culled when one-sided), open ones and discs two-sided
    closed = (S[L.S_PRIM_FLAGS] & L.FLAG_CLOSED) != 0
    assert list(closed) == [True, False, True, False, False, False]


@pytest.mark.parametrize("level", [0, 1, 3])
def test_circle_sagitta_is_the_gap_at_an_edge_midpoint(level):
    n = circle_segments(level)
    phi = 2 * np.pi * np.arange(n + 1) / n
    ring = np.stack([np.cos(phi), np.sin(phi)], 1)
    t = np.linspace(0, 1, 101)[:, None, None]
    pts = ring[None, :-1] * (1 - t) + ring[None, 1:] * t
    gap = 1 - np.linalg.norm(pts, axis=2)
    assert gap.max() == pytest.approx(circle_sagitta(level), rel=1e-9)


def test_level_of_detail_falls_with_distance():
    pix = 2 * math.tan(math.radians(22.5)) / 480
    near = soup(5, eye=(0.0, 1.0, -4.0), pixel_angle=pix)[1].n
    far = soup(5, eye=(0.0, 1.0, -400.0), pixel_angle=pix)[1].n
    fixed = soup(5)[1].n
    assert far < near <= fixed
    assert far <= 6 * 4 * circle_segments(1)  # a few pixels across: level 0-1
