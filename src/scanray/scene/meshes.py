"""Mesh files through trimesh, into :class:`~scanray.scene.model.Mesh` objects."""

from __future__ import annotations

from pathlib import Path

import numpy as np

from scanray.errors import SceneError
from scanray.scene import model as m

#: Refuse meshes beyond this many triangles: 50 M triangles is 3.6 GB of packed floats.
MAX_TRIANGLES = 50_000_000


def triangulate_faces(faces: list, n_vertices: int) -> np.ndarray:
    """Index lists (triangles or larger fans) to an (n, 3) int64 array, checked."""
    out = []
    for k, f in enumerate(faces):
        if len(f) < 3:
            raise ValueError(f"face {k} has {len(f)} indices, needs at least 3")
        for x in f:
            if isinstance(x, bool) or not isinstance(x, (int, np.integer)):
                raise ValueError(f"face {k}: expected integer indices, got {x!r}")
            if not 0 <= x < n_vertices:
                raise ValueError(f"face {k}: index {x} out of range 0..{n_vertices - 1}")
        for j in range(1, len(f) - 1):
            out.append((f[0], f[j], f[j + 1]))
    if not out:
        raise ValueError("no faces")
    return np.asarray(out, dtype=np.int64)


def load_mesh(path: Path, where: str | None = None) -> m.Mesh:
    """Read one mesh file (every geometry in it concatenated, in world units)."""
    import trimesh

    where = where or str(path)
    if not path.exists():
        raise SceneError(f"no such mesh file {str(path)!r}", where)
    try:
        loaded = trimesh.load(str(path), force="mesh", process=False)
    except Exception as e:  # trimesh raises many kinds; all mean "unreadable"
        raise SceneError(f"cannot read mesh {path.name}: {type(e).__name__}: {e}", where) from None
    if not isinstance(loaded, trimesh.Trimesh) or len(loaded.faces) == 0:
        raise SceneError(f"mesh {path.name} has no triangles", where)
    v = np.asarray(loaded.vertices, dtype=np.float64)
    f = np.asarray(loaded.faces, dtype=np.int64)
    if len(f) > MAX_TRIANGLES:
        raise SceneError(f"mesh {path.name} has {len(f)} triangles, limit {MAX_TRIANGLES}", where)
    if not np.isfinite(v).all():
        raise SceneError(f"mesh {path.name} has NaN or infinite vertex coordinates", where)
    if f.min() < 0 or f.max() >= len(v):
        raise SceneError(f"mesh {path.name} has face indices out of range", where)
    mesh = m.Mesh("mesh", vertices=v, faces=f, name=path.stem, file=str(path))
    try:
        mesh.closed = bool(loaded.is_watertight)
    except Exception:
        mesh.closed = False
    return mesh


def scene_for_mesh_file(path: Path, floor: bool = False, auto_light: bool = True) -> m.Scene:
    """A scene that frames one mesh file: camera on its bounds, a key light, a floor if asked."""
    mesh = load_mesh(path)
    lo, hi = mesh.vertices.min(axis=0), mesh.vertices.max(axis=0)
    centre = (lo + hi) / 2
    radius = float(np.linalg.norm(hi - lo)) / 2 or 1.0
    cam = m.Camera(fov=40.0)
    # look from the front (-z), a little above, far enough that the bounding sphere fits
    dist = radius / np.sin(np.radians(cam.fov) / 2) * 1.05
    eye = centre + np.array([0.0, 0.35, -1.0]) / np.linalg.norm([0.0, 0.35, -1.0]) * dist
    cam.position = tuple(map(float, eye))
    cam.look_at = tuple(map(float, centre))
    sc = m.Scene(camera=cam, source=str(path))
    sc.materials = {"default": m.Material(color=(0.8, 0.8, 0.8), ka=0.1, kd=0.8, ks=0.3,
                                          shininess=50.0)}
    sc.objects = [mesh]
    if auto_light:
        sc.lights = [m.Light(kind="point", position=tuple(map(float, centre + np.array(
            [-1.0, 2.0, -1.5]) * radius * 2)))]
    if floor:
        sc.materials["floor"] = m.Material(pattern="checker", color=(0.8, 0.8, 0.8),
                                           color2=(0.3, 0.3, 0.3), scale=radius / 2, kd=0.8)
        sc.objects.append(m.Plane("plane", material="floor", point=(0.0, float(lo[1]), 0.0)))
    return sc
