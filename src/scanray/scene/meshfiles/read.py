"""The suffix dispatch: one entry point, :func:`load_mesh_file`, for every mesh format."""

from __future__ import annotations

from pathlib import Path

import numpy as np

from scanray.errors import SceneError
from scanray.scene import model as m
from scanray.scene.meshfiles.base import MAX_TRIANGLES, MESH_SUFFIXES, MeshFile


def load_mesh_file(path: str | Path, where: str | None = None) -> MeshFile:
    """Read a mesh file by its suffix (:data:`MESH_SUFFIXES`); ``where`` prefixes messages."""
    path = Path(path)
    where = where or str(path)
    if where != str(path):
        where = f"{where} ({path})"
    if not path.is_file():
        raise SceneError(f"no such mesh file {str(path)!r}", where)
    suffix = path.suffix.lower()
    if suffix == ".obj":
        from scanray.scene.meshfiles.obj_mtl import load_obj

        mf = load_obj(path, where)
    elif suffix in (".gltf", ".glb"):
        from scanray.scene.meshfiles.gltf import load_gltf

        mf = load_gltf(path, where)
    elif suffix in MESH_SUFFIXES:
        from scanray.scene.meshfiles.trimesh_files import load_trimesh_file

        mf = load_trimesh_file(path, where)
    else:
        raise SceneError(f"unknown mesh format {suffix!r} (expected one of "
                         f"{', '.join(MESH_SUFFIXES)})", where)
    if mf.n_triangles > MAX_TRIANGLES:
        raise SceneError(f"{mf.n_triangles} triangles exceeds the limit of {MAX_TRIANGLES}",
                         where)
    return mf


def load_mesh(path: Path, where: str | None = None) -> m.Mesh:
    """Every mesh of a file concatenated into one Mesh (materials dropped; normals and uvs
    kept only where every part has them)."""
    mf = load_mesh_file(path, where)
    parts = mf.meshes
    if len(parts) == 1:
        out = parts[0]
    else:
        offs = np.cumsum([0] + [len(p.vertices) for p in parts[:-1]])
        out = m.Mesh("mesh", name=Path(path).stem,
                     vertices=np.concatenate([p.vertices for p in parts]),
                     faces=np.concatenate([p.faces + o for p, o in zip(parts, offs, strict=True)]))
        if all(p.normals is not None for p in parts):
            out.normals = np.concatenate([p.normals for p in parts])
        if all(p.uvs is not None for p in parts):
            out.uvs = np.concatenate([p.uvs for p in parts])
        out.smooth = any(p.smooth for p in parts)
    out.material = "default"
    out.file = str(path)
    return out
