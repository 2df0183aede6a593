"""What a scene is made of (``scanray info``): objects and primitives by kind, bounds,
materials, lights, the packed arrays' size, and every accelerator built over it with its
build time, size and memory (each accelerator's own ``describe(A) -> dict``)."""

from __future__ import annotations

import time
from collections import Counter

import numpy as np

from scanray import accel
from scanray.scene import layout as L

#: A first build shorter than this is timed again warm (without loading compiled kernels).
REBUILD_UNDER_S = 2.0


def _materials(packed) -> list[dict]:
    M = packed.arrays[L.S_MAT]
    used = np.bincount(packed.arrays[L.S_PRIM_MAT], minlength=len(M)) if len(M) else []
    pattern = {L.PATTERN_SOLID: "solid", L.PATTERN_CHECKER: "checker",
               L.PATTERN_TEXTURE: "texture"}
    out = []
    for i, name in enumerate(packed.material_names):
        row = M[i]
        out.append({"name": name, "pattern": pattern.get(int(row[L.MAT_PATTERN]), "?"),
                    "color": [float(c) for c in row[L.MAT_COLOR:L.MAT_COLOR + 3]],
                    "ka": float(row[L.MAT_KA]), "kd": float(row[L.MAT_KD]),
                    "ks": float(row[L.MAT_KS]), "shininess": float(row[L.MAT_SHININESS]),
                    "kr": float(row[L.MAT_KR]), "kt": float(row[L.MAT_KT]),
                    "ior": float(row[L.MAT_IOR]), "primitives": int(used[i])})
    return out


def _lights(packed) -> list[dict]:
    out = []
    for row in packed.arrays[L.S_LIGHTS]:
        point = int(row[L.LIGHT_KIND]) == L.LIGHT_POINT
        d = {"kind": "point" if point else "directional",
             "color": [float(c) for c in row[L.LIGHT_COLOR:L.LIGHT_COLOR + 3]]}
        if point:
            d["position"] = [float(c) for c in row[L.LIGHT_POS:L.LIGHT_POS + 3]]
            d["falloff"] = "inverse_square" if row[L.LIGHT_FALLOFF] > 0 else "none"
        else:
            d["direction"] = [float(c) for c in row[L.LIGHT_DIR:L.LIGHT_DIR + 3]]
        out.append(d)
    return out


def describe_accel(packed, kind: str, **options) -> dict:
    """Build accelerator ``kind`` over ``packed`` and describe it: its module's
    ``describe(A)`` (if it has one) plus build times and memory measured here."""
    from scanray.accel import traverse

    t0 = time.perf_counter()
    A = traverse.build(packed, kind, **options)
    first = time.perf_counter() - t0
    warm = None
    if first < REBUILD_UNDER_S:  # the first build also loads (or compiles) its kernels
        t0 = time.perf_counter()
        A = traverse.build(packed, kind, **options)
        warm = time.perf_counter() - t0
    d: dict = {"kind": kind}
    mod = accel.module(kind)
    describe = getattr(mod, "describe", None)
    if describe is None:
        d["note"] = "no describe() for this accelerator"
    else:
        try:
            d.update(describe(A))
        except Exception as e:  # noqa: BLE001 - one module's bug must not hide the others
            d["note"] = f"describe() failed: {type(e).__name__}: {e}"
    d["kind"] = kind
    d.setdefault("memory_bytes", int(sum(np.asarray(a).nbytes for a in A[1:])))
    d["first_build_seconds"] = first
    d["build_seconds"] = warm if warm is not None else first
    return d


def scene_info(scene, accels=accel.NAMES, accel_options: dict | None = None) -> dict:
    """Everything ``scanray info`` prints, as JSON-ready data."""
    from scanray.scene.pack import pack

    t0 = time.perf_counter()
    packed = pack(scene)
    pack_s = time.perf_counter() - t0
    S = packed.arrays
    kinds = S[L.S_PRIM_KIND]
    prims = {L.KIND_NAMES[k]: int(n) for k, n in enumerate(np.bincount(kinds,
                                                                        minlength=len(L.KIND_NAMES)))
             if n}
    cam = scene.camera
    info = {
        "source": scene.source,
        "camera": {"position": list(map(float, cam.position)),
                   "look_at": list(map(float, cam.look_at)), "fov": float(cam.fov),
                   "width": cam.width, "height": cam.height},
        "render": {"max_depth": scene.render.max_depth, "spp": scene.render.spp,
                   "aa": scene.render.aa},
        "objects": dict(Counter(type(o).__name__.lower() for o in scene.objects)),
        "object_count": len(scene.objects),
        "primitives": prims,
        "primitive_count": int(len(kinds)),
        "unbounded_primitives": int(len(S[L.S_UNBOUNDED])),
        "bounds": {"min": [float(c) for c in packed.bounds[0]],
                   "max": [float(c) for c in packed.bounds[1]]},
        "materials": _materials(packed),
        "lights": _lights(packed),
        "packed_bytes": packed.nbytes,
        "packed_arrays": {name: int(S[i].nbytes) for i, name in _S_NAMES.items()
                          if S[i].nbytes},
        "pack_seconds": pack_s,
        "accelerators": [describe_accel(packed, k, **(accel_options or {})) for k in accels],
    }
    # what a primitive costs in memory, the packed scene alone and with each accelerator
    n = max(1, info["primitive_count"])
    info["bytes_per_primitive"] = packed.nbytes / n
    for a in info["accelerators"]:
        a["bytes_per_primitive"] = (packed.nbytes + a["memory_bytes"]) / n
    return info


