"""Mesh files into :class:`~scanray.scene.model.Mesh` objects (docs/meshes.md).

One entry point, :func:`load_mesh_file`, reads OBJ (with its MTL), PLY, STL, OFF, glTF and GLB
into a :class:`MeshFile`: the triangle meshes (one per material), the materials they name,
and, from glTF, the cameras and lights the file defines. Geometry is read by trimesh except
for glTF, whose node graph, cameras and lights we need anyway (gltf.py).

trimesh is lenient (out-of-range PLY indices, a truncated OBJ line or a PLY header claiming
a billion vertices load without complaint), so every mesh passes :func:`checked_mesh` after
loading, and the formats whose header states a size are checked against the file's length
before anything is allocated. Problems raise :class:`SceneError` naming the file; things we
can do without (a missing MTL or texture, broken normals) warn with :class:`MeshWarning`.

Modules: ``base`` (MeshFile, checked_mesh, limits), ``read`` (the suffix dispatch),
``obj_mtl``, ``gltf``, ``trimesh_files`` (PLY/STL/OFF), ``framing`` (a scene around a mesh).
"""

from scanray.scene.meshfiles.base import (
    MAX_TRIANGLES,
    MESH_SUFFIXES,
    MeshFile,
    MeshWarning,
    add_file_materials,
    checked_mesh,
)
from scanray.scene.meshfiles.framing import scene_for_mesh_file
from scanray.scene.meshfiles.read import load_mesh, load_mesh_file

__all__ = ["MAX_TRIANGLES", "MESH_SUFFIXES", "MeshFile", "MeshWarning", "add_file_materials",
           "checked_mesh", "load_mesh", "load_mesh_file", "scene_for_mesh_file"]
