"""Point files for ``kind = "spheres"``: sphere centres (and radii) from a ``.npy`` array or
a ``.ply`` point cloud, sized against the file before anything is allocated."""

from __future__ import annotations

from pathlib import Path

import numpy as np

from scanray.errors import SceneError

POINT_SUFFIXES = (".npy", ".ply")


def read_points(path: Path, where: str) -> tuple[np.ndarray, np.ndarray | None]:
    """``(centers, radii)``: (n, 3) and (n,) or None, as the file stores them (validated by
    the caller). A ``.npy`` holds an (n, 3) or (n, 4) array (x, y, z[, radius]); a ``.ply``
    the vertices of its ``vertex`` element, with a ``radius`` property if it has one."""
    if not path.is_file():
        raise SceneError(f"no such point file {str(path)!r}", where)
    suffix = path.suffix.lower()
    if suffix == ".npy":
        return _npy(path, where)
    if suffix == ".ply":
        return _ply(path, where)
    raise SceneError(f"unknown point file format {suffix!r} (expected "
                     f"{' or '.join(POINT_SUFFIXES)})", where)


def _npy(path: Path, where: str) -> tuple[np.ndarray, np.ndarray | None]:
    # a memory map checks the header's shape against the file's size before reading
    try:
        a = np.load(path, mmap_mode="r", allow_pickle=False)
    except (ValueError, OSError, EOFError) as e:
        raise SceneError(f"cannot read .npy: {e}", where) from None
    if not isinstance(a, np.ndarray) or a.ndim != 2 or a.shape[1] not in (3, 4) \
            or a.dtype.kind not in "iuf":
        raise SceneError(f"expected an (n, 3) or (n, 4) array of numbers, got "
                         f"{getattr(a, 'dtype', type(a).__name__)} {getattr(a, 'shape', '')}",
                         where)
    a = np.array(a, dtype=np.float64)
    return a[:, :3], (a[:, 3].copy() if a.shape[1] == 4 else None)


def _ply(path: Path, where: str) -> tuple[np.ndarray, np.ndarray | None]:
    import trimesh

    from scanray.scene.meshfiles.trimesh_files import check_ply_header

    check_ply_header(path, where)
    try:
        loaded = trimesh.load(str(path), process=False)
        v = np.asarray(loaded.vertices, dtype=np.float64)
        raw = loaded.metadata.get("_ply_raw", {}).get("vertex", {}).get("data", {})
        r = raw.get("radius") if isinstance(raw, dict) else None
    except Exception as e:  # trimesh raises many kinds; all mean "unreadable"
        raise SceneError(f"cannot read point cloud: {type(e).__name__}: {e}", where) from None
    radii = None if r is None else np.asarray(r, dtype=np.float64).reshape(-1)
    if v.ndim != 2 or v.shape[1] != 3 or (radii is not None and len(radii) != len(v)):
        raise SceneError(f"expected (n, 3) vertices, got shape {v.shape}", where)
    return v, radii
