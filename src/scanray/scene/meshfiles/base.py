"""What every mesh reader shares: :class:`MeshFile`, :func:`checked_mesh`, warnings, limits.

Problems raise :class:`SceneError` naming the file; things we can do without (a missing
MTL or texture, broken normals) warn with :class:`MeshWarning`.
"""

from __future__ import annotations

import warnings
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from scanray.errors import SceneError
from scanray.scene import model as m

#: Refuse meshes beyond this many triangles: 50 M triangles is 3.6 GB of packed floats.
MAX_TRIANGLES = 50_000_000
#: Formats read here (lower-case suffixes).
MESH_SUFFIXES = (".obj", ".ply", ".stl", ".off", ".gltf", ".glb")


class MeshWarning(UserWarning):
    """Something in a mesh file was skipped or replaced by a default; the render goes on."""


def warn(msg: str) -> None:
    warnings.warn(msg, MeshWarning, stacklevel=3)


@dataclass
class MeshFile:
    """What one mesh file holds, in world units (node transforms applied).

    ``meshes[i].material`` is a key of ``materials`` (names local to the file) or
    ``"default"`` where the file gives none.
    """

    path: Path
    meshes: list[m.Mesh]
    materials: dict[str, m.Material] = field(default_factory=dict)
    cameras: list[m.Camera] = field(default_factory=list)
    lights: list[m.Light] = field(default_factory=list)

    def bounds(self) -> np.ndarray:
        """(2, 3) float64 min and max corner over every mesh."""
        lo = np.min([x.vertices.min(axis=0) for x in self.meshes], axis=0)
        hi = np.max([x.vertices.max(axis=0) for x in self.meshes], axis=0)
        return np.array([lo, hi])

    @property
    def n_triangles(self) -> int:
        return int(sum(len(x.faces) for x in self.meshes))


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


def checked_mesh(name: str, vertices, faces, normals=None, uvs=None, *, where: str,
                 material: str = "default") -> m.Mesh:
    """Validate loaded arrays and build a Mesh; raises SceneError, warns for droppable parts.

    vertices : (nv, 3) finite floats; faces : (nf, 3) ints in 0..nv-1, nf >= 1;
    normals : (nv, 3) or None, dropped (smooth normals computed instead) if not finite or
    zero; uvs : (nv, 2) or None, dropped if not finite.
    """
    v = np.asarray(vertices)
    f = np.asarray(faces)
    if v.ndim != 2 or v.shape[1] != 3:
        raise SceneError(f"{name}: vertices must be (n, 3), got shape {v.shape} "
                         "(truncated or malformed file?)", where)
    if f.size == 0:
        raise SceneError(f"{name}: no triangles", where)
    if f.ndim != 2 or f.shape[1] != 3 or not np.issubdtype(f.dtype, np.integer):
        raise SceneError(f"{name}: faces must be (n, 3) integers, got {f.dtype} {f.shape}",
                         where)
    if len(f) > MAX_TRIANGLES:
        raise SceneError(f"{name}: {len(f)} triangles exceeds the limit of {MAX_TRIANGLES}",
                         where)
    v = np.ascontiguousarray(v, dtype=np.float64)
    if not np.isfinite(v).all():
        bad = int(np.flatnonzero(~np.isfinite(v).all(axis=1))[0])
        raise SceneError(f"{name}: vertex {bad} has a NaN or infinite coordinate", where)
    f = np.ascontiguousarray(f, dtype=np.int64)
    if f.min() < 0 or f.max() >= len(v):
        bad = int(f.max() if f.max() >= len(v) else f.min())
        raise SceneError(f"{name}: face index {bad} out of range 0..{len(v) - 1}", where)
    mesh = m.Mesh("mesh", material=material, name=name, vertices=v, faces=f)
    if normals is not None:
        n = np.asarray(normals, dtype=np.float64)
        ln = np.linalg.norm(n, axis=-1) if n.shape == v.shape else None
        if ln is None or not np.isfinite(n).all() or (ln[np.unique(f)] < 1e-12).any():
            warn(f"{where}: {name}: vertex normals are malformed (wrong count, NaN or zero); "
                 "computing smooth normals instead")
            mesh.smooth = True
        else:
            mesh.normals = n / ln[:, None].clip(1e-300)
    if uvs is not None:
        uv = np.asarray(uvs, dtype=np.float64)
        if uv.shape != (len(v), 2) or not np.isfinite(uv).all():
            warn(f"{where}: {name}: texture coordinates are malformed; ignoring them")
        else:
            mesh.uvs = np.ascontiguousarray(uv)
    return mesh


def with_closed(mesh: m.Mesh, tm) -> m.Mesh:
    """Mark watertight meshes closed (primary rays may cull their back faces)."""
    try:
        mesh.closed = bool(tm.is_watertight)
    except Exception:  # trimesh's edge bookkeeping can fail on odd topology: stay safe
        mesh.closed = False
    return mesh


def add_file_materials(mf: MeshFile, materials: dict[str, m.Material],
                       prefix: str) -> dict[str, str]:
    """Add the file's materials to a scene's table as ``prefix/name``; returns the renaming.

    A name already taken by a different material gets a ``#2``, ``#3`` ... suffix, so a
    scene's own materials are never replaced.
    """
    rename = {"default": "default"}
    for name, mt in mf.materials.items():
        key = f"{prefix}/{name}"
        k = 2
        while key in materials and materials[key] != mt:
            key = f"{prefix}/{name}#{k}"
            k += 1
        materials[key] = mt
        rename[name] = key
    return rename
