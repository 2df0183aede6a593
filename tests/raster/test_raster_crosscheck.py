"""Raster against ray tracing on the same packed scene: primary depth, object ids and
shadow visibility agree (tiny images; silhouette pixels excluded)."""

from __future__ import annotations

import math

import numpy as np
import pytest

from scanray import camera as cm
from scanray._jit import jit
from scanray.accel import traverse
from scanray.accel.traverse import any_hit, closest_hit, specialised
from scanray.raster.pipeline import render_raster
from scanray.scene import layout as L
from scanray.scene import model as m
from scanray.scene.load import default_scene
from scanray.scene.pack import pack
from scanray.shading.lights import light_at
from scanray.tolerances import RASTER_DEPTH_REL


@jit
def _trace(A, S, cam, W, H, depth, pid, shadow, cnt):
    """Primary depth / pid per pixel centre and, per light, 1 where a shadow ray from the hit
    reaches the light past opaque blockers (the ray tracer's test, without transmittance)."""
    lights = S[L.S_LIGHTS]
    for y in range(H):
        for x in range(W):
            o, d = cm.primary_ray(cam, x + 0.5, y + 0.5)
            t, p, _, _ = closest_hit(A, S, o, d, 0.0, math.inf, False, cnt)
            depth[y, x] = t
            pid[y, x] = p
            if p < 0:
                continue
            # step back along the ray, off the surface, then towards each light
            q = (o[0] + d[0] * t * (1 - 1e-7), o[1] + d[1] * t * (1 - 1e-7),
                 o[2] + d[2] * t * (1 - 1e-7))
            for li in range(lights.shape[0]):
                ld, dist, _ = light_at(lights[li], q)
                blk = any_hit(A, S, q, ld, 1e-6 * t, dist, True, cnt)
                shadow[y, x, li] = 1.0 if blk < 0 else 0.0


def ray_traced(scene, packed):
    """(depth (H, W) float64 inf = miss, object id (H, W) int64 -1 = miss,
    light visibility (H, W, nl) float64) by primary and shadow rays, brute force."""
    S = packed.arrays
    W, H = scene.camera.width, scene.camera.height
    depth = np.full((H, W), np.inf)
    pid = np.full((H, W), -1, np.int64)
    vis = np.zeros((H, W, len(S[L.S_LIGHTS])))
    A = traverse.build(packed, "none")
    specialised(_trace, A)(A, S, cm.pack_camera(scene.camera), W, H, depth, pid, vis,
                           np.zeros(64, np.int64))
    obj = np.where(pid >= 0, S[L.S_PRIM_OBJ][np.maximum(pid, 0)], -1)
    return depth, obj, vis


def interior(ids: np.ndarray) -> np.ndarray:
    """Pixels whose 8 neighbours show the same object: silhouettes excluded."""
    p = np.pad(ids, 1, mode="edge")
    ok = np.ones(ids.shape, bool)
    H, W = ids.shape
    for dy in (-1, 0, 1):
        for dx in (-1, 0, 1):
            ok &= p[1 + dy:1 + dy + H, 1 + dx:1 + dx + W] == ids
    return ok


def mesh_scene(width=64, height=48) -> m.Scene:
    """A closed box-ish mesh (an octahedron and a cube as triangles) over a floor polygon,
    lit by a directional light."""
    octa_v = np.array([[1, 0, 0], [-1, 0, 0], [0, 1, 0], [0, -1, 0], [0, 0, 1], [0, 0, -1]],
                      float) * 0.9 + [0.8, 1.0, 0.5]
    octa_f = np.array([[0, 2, 4], [2, 1, 4], [1, 3, 4], [3, 0, 4], [2, 0, 5], [1, 2, 5],
                       [3, 1, 5], [0, 3, 5]])
    return m.Scene(
        camera=m.Camera(position=(0.5, 2.5, -4.0), look_at=(0.0, 0.7, 0.5), fov=50.0,
                        width=width, height=height),
        lights=[m.Light(kind="directional", direction=(0.4, -1.0, 0.3))],
        materials={"a": m.Material(color=(0.8, 0.3, 0.2), ks=0.3),
                   "b": m.Material(color=(0.7, 0.7, 0.7), two_sided=False)},
        objects=[m.Mesh("mesh", material="a", vertices=octa_v, faces=octa_f, closed=True,
                        name="octahedron"),
                 m.Box("box", material="b", min=(-1.6, 0.0, -0.4), max=(-0.6, 0.8, 0.6)),
                 m.Polygon("polygon", material="a", vertices=np.array(
                     [[-3, 0, -3], [3, 0, -3], [3, 0, 3], [0, 0, 1.0], [-3, 0, 3]], float))])


