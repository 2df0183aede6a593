"""Progressive refinement: the furnace, energy bookkeeping, convergence, and the first
bounce of point lights against the ray tracer's Whitted diffuse term."""

from __future__ import annotations

import numpy as np
import pytest
from rad_scenes import box_polygons, meshed, scene

from scanray.radiosity.display import vertex_radiance
from scanray.radiosity.solve import direct_light, solve
from scanray.scene import layout as L
from scanray.scene.load import scene_from_dict


def test_furnace():
    """Every wall of a closed box emits E and reflects rho: L = E / (1 - rho) everywhere."""
    E, rho = np.array([0.3, 0.6, 1.2]), 0.55
    d = scene(box_polygons("hot"), {"hot": {"color": [1.0, 1.0, 1.0], "kd": rho, "ka": 0.0,
                                            "emission": E.tolist(), "two_sided": False}})
    pk, m, obj = meshed(d, 0.3, 2)
    sol = solve(m, hemicube=128, threshold=1e-4)
    assert sol.unshot_fraction < 1e-4
    exact = E / (1 - rho)
    # what is shown (vertex radiances) to 1%; single elements to the hemicube's pixel noise
    np.testing.assert_allclose(vertex_radiance(m, sol.L), np.broadcast_to(exact, (m.n, 3, 3)),
                               rtol=0.01)
    np.testing.assert_allclose(sol.L, np.broadcast_to(exact, sol.L.shape), rtol=0.015)
    # with the ambient term, the picture is right long before convergence
    early = solve(m, hemicube=128, threshold=0.2)
    assert early.unshot_fraction > 0.05
    np.testing.assert_allclose(early.shown(True), sol.L, rtol=0.05)
    assert np.abs(early.L - sol.L).max() > 0.1 * exact.max()  # and far off without it


def _lamp_box():
    """A closed box lit by a small emitter in its ceiling, walls of three colours."""
    walls = box_polygons("white")
    walls[4]["material"] = "red"
    walls[5]["material"] = "green"
    lamp = [[0.4, 0.6, 0.999], [0.6, 0.6, 0.999], [0.6, 0.4, 0.999], [0.4, 0.4, 0.999]]
    mats = {"white": {"color": [0.6, 0.6, 0.6], "kd": 1.0, "ka": 0.0, "two_sided": False},
            "red": {"color": [0.6, 0.1, 0.1], "kd": 1.0, "ka": 0.0, "two_sided": False},
            "green": {"color": [0.1, 0.6, 0.1], "kd": 1.0, "ka": 0.0, "two_sided": False},
            "lamp": {"color": [0.0, 0.0, 0.0], "kd": 0.0, "ka": 0.0, "two_sided": False,
                     "emission": [10.0, 10.0, 10.0]}}
    return scene(walls + [{"kind": "polygon", "material": "lamp", "vertices": lamp}], mats)


@pytest.fixture(scope="module")
def lamp_box():
    return meshed(_lamp_box(), 0.25, 2)


def test_unshot_energy_never_increases(lamp_box):
    pk, m, obj = lamp_box
    sol = solve(m, hemicube=32, threshold=1e-3)
    h = np.array(sol.history)
    assert h[0] == 1.0 and h[-1] < 1e-3
    assert np.all(np.diff(h) <= 1e-12)
    assert sol.shots == len(h) - 1


def test_converges_as_threshold_falls(lamp_box):
    pk, m, obj = lamp_box
    ref = solve(m, hemicube=32, threshold=1e-4).L
    errs = [np.abs(solve(m, hemicube=32, threshold=t).L - ref).mean()
            for t in (1e-1, 1e-2, 1e-3)]
    assert errs[0] > errs[1] > errs[2]
    assert errs[2] < 1e-3 * np.abs(ref).mean()


