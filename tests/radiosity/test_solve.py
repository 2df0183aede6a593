"""Progressive refinement: the furnace, energy bookkeeping, convergence, and the first
bounce of point lights against the ray tracer's Whitted diffuse term."""

from __future__ import annotations

import numpy as np
import pytest
from rad_scenes import box_polygons, meshed, scene

from scanray.radiosity.display import vertex_radiance
from scanray.radiosity.solve import direct_light, solve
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