def prims_scene(width=64, height=48) -> m.Scene:
    """A capped cylinder, an open tube seen into, a capped cone, an open frustum and an
    annulus over a floor, lit by a directional light (their tessellation against their
    quadrics)."""
    return m.Scene(
        camera=m.Camera(position=(0.5, 2.8, -4.5), look_at=(0.0, 0.6, 0.5), fov=50.0,
                        width=width, height=height),
        lights=[m.Light(kind="directional", direction=(0.5, -1.0, 0.4))],
        materials={"a": m.Material(color=(0.8, 0.3, 0.2), ks=0.3),
                   "b": m.Material(color=(0.7, 0.7, 0.7), two_sided=False)},
        objects=[m.Cylinder("cylinder", material="b", base=(-1.3, 0, 0.2), cap=(-1.3, 1.3, 0.2),
                            radius=0.45),
                 m.Cylinder("cylinder", material="a", base=(0.3, 0.35, -0.8),
                            cap=(1.5, 0.35, -0.2), radius=0.35, open=True),
                 m.Cone("cone", material="b", base=(0.2, 0, 0.9), base_radius=0.7,
                        cap=(0.2, 1.6, 0.9), cap_radius=0.0),
                 m.Cone("cone", material="a", base=(1.6, 0, 1.0), base_radius=0.2,
                        cap=(1.6, 0.8, 1.0), cap_radius=0.5, open=True),
                 m.Disc("disc", material="a", center=(-0.4, 1.4, 2.0), normal=(0.2, 0, -1),
                        radius=0.9, hole_radius=0.35),
                 m.Polygon("polygon", material="a", vertices=np.array(
                     [[-3, 0, -3], [3, 0, -3], [3, 0, 3], [-3, 0, 3]], float))])


def _scenes():
    sc = default_scene()
    sc.camera.width, sc.camera.height = 80, 60
    return {"default": sc, "mesh": mesh_scene(80, 60), "prims": prims_scene(80, 60)}


SCENES = _scenes()
_cache: dict = {}


def both(name):
    if name not in _cache:
        sc = SCENES[name]
        pk = pack(sc)
        # spheres at the finest level: the pipeline's own depth error, not the level of
        # detail's (tests/raster/test_raster_lod.py checks that against its bound)
        rimg, raovs, rstats = render_raster(sc, pk, {"shadow_map_size": 512,
                                                     "sphere_lod": False})
        _cache[name] = (ray_traced(sc, pk), (rimg, raovs, rstats))
    return _cache[name]


@pytest.mark.parametrize("name", ["default", "mesh", "prims"])
def test_depth_matches_ray_traced(name):
    (tdepth, tid, _), (_, aovs, _) = both(name)
    rid = aovs["id"].astype(np.int64)
    assert (rid >= 0).sum() > 0.3 * rid.size
    ok = interior(tid) & (tid >= 0) & (rid == tid)
    # coverage: interior pixels agree on which object is seen
    covered = interior(tid) & (tid >= 0)
    assert (ok.sum() / covered.sum()) >= 0.995
    rel = np.abs(aovs["depth"][ok] - tdepth[ok]) / tdepth[ok]
    assert np.mean(rel <= RASTER_DEPTH_REL) >= 0.995, np.sort(rel)[-10:]
    # misses agree too
    assert np.all(np.isinf(aovs["depth"][interior(tid) & (tid < 0)]))


@pytest.mark.parametrize("name", ["default", "mesh", "prims"])
def test_shadows_match_shadow_rays(name):
    (_, tid, tvis), (_, aovs, _) = both(name)
    rid = aovs["id"].astype(np.int64)
    sc = SCENES[name]
    pk = pack(sc)
    lights = pk.arrays[L.S_LIGHTS]
    ok = interior(tid) & (tid >= 0) & (rid == tid)
    n = aovs["normal"]
    p = points(sc, aovs["depth"])
    for li in range(len(lights)):
        # lit pixels: the surface faces the light, away from the terminator
        if lights[li, L.LIGHT_KIND] == L.LIGHT_DIRECTIONAL:
            ldir = np.broadcast_to(-lights[li, L.LIGHT_DIR:L.LIGHT_DIR + 3], p.shape)
        else:
            ldir = lights[li, L.LIGHT_POS:L.LIGHT_POS + 3] - p
            ldir = ldir / np.linalg.norm(ldir, axis=-1, keepdims=True)
        sel = ok & (np.sum(n * ldir, axis=-1) > 0.1)
        rv = aovs["visibility"][..., li][sel] >= 0.5
        tv = tvis[..., li][sel] > 0.5
        assert sel.sum() > 0.3 * sel.size
        assert 0 < tv.sum() < tv.size  # some shadow, some light
        assert np.mean(rv == tv) >= 0.98, (np.mean(rv == tv), sel.sum())


def points(scene, depth):
    """World points at Euclidean ``depth`` along each pixel centre's primary ray."""
    cam = cm.pack_camera(scene.camera)
    H, W = depth.shape
    out = np.zeros((H, W, 3))
    for y in range(H):
        for x in range(W):
            o, d = cm.primary_ray(cam, x + 0.5, y + 0.5)
            t = depth[y, x] if np.isfinite(depth[y, x]) else 0.0
            out[y, x] = np.add(o, np.multiply(d, t))
    return out
