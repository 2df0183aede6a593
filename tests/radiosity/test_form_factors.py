"""Hemicube form factors against closed forms (Howell's catalogue; Siegel & Howell,
"Thermal Radiation Heat Transfer"), closure and reciprocity."""

from __future__ import annotations

import math

import numpy as np
import pytest
from rad_scenes import box_polygons, meshed, scene, square

from scanray.radiosity.hemicube import Hemicube, delta_form_factors


def point_to_square(c: float, half: float = 0.5) -> float:
    """Form factor from a point to a parallel square of side 2 half centred above it at
    height c: four corner rectangles (Howell's catalogue, configuration B-3)."""
    a = b = half / c
    f = (a / math.sqrt(1 + a * a) * math.atan(b / math.sqrt(1 + a * a))
         + b / math.sqrt(1 + b * b) * math.atan(a / math.sqrt(1 + b * b))) / (2 * math.pi)
    return 4 * f


def parallel_squares(c: float = 1.0) -> float:
    """Two coaxial parallel unit squares c apart (Howell's catalogue C-11)."""
    x = y = 1.0 / c
    X, Y = 1 + x * x, 1 + y * y
    return 2 / (math.pi * x * y) * (
        math.log(math.sqrt(X * Y / (1 + x * x + y * y)))
        + x * math.sqrt(Y) * math.atan(x / math.sqrt(Y))
        + y * math.sqrt(X) * math.atan(y / math.sqrt(X))
        - x * math.atan(x) - y * math.atan(y))


def test_closed_forms_themselves():
    assert parallel_squares() == pytest.approx(0.1998, abs=1e-4)


def test_delta_form_factors_sum_to_one_and_match_the_integral():
    top, side = delta_form_factors(64)
    assert top.sum() + 4 * side.sum() == pytest.approx(1.0, abs=1e-12)
    # the top face alone is the point-to-square factor of a 2 x 2 square at height 1
    assert top.sum() == pytest.approx(point_to_square(1.0, 1.0), rel=2e-3)


def _area_factor(d, src, dst, n):
    """Area-to-area F(src -> dst): hemicubes at every element of src, averaged by area."""
    pk, m, obj = meshed(d, 0.13)
    hc = Hemicube(m.P, n, m.size)
    F = np.zeros(m.n)
    tot = 0.0
    for e in np.flatnonzero(obj == src):
        c = m.P[e].reshape(3, 3).mean(axis=0)
        hc.form_factors(c, m.normal[e], F)
        tot += m.area[e] * F[obj == dst].sum()
    return tot / m.area[obj == src].sum()


def test_parallel_unit_squares():
    d = scene([{"kind": "polygon", "material": "m", "vertices": square(0.0, True)},
               {"kind": "polygon", "material": "m", "vertices": square(1.0, False)}])
    assert _area_factor(d, 0, 1, 128) == pytest.approx(0.1998, rel=0.01)


def test_perpendicular_squares_sharing_an_edge():
    floor = [[0, 0, 0], [1, 0, 0], [1, 1, 0], [0, 1, 0]]  # faces +z
    wall = [[0, 0, 0], [0, 1, 0], [0, 1, 1], [0, 0, 1]]  # x = 0, faces +x
    d = scene([{"kind": "polygon", "material": "m", "vertices": floor},
               {"kind": "polygon", "material": "m", "vertices": wall}])
    assert _area_factor(d, 0, 1, 128) == pytest.approx(0.2000, rel=0.015)


def test_point_to_coaxial_disk_is_sin_squared():
    """A small patch under a disk of radius r at height h: F = sin^2(theta), tan theta = r/h
    (the disk as a 96-gon; its area is 0.07% under the circle's)."""
    r, h, nseg = 1.0, 1.5, 96
    ang = np.linspace(0, 2 * np.pi, nseg, endpoint=False)[::-1]
    disk = np.stack([r * np.cos(ang), r * np.sin(ang), np.full(nseg, h)], axis=1)
    d = scene([{"kind": "polygon", "material": "m", "vertices": square(0.0, True, 0.01)},
               {"kind": "polygon", "material": "m", "vertices": disk.tolist()}])
    pk, m, obj = meshed(d, 0.2)
    hc = Hemicube(m.P, 256, m.size)
    F = np.zeros(m.n)
    hc.form_factors(np.zeros(3), np.array([0.0, 0.0, 1.0]), F)
    sin2 = r * r / (r * r + h * h)
    assert F[obj == 1].sum() == pytest.approx(sin2, rel=0.01)


def test_resolution_error_shrinks():
    """Mean error over squares whose edges fall anywhere on the pixel grid."""
    sizes = (0.61, 0.77, 0.93)
    errs = []
    for n in (16, 64, 256):
        e = 0.0
        for size in sizes:
            d = scene([{"kind": "polygon", "material": "m",
                        "vertices": square(1.0, False, size)}])
            pk, m, obj = meshed(d, 0.1)
            hc = Hemicube(m.P, n, m.size)
            F = np.zeros(m.n)
            hc.form_factors(np.zeros(3), np.array([0.0, 0.0, 1.0]), F)
            e += abs(F.sum() - point_to_square(1.0, size / 2)) / len(sizes)
        errs.append(e)
    assert errs[0] > errs[1] > errs[2]
    assert errs[2] < 2e-3  # about 1% of these factors (0.11 to 0.21)


