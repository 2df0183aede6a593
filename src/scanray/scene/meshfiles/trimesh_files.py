"""PLY, STL and OFF through trimesh, with the header checks trimesh does not make.

trimesh is lenient (a PLY header claiming a billion vertices loads without complaint), so
the formats whose header states a size are checked against the file's length before
anything is allocated.
"""

from __future__ import annotations

import re
import struct
from pathlib import Path

import numpy as np

from scanray.errors import SceneError
from scanray.scene.meshfiles.base import MeshFile, checked_mesh, warn, with_closed

_PLY_SIZES = {"char": 1, "uchar": 1, "int8": 1, "uint8": 1, "short": 2, "ushort": 2,
              "int16": 2, "uint16": 2, "int": 4, "uint": 4, "int32": 4, "uint32": 4,
              "float": 4, "float32": 4, "double": 8, "float64": 8}


def check_ply_header(path: Path, where: str) -> None:
    """Refuse a PLY whose header claims more elements than its bytes can hold.

    Minimum sizes: binary, every scalar property's size and every list's count field; ASCII,
    two characters (digit + separator) a value. A 200-byte file claiming 10^9 vertices fails
    here, before trimesh allocates for it.
    """
    size = path.stat().st_size
    with open(path, "rb") as fh:
        head = fh.read(65536)
    end = re.search(rb"end_header\r?\n", head)
    if not head.startswith(b"ply") or end is None:
        raise SceneError("not a PLY file, or its header is not terminated by end_header",
                         where)
    body = size - end.end()
    fmt, elements = None, []
    for k, raw in enumerate(head[:end.start()].decode("ascii", "replace").splitlines()):
        tok = raw.split()
        if not tok:
            continue
        if tok[0] == "format" and len(tok) >= 2:
            fmt = tok[1]
        elif tok[0] == "element":
            if len(tok) != 3 or not tok[2].isdigit():
                raise SceneError(f"PLY header line {k + 1}: expected 'element NAME COUNT', "
                                 f"got {raw.strip()!r}", where)
            elements.append([tok[1], int(tok[2]), 0])
        elif tok[0] == "property" and elements:
            if len(tok) >= 5 and tok[1] == "list":
                elements[-1][2] += _PLY_SIZES.get(tok[2], 1) if fmt != "ascii" else 2
            elif len(tok) >= 3:
                elements[-1][2] += _PLY_SIZES.get(tok[1], 1) if fmt != "ascii" else 2
    need = sum(count * per for _, count, per in elements)
    if fmt == "ascii":
        need -= 1  # the last value needs no separator
    if need > body:
        claims = ", ".join(f"{c} {n}" for n, c, _ in elements)
        raise SceneError(f"PLY header claims {claims}, which needs at least {need} bytes, "
                         f"but the file has {body} after its header (truncated or corrupt)",
                         where)


def check_stl_size(path: Path, where: str) -> None:
    """A binary STL is 84 + 50 n bytes for the n triangles its header states."""
    size = path.stat().st_size
    with open(path, "rb") as fh:
        head = fh.read(84)
    if size < 84:
        if head.lstrip().startswith(b"solid"):
            return  # a tiny ASCII STL; trimesh and checked_mesh judge it
        raise SceneError(f"STL file of {size} bytes is too short for a header", where)
    (n,) = struct.unpack("<I", head[80:84])
    if 84 + 50 * n == size:
        return
    if head.lstrip().startswith(b"solid"):
        return  # ASCII STL
    raise SceneError(f"binary STL header claims {n} triangles ({84 + 50 * n} bytes), but the "
                     f"file has {size} bytes (truncated or corrupt)", where)


def load_trimesh_file(path: Path, where: str) -> MeshFile:
    """PLY, STL, OFF: every geometry of the file, its scene-graph transform applied."""
    import trimesh

    suffix = path.suffix.lower()
    if suffix == ".ply":
        check_ply_header(path, where)
    elif suffix == ".stl":
        check_stl_size(path, where)
    try:
        loaded = trimesh.load(str(path), force="scene", process=False)
        if isinstance(loaded, trimesh.Scene):  # (world_from_geometry, geometry) per instance
            parts = [(loaded.graph[n][0], loaded.geometry[loaded.graph[n][1]])
                     for n in loaded.graph.nodes_geometry]
        else:
            parts = [(np.eye(4), loaded)]
    except Exception as e:  # trimesh raises many kinds; all mean "unreadable"
        raise SceneError(f"cannot read mesh: {type(e).__name__}: {e}", where) from None
    meshes = []
    for i, (xf, g) in enumerate(parts):
        if not isinstance(g, trimesh.Trimesh):
            warn(f"{where}: skipping {type(g).__name__} geometry {i} (not triangles)")
            continue
        # normals the file stored sit in trimesh's cache; asking for them otherwise computes
        normals = g.vertex_normals if "vertex_normals" in g._cache.cache else None
        if suffix == ".stl":
            g.merge_vertices()  # STL is a triangle soup: share corners, for closedness and
            normals = None  # for smooth normals (exact coincidence only; faces keep order)
        v = np.asarray(g.vertices, dtype=np.float64)
        if not np.allclose(xf, np.eye(4)):
            v = v @ xf[:3, :3].T + xf[:3, 3]
            if normals is not None:
                normals = normals @ np.linalg.inv(xf[:3, :3])
        name = path.stem if len(parts) == 1 else f"{path.stem}[{i}]"
        uv = getattr(g.visual, "uv", None)
        meshes.append(with_closed(checked_mesh(name, v, g.faces, normals, uv, where=where), g))
    if not meshes:
        raise SceneError("no triangles (empty, truncated or not a mesh file)", where)
    return MeshFile(path=path, meshes=meshes)
