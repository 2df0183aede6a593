"""Scan conversion: exact coverage of pixel centres with the top-left rule, watertight
meshes, and triangles clipped at the near plane / reaching behind the eye."""

from __future__ import annotations

import numpy as np
from hypothesis import given, settings
from hypothesis import strategies as st
from test_raster_crosscheck import interior, ray_traced

from scanray import camera as cm
from scanray.raster.draw import draw
from scanray.raster.tessellate import TriSoup
from scanray.raster.transform import clip_from_world
from scanray.scene import model as m
from scanray.scene.pack import pack, triangle_corners

W, H = 48, 32
CAM = m.Camera(position=(0.0, 0.0, 0.0), look_at=(0.0, 0.0, 1.0), fov=60.0, width=W, height=H)


def soup_from_world(P: np.ndarray) -> TriSoup:
    n = len(P)
    return TriSoup(P=np.ascontiguousarray(P, dtype=np.float64), N=np.zeros((n, 9)),
                   UV=np.zeros((n, 6)), PID=np.zeros(n, np.int64), CULL=np.zeros(n, np.int8),
                   CAST=np.ones(n, np.int8))


def soup_from_screen(tris: np.ndarray, dist: float = 5.0) -> TriSoup:
    """Triangles whose vertices project to the image points ``tris`` ((n, 3, 2) pixels):
    each vertex sits at ``dist`` along its primary ray."""
    cam = cm.pack_camera(CAM)
    P = np.zeros((len(tris), 9))
    for i, tri in enumerate(tris):
        for k, (x, y) in enumerate(tri):
            o, d = cm.primary_ray(cam, float(x), float(y))
            P[i, 3 * k:3 * k + 3] = np.add(o, np.multiply(d, dist))
    return soup_from_world(P)


def run(soup: TriSoup, cam: m.Camera = CAM):
    M = clip_from_world(cm.camera_from_world(cam), cm.clip_from_camera(cam, 1e-3, 1e3))
    return draw(soup, M, cam.width, cam.height, True, np.ones(soup.n, np.int8), cull=False,
                tile=16)


def reference_coverage(tri: np.ndarray) -> np.ndarray:
    """(H, W) bool: pixel centres inside the triangle (exact integer arithmetic on the
    1/256-pixel grid), a centre on an edge only if it is a top or left edge."""
    q = np.round(np.asarray(tri, dtype=np.float64) * 256).astype(np.int64).tolist()
    (ax, ay), (bx, by), (cx, cy) = q
    area = (bx - ax) * (cy - ay) - (by - ay) * (cx - ax)
    out = np.zeros((H, W), bool)
    if area == 0:
        return out
    if area < 0:
        (bx, by), (cx, cy) = (cx, cy), (bx, by)
    edges = [((bx, by), (cx, cy)), ((cx, cy), (ax, ay)), ((ax, ay), (bx, by))]
    for j in range(H):
        for i in range(W):
            px, py = 256 * i + 128, 256 * j + 128
            inside = True
            for (x0, y0), (x1, y1) in edges:
                e = (x1 - x0) * (py - y0) - (y1 - y0) * (px - x0)
                dx, dy = x1 - x0, y1 - y0
                top_left = dy < 0 or (dy == 0 and dx > 0)
                if e < 0 or (e == 0 and not top_left):
                    inside = False
                    break
            out[j, i] = inside
    return out


def test_hand_computed_triangle_with_centres_on_its_edges():
    # legs on the top row's and left column's pixel centres, hypotenuse through centres:
    # (i, j) covered iff i + j <= 7 (the top and left edges own their centres, the
    # hypotenuse -- a right edge -- does not): 36 pixels
    p = run(soup_from_screen(np.array([[[0.5, 0.5], [8.5, 0.5], [0.5, 8.5]]])))
    cov = p.tri >= 0
    j, i = np.mgrid[0:H, 0:W]
    assert np.array_equal(cov, i + j <= 7)
    assert cov.sum() == 36
    assert p.stats["fragments"] == 36


def test_winding_does_not_matter_without_culling():
    a = run(soup_from_screen(np.array([[[3.2, 1.0], [40.0, 6.5], [9.5, 29.0]]])))
    b = run(soup_from_screen(np.array([[[3.2, 1.0], [9.5, 29.0], [40.0, 6.5]]])))
    assert np.array_equal(a.tri >= 0, b.tri >= 0)