def test_point_light_first_bounce_is_the_whitted_diffuse_term():
    """A floor under a point light (and a blocker casting a shadow): each element's direct
    radiance is kd C (L.N) Il at its centroid, 0 in the shadow."""
    from scanray.accel import traverse
    from scanray.scene.pack import pack

    floor = [[-2.0, 0.0, -2.0], [-2.0, 0.0, 2.0], [2.0, 0.0, 2.0], [2.0, 0.0, -2.0]]
    d = scene([{"kind": "polygon", "material": "m", "vertices": floor},
               {"kind": "sphere", "material": "m", "center": [0.0, 1.0, 0.0],
                "radius": 0.3}])
    d["lights"] = [{"kind": "point", "position": [0.0, 3.0, 0.0], "color": [1.0, 0.5, 0.25]}]
    sc = scene_from_dict(d)
    pk = pack(sc)
    from scanray.radiosity.mesh import build_mesh

    m = build_mesh(pk, 0.2, 1)
    direct = direct_light(m, pk, traverse.build(pk, "bvh"))
    on_floor = np.abs(m.normal[:, 1] - 1.0) < 1e-9
    on_floor &= np.abs(m.P[:, 1]) < 1e-9
    c = m.P[on_floor].reshape(-1, 3, 3).mean(axis=1)
    to_light = np.array([0.0, 3.0, 0.0]) - c
    dist = np.linalg.norm(to_light, axis=1)
    cos = to_light[:, 1] / dist
    # the sphere's shadow: centroids whose ray to the light passes within r of its centre
    t = np.clip(((np.array([0.0, 1.0, 0.0]) - c) * to_light).sum(1) / dist ** 2, 0, 1)
    miss = np.linalg.norm(c + t[:, None] * to_light - [0.0, 1.0, 0.0], axis=1)
    lit = miss > 0.3 + 1e-2
    shadow = miss < 0.3 - 1e-2
    expect = 0.5 * cos[:, None] * np.array([1.0, 0.5, 0.25])
    got = direct[on_floor]
    np.testing.assert_allclose(got[lit], expect[lit], rtol=1e-5)  # origins step off by eps
    assert shadow.sum() > 3 and np.all(got[shadow] == 0.0)


def test_closed_form_over_clipped_polygons():
    """point_to_polygon of a square clipped in half is half the square's factor; the
    compiled forms agree with the NumPy ones on random triangles and planes."""
    from scanray.radiosity.analytic import (
        clip_to_front,
        clip_to_front_jit,
        point_to_polygon,
        point_to_polygon_jit,
        point_to_triangle,
    )

    sq = np.array([[-1.0, -1.0, 1.0], [1.0, -1.0, 1.0], [1.0, 1.0, 1.0], [-1.0, 1.0, 1.0]])
    o, up = np.zeros(3), np.array([0.0, 0.0, 1.0])
    whole = point_to_polygon(o, up, sq)
    half = clip_to_front(sq, o, np.array([1.0, 0.0, 0.0]), 0.0)
    assert len(half) == 4 and point_to_polygon(o, up, half) == pytest.approx(whole / 2)
    assert len(clip_to_front(sq, o, up, 0.0)) == 4  # all of it in front
    assert len(clip_to_front(sq, o + 2 * up, up, 0.0)) == 0  # none of it
    rng = np.random.default_rng(11)
    out = np.zeros((4, 3))
    for _ in range(200):
        T = rng.normal(size=9) + [0, 0, 3] * 3
        x, mo, mn = rng.normal(size=3) * 0.3, rng.normal(size=3) + [0, 0, 3], rng.normal(size=3)
        ref = clip_to_front(T.reshape(3, 3), mo, mn, 1e-9)
        k = clip_to_front_jit(T, mo, mn, 1e-9, out)
        np.testing.assert_allclose(out[:k], ref, atol=1e-12)
        np.testing.assert_allclose(point_to_polygon_jit(*x, *up, out, k),
                                   point_to_polygon(x, up, ref) if k >= 3 else 0.0,
                                   rtol=1e-12, atol=1e-15)
        if np.all(T.reshape(3, 3)[:, 2] > x[2]):
            tri = point_to_triangle(x[None], up[None], T[None])[0]
            assert point_to_polygon(x, up, T.reshape(3, 3)) == pytest.approx(tri, rel=1e-12)