def test_closure_in_a_closed_box(closed_box):
    """Every hemicube pixel inside a closed box shows an element: each patch's form factors
    sum to 1 (no cracks between walls, nothing lost at the near plane)."""
    pk, m, obj = closed_box
    hc = Hemicube(m.P, 64, m.size)
    F = np.zeros(m.n)
    for p in range(0, m.n_patches, 7):
        hc.form_factors(m.patch_centre[p], m.patch_normal[p], F)
        assert F.sum() == pytest.approx(1.0, abs=1e-9)


def test_reciprocity():
    """A_i F_ij = A_j F_ji between patches of a closed box (area-to-area factors: hemicubes
    at each of the 16 elements of the shooting patch, averaged by area)."""
    pk, m, obj = meshed(scene(box_polygons()), 0.125, 4)
    hc = Hemicube(m.P, 256, m.size)
    F = np.zeros(m.n)

    def area_factor(i, j):
        tot = 0.0
        for e in np.flatnonzero(m.patch == i):
            hc.form_factors(m.P[e].reshape(3, 3).mean(axis=0), m.normal[e], F)
            tot += m.area[e] * F[m.patch == j].sum()
        return tot / m.patch_area[i]

    rng = np.random.default_rng(3)
    checked = 0
    for i, j in rng.choice(m.n_patches, size=(min(12, m.n_patches // 2), 2),
                           replace=False):
        if np.dot(m.patch_normal[i], m.patch_normal[j]) > 0.99:
            continue  # coplanar: both zero
        ai, aj = m.patch_area[i], m.patch_area[j]
        assert ai * area_factor(i, j) == pytest.approx(aj * area_factor(j, i), rel=0.05)
        checked += 1
    assert checked >= 6


def test_hemicube_is_the_rasterisers_picture_of_its_six_half_faces():
    """Each half face's item buffer is, pixel for pixel, what raster.draw.draw draws
    through the same view (the one compiled call culls, sets up and scan-converts with the
    rasteriser's own per-triangle stages)."""
    from pathlib import Path

    from scanray.radiosity.hemicube import (
        element_soup,
        half_face_matrices,
        shooter_frame,
    )
    from scanray.radiosity.mesh import build_mesh
    from scanray.raster.draw import draw
    from scanray.scene.load import load_scene
    from scanray.scene.pack import pack

    cornell = Path(__file__).resolve().parents[2] / "examples" / "cornell_radiosity.toml"
    m = build_mesh(pack(load_scene(cornell)), 150.0, 2)
    n = 64
    hc = Hemicube(m.P, n, m.size)
    soup = element_soup(m.P)
    F = np.zeros(m.n)
    for p in range(0, m.n_patches, 9):
        x, nrm = m.patch_centre[p], m.patch_normal[p]
        hc.form_factors(x, nrm, F)
        eye = x + hc.lift * nrm
        M = half_face_matrices(eye, shooter_frame(nrm), hc.near, hc.far)
        above = ((m.P.reshape(-1, 3) @ nrm - eye @ nrm).reshape(-1, 3).max(axis=1) > 0)
        for f in range(6):
            pa = draw(soup, M[f], n, n // 2, True, above.astype(np.int8), cull=True)
            ids = np.where(pa.tri >= 0, pa.SRC[np.maximum(pa.tri, 0)], -1)
            assert np.array_equal(ids, hc.scratch.ids[f]), (p, f)


def test_half_faces_tile_the_top_face():
    """The two top halves show the rows of the full top face (the second turned half a
    turn), the four sides are the side faces' views."""
    from scanray.radiosity.hemicube import face_matrices, half_face_matrices, shooter_frame

    rng = np.random.default_rng(5)
    n = 16
    for _ in range(5):
        nrm = rng.normal(size=3)
        nrm /= np.linalg.norm(nrm)
        eye = rng.normal(size=3)
        full = face_matrices(eye, nrm, 1e-3, 10.0)
        half = half_face_matrices(eye, shooter_frame(nrm), 1e-3, 10.0)
        for k in range(4):
            np.testing.assert_allclose(half[2 + k], full[1 + k], atol=1e-12)
        R = shooter_frame(nrm)
        pts = eye + rng.normal(size=(50, 3)) @ R * [1, 1, 0] + R[2] * rng.uniform(1, 2, (50, 1))

        def pixel(M, rows, p):
            c = M @ np.append(p, 1.0)
            return (c[0] / c[3] + 1) / 2 * n, (1 - c[1] / c[3]) / 2 * rows

        for p in pts:
            col, row = pixel(full[0], n, p)
            if not (0 <= col <= n and 0 <= row <= n):
                continue
            if row <= n / 2:
                np.testing.assert_allclose(pixel(half[0], n // 2, p), (col, row), atol=1e-9)
            else:
                np.testing.assert_allclose(pixel(half[1], n // 2, p), (n - col, n - row),
                                           atol=1e-9)
