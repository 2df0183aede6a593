"""No example scene rests a face on a plane exactly (or within a hair above it): such faces
are hit in an order set by rounding, and the floor around them speckles at any sample
count (examples/showcase.toml's glass block and teapot sank 5 mm into the floor for this).
A face sunk below the plane, or crossing it, is hidden or cuts it cleanly and passes."""

from __future__ import annotations

import warnings
from pathlib import Path

import numpy as np
import pytest

from scanray.scene import layout as L
from scanray.scene.load import load_scene
from scanray.scene.pack import pack

EXAMPLES = sorted((Path(__file__).resolve().parents[2] / "examples").glob("*.toml"))
#: "resting on the plane": every corner within this share of the scene's size above it
NEAR_REL = 1e-3
#: and the face's normal this close to the plane's (cos of the angle between them)
PARALLEL_COS = 0.999


def resting_faces(S: tuple, size: float) -> list[tuple[int, int]]:
    """(plane row, triangle row) of every triangle that rests on a plane of ``S``."""
    tri = S[L.S_TRI]
    corners = (S[L.S_VERTS][tri] if hasattr(L, "S_VERTS") and tri.shape[1] == 3
               else tri.reshape(-1, 3, 3))
    boxes = S[L.S_BOX]
    if len(boxes):  # an axis-aligned box: one triangle in each of its six faces
        faces = []
        for axis in range(3):
            u, v = (axis + 1) % 3, (axis + 2) % 3
            for side in (0, 3):
                c = np.repeat(boxes[:, None, :3], 3, axis=1)
                c[:, :, axis] = boxes[:, None, axis + side]
                c[:, 1, u] = boxes[:, 3 + u]
                c[:, 2, v] = boxes[:, 3 + v]
                faces.append(c)
        corners = np.concatenate([corners, *faces])
    n = np.cross(corners[:, 1] - corners[:, 0], corners[:, 2] - corners[:, 0])
    ln = np.linalg.norm(n, axis=1)
    out = []
    for k, row in enumerate(S[L.S_PLN]):
        p, N = row[:3], row[3:]
        d = (corners - p) @ N
        ok = ln > 0
        cos = np.abs(n[ok] @ N) / ln[ok]
        near = (d[ok] >= -1e-9 * size).all(axis=1) & (d[ok] <= NEAR_REL * size).all(axis=1)
        out += [(k, int(t)) for t in np.flatnonzero(ok)[near & (cos > PARALLEL_COS)]]
    return out


@pytest.mark.parametrize("path", EXAMPLES, ids=lambda p: p.stem)
def test_no_face_rests_exactly_on_a_plane(path):
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        packed = pack(load_scene(path))
    size = float(np.ptp(packed.bounds, axis=0).max())
    assert resting_faces(packed.arrays, size) == []


def test_the_check_finds_a_box_on_the_floor():
    sc = load_scene({"objects": [{"kind": "plane"}, {"kind": "box", "min": [0, 0, 0],
                                                     "max": [1, 1, 1]},
                                 {"kind": "box", "min": [2, -0.01, 0], "max": [3, 1, 1],
                                  "transform": {"rotate": [0, 20, 0]}}]})
    found = resting_faces(pack(sc).arrays, 3.0)
    assert len(found) == 1  # the first box's bottom face; the sunk, turned one passes