_S_NAMES = {v: k[2:].lower() for k, v in vars(L).items()
            if k.startswith("S_") and k != "S_N" and isinstance(v, int)}


def _bytes(n: int) -> str:
    for unit in ("B", "KiB", "MiB", "GiB"):
        if n < 1024 or unit == "GiB":
            return f"{n:.0f} {unit}" if unit == "B" else f"{n:.1f} {unit}"
        n /= 1024
    return str(n)


def _vec(v) -> str:
    return "(" + ", ".join(f"{c:.4g}" for c in v) + ")"


def _size_words(d: dict) -> str:
    """The accelerator's own size figures in a few words."""
    keys = ("nodes", "leaves", "depth", "cells", "resolution", "empty_cells", "references",
            "bounding_spheres", "spheres_tested_directly", "empty_leaves", "max_leaf_size",
            "max_prims_in_cell", "max_prims_in_leaf")
    parts = [f"{k.replace('_', ' ')} {d[k]}" for k in keys if k in d]
    return ", ".join(parts)


def format_info(info: dict) -> str:
    """``scanray info`` as text."""
    c = info["camera"]
    out = [f"scene {info['source']}",
           f"  camera {_vec(c['position'])} -> {_vec(c['look_at'])}, fov {c['fov']:g}, "
           f"{c['width']}x{c['height']}; max depth {info['render']['max_depth']}, "
           f"spp {info['render']['spp']} ({info['render']['aa']})",
           f"  objects {info['object_count']}: "
           + ", ".join(f"{n} {k}" for k, n in info["objects"].items()),
           f"  primitives {info['primitive_count']}: "
           + ", ".join(f"{n} {k}" for k, n in info["primitives"].items())
           + (f" ({info['unbounded_primitives']} unbounded, outside every hierarchy)"
              if info["unbounded_primitives"] else ""),
           f"  bounds {_vec(info['bounds']['min'])} .. {_vec(info['bounds']['max'])} "
           "(bounded primitives)",
           f"  packed scene {_bytes(info['packed_bytes'])} in memory "
           f"({info['bytes_per_primitive']:.1f} B a primitive): "
           + ", ".join(f"{k} {_bytes(v)}" for k, v in
                       sorted(info["packed_arrays"].items(), key=lambda kv: -kv[1])[:4]),
           f"materials {len(info['materials'])}:"]
    for m in info["materials"]:
        extra = [f"{k} {m[k]:g}" for k in ("ks", "kr", "kt") if m[k]]
        if m["kt"]:
            extra.append(f"ior {m['ior']:g}")
        out.append(f"  {m['name']!r:>16}: {m['pattern']} {_vec(m['color'])}, ka {m['ka']:g}, "
                   f"kd {m['kd']:g}" + "".join(", " + e for e in extra)
                   + f"; {m['primitives']} primitives")
    out.append(f"lights {len(info['lights'])}:")
    for i, li in enumerate(info["lights"]):
        where = (f"at {_vec(li['position'])}" if li["kind"] == "point"
                 else f"towards {_vec(li['direction'])}")
        out.append(f"  {i}: {li['kind']} {where}, colour {_vec(li['color'])}")
    out.append("accelerators (build: warm, first call including kernel load in brackets):")
    for a in info["accelerators"]:
        line = (f"  {a['kind']:>8}: build {a['build_seconds'] * 1e3:8.2f} ms "
                f"({a['first_build_seconds'] * 1e3:.0f} ms), memory {_bytes(a['memory_bytes'])}"
                f" ({a['bytes_per_primitive']:.1f} B a primitive with the scene)")
        words = _size_words(a)
        if words:
            line += f"; {words}"
        if a.get("note"):
            line += f" [{a['note']}]"
        out.append(line)
    return "\n".join(out)
