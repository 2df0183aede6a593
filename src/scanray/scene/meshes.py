"""Mesh files into :class:`~scanray.scene.model.Mesh` objects (docs/meshes.md).

One entry point, :func:`load_mesh_file`, reads OBJ (with its MTL), PLY, STL, OFF, glTF and GLB
into a :class:`MeshFile`: the triangle meshes (one per material), the materials they name,
and, from glTF, the cameras and lights the file defines. Geometry is read by trimesh except
for glTF, whose node graph, cameras and lights we need anyway (scene/gltf.py).

trimesh is lenient (out-of-range PLY indices, a truncated OBJ line or a PLY header claiming
a billion vertices load without complaint), so every mesh passes :func:`checked_mesh` after
loading, and the formats whose header states a size are checked against the file's length
before anything is allocated. Problems raise :class:`SceneError` naming the file; things we
can do without (a missing MTL or texture, broken normals) warn with :class:`MeshWarning`.
"""

from __future__ import annotations

import re
import struct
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


# ---------------------------------------------------------------- header checks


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


# ---------------------------------------------------------------- loaders


def _trimesh_file(path: Path, where: str) -> MeshFile:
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
        meshes.append(_with_closed(checked_mesh(name, v, g.faces, normals, uv, where=where), g))
    if not meshes:
        raise SceneError("no triangles (empty, truncated or not a mesh file)", where)
    return MeshFile(path=path, meshes=meshes)


def _with_closed(mesh: m.Mesh, tm) -> m.Mesh:
    """Mark watertight meshes closed (primary rays may cull their back faces)."""
    try:
        mesh.closed = bool(tm.is_watertight)
    except Exception:  # trimesh's edge bookkeeping can fail on odd topology: stay safe
        mesh.closed = False
    return mesh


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
        from scanray.scene.obj_mtl import load_obj

        mf = load_obj(path, where)
    elif suffix in (".gltf", ".glb"):
        from scanray.scene.gltf import load_gltf

        mf = load_gltf(path, where)
    elif suffix in MESH_SUFFIXES:
        mf = _trimesh_file(path, where)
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


def scene_for_mesh_file(path: str | Path, floor: bool = False,
                        auto_light: bool | None = None) -> m.Scene:
    """A scene that shows one mesh file (see :func:`scanray.scene.framing.scene_for_mesh_file`)."""
    from scanray.scene.framing import scene_for_mesh_file as frame

    return frame(path, floor=floor, auto_light=auto_light)
