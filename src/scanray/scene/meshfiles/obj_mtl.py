"""Wavefront OBJ with its MTL materials, mapped onto the Whitted material (docs/meshes.md).

trimesh reads the geometry (one mesh per ``usemtl`` material, uv seams split); it keeps only
Ka/Kd/Ks/Ns and map_Kd of the MTL, so the MTL is read here as well, for Ni, d/Tr, Tf and
illum. Before trimesh sees the file, :func:`scan_obj` checks every face index (trimesh turns
``f 0 1 2`` or an index past the end into silent garbage or an IndexError).

References: the MTL format (Wavefront "Advanced Visualizer" manual, Appendix B1), in
particular the illumination models 0-10 of ``illum``.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from scanray.errors import SceneError
from scanray.scene import model as m
from scanray.scene.meshfiles.base import MeshFile, checked_mesh, warn, with_closed

#: illum models whose reflection is ray traced (3: reflection; 4, 6, 7: glass; 5: Fresnel).
ILLUM_REFLECT = (3, 4, 5, 6, 7)
#: illum models that refract (4: glass; 6, 7: refraction; 9: glass without ray tracing).
ILLUM_REFRACT = (4, 6, 7, 9)
#: Shininess range of a material (MTL Ns is 0..1000; an exponent below 1 lights the whole
#: hemisphere with the highlight).
NS_RANGE = (1.0, 1000.0)
#: Index of refraction when a refracting illum gives no usable Ni (ordinary glass).
GLASS_IOR = 1.5
#: Transmission of a refracting illum with neither Tf nor d below 1 (mostly clear glass).
GLASS_KT = 0.9


@dataclass
class ObjScan:
    """What a quick pass over the OBJ text found."""

    n_v: int = 0
    n_vt: int = 0
    n_vn: int = 0
    n_f: int = 0
    mtllibs: list[str] = field(default_factory=list)
    usemtl: list[str] = field(default_factory=list)


def scan_obj(path: Path, where: str) -> ObjScan:
    """Check each ``v`` has 3 coordinates and each face index is non-zero and in range.

    OBJ indices are 1-based, negative ones count back from the latest element; both must
    name an element defined *before* the face (the OBJ specification).
    """
    s = ObjScan()
    try:
        text = path.read_bytes().decode("utf-8", "replace")
    except OSError as e:
        raise SceneError(f"cannot read: {e}", where) from None
    counts = [0, 0, 0]
    for ln, line in enumerate(text.splitlines(), 1):
        if not line or line[0] not in "vfmu":
            continue
        tok = line.split()
        if not tok:
            continue
        key = tok[0]
        if key == "v":
            if len(tok) < 4:
                raise SceneError(f"line {ln}: a vertex needs 3 coordinates, got "
                                 f"{line.strip()!r}", where)
            counts[0] += 1
        elif key == "vt":
            counts[1] += 1
        elif key == "vn":
            counts[2] += 1
        elif key == "f":
            if len(tok) < 4:
                raise SceneError(f"line {ln}: a face needs at least 3 vertices, got "
                                 f"{line.strip()!r}", where)
            for t in tok[1:]:
                for slot, part in enumerate(t.split("/")[:3]):
                    if not part:
                        continue
                    try:
                        i = int(part)
                    except ValueError:
                        raise SceneError(f"line {ln}: bad face index {t!r}", where) from None
                    n = counts[slot]
                    if i == 0 or i > n or i < -n:
                        what = ("vertex", "texture coordinate", "normal")[slot]
                        raise SceneError(f"line {ln}: {what} index {i} out of range "
                                         f"({n} defined so far; indices start at 1)", where)
            s.n_f += 1
        elif key == "mtllib" and len(tok) > 1:
            s.mtllibs.append(line.split(None, 1)[1].strip())
        elif key == "usemtl" and len(tok) > 1:
            s.usemtl.append(line.split(None, 1)[1].strip())
    s.n_v, s.n_vt, s.n_vn = counts
    return s


def _floats(tok: list[str], n: int, where: str, ln: int) -> list[float]:
    try:
        vals = [float(x) for x in tok[1:1 + n]]
    except ValueError:
        vals = []
    if len(vals) == 1 and n == 3:
        vals = vals * 3  # "Kd 0.5" is grey
    if len(vals) != n or not all(np.isfinite(vals)):
        raise SceneError(f"line {ln}: {tok[0]} expects {n} numbers, got {' '.join(tok[1:])!r}",
                         where)
    return vals


#: Options of a map_ statement and how many arguments each takes (MTL spec).
_MAP_OPTS = {"-blendu": 1, "-blendv": 1, "-cc": 1, "-clamp": 1, "-mm": 2, "-o": 3, "-s": 3,
             "-t": 3, "-texres": 1, "-bm": 1, "-boost": 1, "-imfchan": 1, "-type": 1}


def _map_file(tok: list[str]) -> tuple[str, dict]:
    """The file name of a ``map_Kd [options] file`` line (names may hold spaces)."""
    opts, i = {}, 1
    while i < len(tok) and tok[i] in _MAP_OPTS:
        name, k = tok[i], 1
        args = []
        while k <= _MAP_OPTS[name] and i + k < len(tok) - 1:
            try:
                float(tok[i + k])
            except ValueError:
                if tok[i + k] not in ("on", "off") or args:
                    break
            args.append(tok[i + k])
            k += 1
        opts[name] = args
        i += k
    return " ".join(tok[i:]), opts


def parse_mtl(path: Path, where: str) -> dict[str, dict]:
    """Read an MTL file into ``{material name: {lower-case key: value}}``."""
    try:
        text = path.read_bytes().decode("utf-8", "replace")
    except OSError as e:
        raise SceneError(f"cannot read: {e}", where) from None
    out: dict[str, dict] = {}
    cur = None
    for ln, line in enumerate(text.splitlines(), 1):
        tok = line.split()
        if not tok or tok[0].startswith("#"):
            continue
        key = tok[0].lower()
        if key == "newmtl":
            cur = out.setdefault(line.split(None, 1)[1].strip() if len(tok) > 1 else "", {})
            continue
        if cur is None:
            continue
        if key in ("ka", "kd", "ks", "tf"):
            if len(tok) > 1 and tok[1] in ("spectral", "xyz"):
                warn(f"{where}: line {ln}: {tok[0]} {tok[1]} is not supported; ignored")
                continue
            cur[key] = _floats(tok, 3, where, ln)
        elif key in ("ns", "ni", "d", "tr"):
            if key == "d" and len(tok) > 1 and tok[1] == "-halo":
                tok = tok[1:]
            cur[key] = _floats(tok, 1, where, ln)[0]
        elif key == "illum":
            try:
                cur[key] = int(tok[1])
            except (IndexError, ValueError):
                raise SceneError(f"line {ln}: illum expects an integer 0..10", where) from None
        elif key == "map_kd" and len(tok) > 1:
            cur["map_kd"], cur["map_kd_opts"] = _map_file(tok)
    return out


def _resolve(name: str, base: Path) -> Path | None:
    """A texture path as written, relative to the MTL, or its bare file name beside it
    (exporters write absolute paths of the machine they ran on, often with backslashes)."""
    name = name.replace("\\", "/")
    for p in (base / name, base / Path(name).name):
        if p.is_file():
            return p
    return None


def material_from_mtl(rec: dict, base: Path, where: str, name: str) -> m.Material:
    """Map one MTL record onto the Whitted material (table in docs/meshes.md)."""
    kd_rgb = np.clip(rec.get("kd", [0.8, 0.8, 0.8]), 0.0, None)
    ks = float(np.clip(np.mean(rec.get("ks", [0.0, 0.0, 0.0])), 0.0, 1.0))
    ka_rgb = rec.get("ka")
    illum = rec.get("illum", 2)
    mt = m.Material(color=tuple(float(x) for x in kd_rgb), kd=1.0, ks=0.0)
    # Ka = (1, 1, 1) is what several exporters write for "unset": it would light the surface
    # fully without any light, so it reads as the default.
    if ka_rgb is not None and not np.allclose(ka_rgb, 1.0):
        mt.ka = float(np.clip(np.mean(ka_rgb), 0.0, 1.0))
    mt.shininess = float(np.clip(rec.get("ns", 32.0), *NS_RANGE))
    if illum == 0:  # colour only: constant Kd (ka = 1 under white ambient)
        mt.ka, mt.kd = 1.0, 0.0
    elif illum >= 2:
        mt.ks = ks
    if illum in ILLUM_REFLECT:
        mt.kr = ks
    # dissolve: d is opacity, Tr (some exporters) its complement
    d = rec["d"] if "d" in rec else (1.0 - rec["tr"] if "tr" in rec else 1.0)
    d = float(np.clip(d, 0.0, 1.0))
    ni = rec.get("ni", 0.0)
    if illum in ILLUM_REFRACT:
        if "tf" in rec:
            mt.kt = float(np.clip(np.mean(rec["tf"]), 0.0, 1.0))
        else:
            mt.kt = 1.0 - d if d < 1.0 else GLASS_KT
        mt.ior = float(ni) if 0.0 < ni <= 10.0 else GLASS_IOR
        if not 0.0 < ni <= 10.0:
            warn(f"{where}: material {name!r}: illum {illum} refracts but Ni "
                 f"{ni if 'ni' in rec else '(absent)'} is unusable; using {GLASS_IOR}")
    elif d < 1.0:  # see-through without bending (a dissolve, not glass)
        mt.kt, mt.ior = 1.0 - d, 1.0
    if illum == 9:
        mt.kr = 0.0
    mt.kd *= 1.0 - mt.kt
    if "map_kd" in rec:
        p = _resolve(rec["map_kd"], base)
        if p is None:
            warn(f"{where}: material {name!r}: texture {rec['map_kd']!r} not found; "
                 "using its Kd colour alone")
        else:
            mt.pattern, mt.texture = "texture", str(p.resolve())
            if rec.get("map_kd_opts", {}).get("-clamp") == ["on"]:
                mt.wrap = "clamp"
    return mt


def load_obj(path: Path, where: str) -> MeshFile:
    """An OBJ file: one Mesh per material used, materials from its MTL libraries."""
    import trimesh

    scan = scan_obj(path, where)
    if scan.n_f == 0:
        raise SceneError("no faces (empty, truncated or not an OBJ file)", where)
    records: dict[str, dict] = {}
    libs: dict[str, Path] = {}
    for lib in scan.mtllibs:
        p = _resolve(lib, path.parent)
        if p is None:
            warn(f"{where}: material library {lib!r} not found; its materials use the "
                 "default material")
            continue
        for name, rec in parse_mtl(p, f"{where}: {p.name}").items():
            records[name] = rec
            libs[name] = p
    for name in dict.fromkeys(scan.usemtl):
        if name not in records and libs:
            warn(f"{where}: material {name!r} is not defined in "
                 f"{', '.join(sorted({p.name for p in libs.values()}))}; using the default")
    materials = {n: material_from_mtl(r, libs[n].parent, f"{where}: {libs[n].name}", n)
                 for n, r in records.items()}
    try:
        loaded = trimesh.load(str(path), force="scene", process=False, group_material=True,
                              skip_materials=not records)
    except Exception as e:  # trimesh raises many kinds; all mean "unreadable"
        raise SceneError(f"cannot read mesh: {type(e).__name__}: {e}", where) from None
    meshes = []
    for g in loaded.geometry.values():
        if not isinstance(g, trimesh.Trimesh) or len(g.faces) == 0:
            continue
        mat_name = getattr(getattr(g.visual, "material", None), "name", None)
        mat = mat_name if mat_name in materials else "default"
        normals = g.vertex_normals if scan.n_vn and "vertex_normals" in g._cache.cache else None
        uv = getattr(g.visual, "uv", None) if mat != "default" and \
            materials[mat].pattern == "texture" else None
        if uv is not None and len(uv) != len(g.vertices):
            uv = None
        if mat != "default" and materials[mat].pattern == "texture" and uv is None:
            warn(f"{where}: material {mat!r} has a texture but the faces using it have no "
                 "texture coordinates; the texture shows one texel")
        name = path.stem if mat == "default" else f"{path.stem}:{mat}"
        mesh = checked_mesh(name, g.vertices, g.faces, normals, uv, where=where, material=mat)
        meshes.append(with_closed(mesh, g))
    if not meshes:
        raise SceneError("no triangles (empty, truncated or not an OBJ file)", where)
    first_use = {name: k for k, name in enumerate(dict.fromkeys(scan.usemtl))}
    meshes.sort(key=lambda x: first_use.get(x.material, -1))  # file order, not trimesh's
    used = {x.material for x in meshes}
    return MeshFile(path=path, meshes=meshes,
                    materials={k: v for k, v in materials.items() if k in used})
