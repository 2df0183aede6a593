"""The packed scene's mesh storage: indexed vertices, normals and uvs only where a mesh has
them, narrow per-primitive columns; every triangle reads back exactly what was given."""

from __future__ import annotations

import numpy as np
import pytest

from scanray.errors import SceneError
from scanray.scene import layout as L
from scanray.scene import model as m
from scanray.scene.pack import corner_attributes, pack, prim_bounds, triangle_corners


def grid_mesh(k: int, rng, normals=False, uvs=False, **kw) -> m.Mesh:
    """A k x k bumpy height field: (k+1)^2 vertices, 2 k^2 triangles (a real mesh's ratio)."""
    x, z = np.meshgrid(np.arange(k + 1.0), np.arange(k + 1.0))
    v = np.stack([x.ravel(), rng.random(x.size), z.ravel()], axis=1) * rng.uniform(0.1, 10)
    i = (np.arange(k)[:, None] * (k + 1) + np.arange(k)[None, :]).ravel()
    f = np.concatenate([np.stack([i, i + 1, i + k + 1], 1),
                        np.stack([i + 1, i + k + 2, i + k + 1], 1)])
    n = rng.normal(size=v.shape) if normals else None
    uv = rng.random((len(v), 2)) if uvs else None
    return m.Mesh("mesh", vertices=v, faces=f, normals=n, uvs=uv, **kw)


def test_corners_normals_uvs_read_back_exactly():
    rng = np.random.default_rng(3)
    meshes = [grid_mesh(3, rng), grid_mesh(2, rng, normals=True), grid_mesh(4, rng, uvs=True),
              grid_mesh(2, rng, normals=True, uvs=True,
                        transform=m.Transform(scale=(2.0, 2.0, 2.0), rotate=(10.0, 20.0, 0.0)))]
    objs = [m.Sphere("sphere", center=(0.0, 0, 0), radius=1.0), *meshes,
            m.Box("box", min=(0.0, 0, 0), max=(1.0, 1, 1),
                  transform=m.Transform(rotate=(0.0, 30.0, 0.0)))]
    packed = pack(m.Scene(materials={"default": m.Material()}, objects=objs))
    S = packed.arrays
    kinds = S[L.S_PRIM_KIND]
    for oi, o in enumerate(objs):
        pids = np.flatnonzero((S[L.S_PRIM_OBJ] == oi) & (kinds == L.TRIANGLE))
        if not isinstance(o, m.Mesh):
            continue
        xf = None if o.transform is None or o.transform.is_identity else o.transform.matrix()
        v = o.vertices if xf is None else o.vertices @ xf[:3, :3].T + xf[:3, 3]
        np.testing.assert_array_equal(triangle_corners(S, S[L.S_PRIM_REF][pids]),
                                      v[o.faces].reshape(-1, 9))
        flags = S[L.S_PRIM_FLAGS][pids]
        assert ((flags & L.FLAG_SMOOTH) != 0).all() == (o.normals is not None)
        assert ((flags & L.FLAG_UV) != 0).all() == (o.uvs is not None)
        if o.uvs is not None:
            np.testing.assert_array_equal(corner_attributes(S, pids, 1),
                                          o.uvs[o.faces].reshape(-1, 6))
        if o.normals is not None and xf is None:
            np.testing.assert_array_equal(corner_attributes(S, pids, 0),
                                          o.normals[o.faces].reshape(-1, 9))
    # normals and uvs are stored for the meshes that have them only
    assert len(S[L.S_TRI_NORMALS]) == sum(len(o.vertices) for o in meshes if o.normals is not None)
    assert len(S[L.S_TRI_UV]) == sum(len(o.vertices) for o in meshes if o.uvs is not None)
    pb = prim_bounds(S)
    np.testing.assert_array_equal(packed.bounds, [pb[:, :3].min(0), pb[:, 3:].max(0)])


def test_bytes_a_triangle():
    packed = pack(m.Scene(materials={"default": m.Material()},
                          objects=[grid_mesh(40, np.random.default_rng(1))]))
    n = packed.n_prims
    assert n == 3200
    # 24 B vertices (0.5 a triangle) + 12 B indices + 14 B columns + 4 B bounded list
    assert packed.nbytes / n < 45
    assert packed.arrays[L.S_PRIM_KIND].dtype == np.int8
    assert packed.arrays[L.S_TRI].dtype == np.int32


def test_unused_vertices_may_be_anything_used_ones_must_be_finite():
    v = np.array([[0.0, 0, 0], [1, 0, 0], [0, 1, 0], [np.nan, 0, 0]])
    sc = m.Scene(materials={"default": m.Material()},
                 objects=[m.Mesh("mesh", vertices=v, faces=np.array([[0, 1, 2]]))])
    np.testing.assert_array_equal(pack(sc).bounds, [[0, 0, 0], [1, 1, 0]])
    sc.objects[0].faces = np.array([[0, 1, 3]])
    with pytest.raises(SceneError, match="non-finite"):
        pack(sc)