coord = st.integers(-40, 2 * W * 2 + 40).map(lambda k: k / 2.0)  # half-pixel grid: many
fine = st.integers(-256 * 4, 256 * (W + 4)).map(lambda k: k / 256.0)  # centres on edges


@settings(max_examples=40, derandomize=True, deadline=None)
@given(st.lists(st.tuples(st.one_of(coord, fine), st.one_of(coord, fine)), min_size=3,
                max_size=3))
def test_triangle_covers_exactly_the_centres_inside(pts):
    tri = np.array(pts)
    tri[:, 1] = np.clip(tri[:, 1], -20, H + 20)
    p = run(soup_from_screen(tri[None]))
    ref = reference_coverage(tri)
    assert np.array_equal(p.tri >= 0, ref)
    assert p.stats["fragments"] == ref.sum()


def _grid_mesh(seed: int) -> np.ndarray:
    """Triangles of a jittered grid that covers the image and more, random diagonals,
    one vertex exactly on a pixel centre and one exactly on a pixel corner."""
    rng = np.random.default_rng(seed)
    xs = np.linspace(-6, W + 6, 9)
    ys = np.linspace(-6, H + 6, 6)
    gx, gy = np.meshgrid(xs, ys)
    jit_ = rng.integers(-600, 600, size=gx.shape + (2,)) / 256.0
    jit_[[0, -1], :] = 0
    jit_[:, [0, -1]] = 0
    v = np.stack([gx, gy], -1) + jit_
    v[2, 3] = (20.5, 12.5)
    v[3, 5] = (31.0, 20.0)
    tris = []
    for r in range(len(ys) - 1):
        for c in range(len(xs) - 1):
            a, b, cc, d = v[r, c], v[r, c + 1], v[r + 1, c + 1], v[r + 1, c]
            if rng.random() < 0.5:
                tris += [(a, b, cc), (a, cc, d)]
            else:
                tris += [(a, b, d), (b, cc, d)]
    return np.array(tris)


def test_mesh_covering_the_screen_colours_every_pixel_once():
    for seed in range(3):
        p = run(soup_from_screen(_grid_mesh(seed)))
        assert np.all(p.tri >= 0)
        assert p.stats["fragments"] == W * H  # no pixel twice


def test_fan_around_a_pixel_centre_is_watertight():
    c = np.array([20.5, 12.5])
    ang = np.linspace(0, 2 * np.pi, 13)[:-1]
    ring = c + 40 * np.stack([np.cos(ang), np.sin(ang)], 1)
    tris = np.array([(c, ring[k], ring[(k + 1) % 12]) for k in range(12)])
    p = run(soup_from_screen(tris))
    assert np.all(p.tri >= 0)
    assert p.stats["fragments"] == W * H


def test_triangle_behind_the_eye_draws_nothing():
    p = run(soup_from_world(np.array([[-1.0, -1, -2, 1, -1, -2, 0, 1, -2]])))
    assert p.stats["triangles_rejected"] == 1
    assert not np.any(p.tri >= 0)


def test_triangle_through_the_near_plane_matches_ray_tracing():
    # a floor triangle reaching from behind the eye to far in front of it
    sc = m.Scene(camera=CAM, materials={"d": m.Material()},
                 objects=[m.Mesh("mesh", material="d", vertices=np.array(
                     [[-6.0, -1.0, -5.0], [6.0, -1.0, -5.0], [0.5, -1.0, 30.0]]),
                     faces=np.array([[0, 2, 1]]))])
    pk = pack(sc)
    tdepth, tid, _ = ray_traced(sc, pk)
    p = run(soup_from_world(triangle_corners(pk.arrays)))
    assert p.stats["triangles_clipped"] == 1
    ok = interior(tid)
    assert np.array_equal((p.tri >= 0)[ok], (tid >= 0)[ok])
    # depth: view depth 1 / key along each centre's ray, as Euclidean distance
    cam = cm.pack_camera(CAM)
    for y, x in zip(*np.nonzero(ok & (tid >= 0)), strict=True):
        _, d = cm.primary_ray(cam, x + 0.5, y + 0.5)
        t = (1.0 / p.zbuf[y, x]) / d[2]
        assert abs(t - tdepth[y, x]) <= 1e-5 * tdepth[y, x]