@pytest.fixture(scope="module")
def cornell_mesh():
    from pathlib import Path

    from scanray.radiosity.mesh import build_mesh
    from scanray.scene.load import load_scene
    from scanray.scene.pack import pack

    root = Path(__file__).resolve().parents[2]
    pk = pack(load_scene(root / "examples" / "cornell_radiosity.toml"))
    return pk, build_mesh(pk, 50.0, 4)


def test_shoot_matches_the_numpy_reference(cornell_mesh):
    """The compiled shot gives every receiver rho dL_p F_jp with F_jp as the NumPy
    reference computes it: reciprocity, near_receivers' closed forms over the clipped
    polygons, at most F_MAX."""
    from scanray.radiosity.hemicube import Hemicube
    from scanray.radiosity.solve import F_MAX, near_receivers, shoot, shot_mesh, unshot_power

    _, m = cornell_mesh
    hc = Hemicube(m.P, 64, m.size)
    F, sm, power = np.zeros(m.n), shot_mesh(m), np.zeros(m.n_patches)
    for p in range(0, m.n_patches, 23):
        hc.form_factors(m.patch_centre[p], m.patch_normal[p], F)
        U = np.full((m.n, 3), 0.5)
        a, b = m.patch_first[p], m.patch_first[p + 1]
        U[a:b] = [1.0, 2.0, 3.0]
        L_, U0 = np.zeros((m.n, 3)), U.copy()
        best, total = shoot(p, F, sm, 1e-9 * m.size, L_, U, power)
        seen = np.flatnonzero(F)
        f = F[seen] * m.patch_area[p] / m.area[seen]
        near_receivers(m, p, seen, F, f)
        ref = m.rho[seen] * np.array([1.0, 2.0, 3.0]) * np.minimum(f, F_MAX)[:, None]
        np.testing.assert_allclose(L_[seen], ref, rtol=1e-10, atol=1e-15)
        assert np.count_nonzero(L_) == np.count_nonzero(ref)
        U0[a:b] = 0.0
        U0[seen] += ref
        np.testing.assert_allclose(power, unshot_power(m, U0), rtol=1e-12)
        assert best == np.argmax(power) and total == pytest.approx(power.sum())


def test_no_light_leaks_onto_the_short_block_from_the_floor_under_it(cornell_mesh):
    """A floor patch reaching under the short block has its centre 2.4 mm in front of the
    block's front face: from there the face's bottom elements fill a quarter of the view,
    and reciprocity gave them F_jp = 10. The closed forms over the part of the patch in
    front of the face bring it down to what an element at a wall's foot can see of a floor
    (at most half its view)."""
    from scanray.radiosity.hemicube import Hemicube
    from scanray.radiosity.solve import near_receivers

    pk, m = cornell_mesh
    obj = pk.arrays[L.S_PRIM_OBJ][m.pid]
    block = pk.object_names.index("short block")
    floor = pk.object_names.index("floor")
    hc = Hemicube(m.P, 128, m.size)
    F = np.zeros(m.n)
    worst = 0.0
    for p in np.unique(m.patch[obj == floor]):
        hc.form_factors(m.patch_centre[p], m.patch_normal[p], F)
        seen = np.flatnonzero(F)
        wall = seen[(obj[seen] == block) & (np.abs(m.normal[seen, 1]) < 0.5)]
        if not len(wall):
            continue
        f = F[wall] * m.patch_area[p] / m.area[wall]
        near_receivers(m, p, wall, F, f)
        worst = max(worst, f.max())
    assert 0.0 < worst <= 0.5
