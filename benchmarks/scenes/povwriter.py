"""A scanray scene as POV-Ray 3.7 scene language: the ``.pov`` twin of a benchmark scene.

The twin is written from the packed scene (every transform applied, meshes as triangles with
scanray's own shading normals), so both renderers see the same numbers. The conversions:

* Handedness. POV-Ray's world is left-handed, scanray's right-handed (the camera's right
  vector is forward x up). Mirroring x (x -> -x) in every point and normal turns one into the
  other: the twin's image equals scanray's, pixel for pixel.
* Camera. scanray's ``fov`` is vertical; POV-Ray's ``angle`` is horizontal:
  ``angle = 2 atan(tan(fov / 2) W / H)``, with ``right x*W/H up y`` and ``sky`` = up.
* Checker. scanray colours ``color`` where floor(x/s)+floor(y/s)+floor(z/s) is even, as does
  POV-Ray's ``checker A B`` (A on even). Mirroring x flips the parity of floor(x/s), so the
  twin lists the two colours swapped.
* Shading. Whitted's local model maps onto POV-Ray's finish one to one: ``ambient ka``,
  ``diffuse kd`` (brilliance 1), ``phong ks phong_size n`` (POV-Ray's phong is (R.V)^n with a
  white highlight, as in scanray), ``reflection kr`` (constant, no Fresnel). POV-Ray scales
  ambient and diffuse of a transparent pigment by ``1 - filter * max(C) - transmit``, so a
  material with kt > 0 gets ``pigment { rgbf <C, kt> }`` and ambient/diffuse divided by that
  factor. A filtered shadow ray is multiplied by ``filter * C`` per surface, scanray's kt * C.
* Depth. POV-Ray counts the camera ray as level 1: ``max_trace_level = max_depth + 1``;
  ``adc_bailout`` is scanray's weight cut-off.
* Colour. ``assumed_gamma 1.0`` makes POV-Ray work in linear RGB like scanray; the runner
  passes ``File_Gamma=sRGB`` so both write sRGB-encoded PNGs.
"""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np

from scanray.scene import layout as L
from scanray.scene.model import Camera, Scene
from scanray.scene.pack import corner_attributes, triangle_corners
from scanray.tolerances import WEIGHT_CUTOFF

#: x -> -x: scanray's right-handed world as POV-Ray's left-handed one
MIRROR = np.array([-1.0, 1.0, 1.0])


def horizontal_angle(fov: float, width: int, height: int) -> float:
    """POV-Ray's horizontal ``angle`` (degrees) for scanray's vertical ``fov`` (degrees)."""
    return math.degrees(2.0 * math.atan(math.tan(math.radians(fov) / 2.0) * width / height))


def vec(v) -> str:
    """A POV-Ray vector literal ``<x,y,z>`` (already mirrored where it is a point)."""
    return "<" + ",".join(f"{float(x) + 0.0:.9g}" for x in v) + ">"


def camera_block(cam: Camera) -> str:
    """The ``camera { }`` statement equivalent to scanray's pinhole camera.

    The horizontal angle is computed by POV-Ray from ``image_width / image_height``, so one
    twin serves every resolution (as scanray's vertical fov does); :func:`horizontal_angle`
    is the same formula in Python.
    """
    return (f"#declare SR_FOV = {cam.fov:.9g}; // scanray's vertical field of view, degrees\n"
            f"#declare SR_ASPECT = image_width / image_height;\n"
            f"camera {{\n  perspective\n  location {vec(MIRROR * cam.position)}\n"
            f"  sky {vec(MIRROR * cam.up)}\n  up y\n  right x*SR_ASPECT\n"
            f"  angle degrees(2 * atan(tan(radians(SR_FOV / 2)) * SR_ASPECT))\n"
            f"  look_at {vec(MIRROR * cam.look_at)}\n}}\n")


def material_block(name: str, row: np.ndarray) -> str:
    """``#declare <name> = material { texture { } interior { } }`` for one material row."""
    c = row[L.MAT_COLOR:L.MAT_COLOR + 3]
    ka, kd, ks = row[L.MAT_KA], row[L.MAT_KD], row[L.MAT_KS]
    n, kr, kt, ior = row[L.MAT_SHININESS], row[L.MAT_KR], row[L.MAT_KT], row[L.MAT_IOR]
    if int(row[L.MAT_PATTERN]) == L.PATTERN_CHECKER:
        c2 = row[L.MAT_COLOR2:L.MAT_COLOR2 + 3]
        # colours swapped: mirroring x flips the checker's parity (module docstring)
        pigment = (f"checker color rgb {vec(c2)} color rgb {vec(c)} "
                   f"scale {row[L.MAT_SCALE]:.9g}")
        att = 1.0
    elif kt > 0.0:
        pigment = f"color rgbf <{c[0]:.9g},{c[1]:.9g},{c[2]:.9g},{kt:.9g}>"
        att = 1.0 - kt * float(np.max(c))
    else:
        pigment = f"color rgb {vec(c)}"
        att = 1.0
    scale = 1.0 / att if att > 1e-6 else 0.0
    fin = f"ambient {ka * scale:.9g} diffuse {kd * scale:.9g}"
    if ks > 0.0:
        fin += f" phong {ks:.9g} phong_size {n:.9g}"
    if kr > 0.0:
        fin += f" reflection {{ {kr:.9g} }}"
    interior = f" interior {{ ior {ior:.9g} }}" if kt > 0.0 else ""
    return (f"#declare {name} = material {{ texture {{ pigment {{ {pigment} }} "
            f"finish {{ {fin} }} }}{interior} }}\n")


def header(scene: Scene, packed) -> str:
    """Everything but the geometry: version, global settings, camera, lights, materials."""
    rs = scene.render
    out = ["// POV-Ray 3.7 twin of a scanray scene (written by benchmarks/scenes/povwriter.py)\n",
           "#version 3.7;\n",
           f"global_settings {{ assumed_gamma 1.0 max_trace_level {rs.max_depth + 1} "
           f"adc_bailout {WEIGHT_CUTOFF:.9g} ambient_light rgb {vec(rs.ambient)} }}\n",
           f"background {{ color rgb {vec(rs.background)} }}\n",
           camera_block(scene.camera)]
    S = packed.arrays if hasattr(packed, "arrays") else packed
    for li in S[L.S_LIGHTS]:
        col = vec(li[L.LIGHT_COLOR:L.LIGHT_COLOR + 3])
        if li[L.LIGHT_KIND] == L.LIGHT_POINT:
            fade = " fade_distance 1 fade_power 2" if li[L.LIGHT_FALLOFF] > 0 else ""
            out.append(f"light_source {{ {vec(MIRROR * li[L.LIGHT_POS:L.LIGHT_POS + 3])} "
                       f"color rgb {col}{fade} }}\n")
        else:
            d = MIRROR * li[L.LIGHT_DIR:L.LIGHT_DIR + 3]
            out.append(f"light_source {{ {vec(-1e6 * d)} color rgb {col} parallel "
                       f"point_at <0,0,0> }}\n")
    for i in range(S[L.S_MAT].shape[0]):
        out.append(material_block(f"M{i}", S[L.S_MAT][i]))
    return "".join(out)


def primitives(packed) -> tuple[str, str]:
    """(spheres, planes, cylinders, cones, discs; triangle meshes) as POV-Ray statements, one
    object per line."""
    S = packed.arrays if hasattr(packed, "arrays") else packed
    kind, ref, mat = S[L.S_PRIM_KIND], S[L.S_PRIM_REF], S[L.S_PRIM_MAT]
    simple = []
    for pid in np.flatnonzero(kind == L.PLANE):
        row = S[L.S_PLN][ref[pid]]
        n = MIRROR * row[3:6]
        simple.append(f"plane {{ {vec(n)}, {float(n @ (MIRROR * row[:3])):.9g} "
                      f"material {{ M{mat[pid]} }} }}\n")
    sph = np.flatnonzero(kind == L.SPHERE)
    for pid in sph:
        row = S[L.S_SPH][ref[pid]]
        simple.append(f"sphere {{ {vec(MIRROR * row[:3])}, {row[3]:.9g} "
                      f"material {{ M{mat[pid]} }} }}\n")
    simple += _axial(S)
    other = np.flatnonzero(~np.isin(kind, (L.PLANE, L.SPHERE, L.TRIANGLE, L.CYLINDER, L.CONE,
                                           L.DISC)))
    if len(other):
        raise ValueError("the .pov writer handles spheres, planes, cylinders, cones, discs and "
                         "triangles only")
    meshes = []
    tri = np.flatnonzero(kind == L.TRIANGLE)
    for m in np.unique(mat[tri]) if len(tri) else []:
        sel = tri[mat[tri] == m]
        meshes.append(_mesh2(S, sel, S[L.S_PRIM_FLAGS][sel], int(m)))
    return "".join(simple), "".join(meshes)


def _axial(S) -> list[str]:
    """POV-Ray's own cylinder, cone and disc for scanray's (one to one; ``open`` where the
    packed row is not capped)."""
    kind, ref, mat = S[L.S_PRIM_KIND], S[L.S_PRIM_REF], S[L.S_PRIM_MAT]
    out = []
    for pid in np.flatnonzero(np.isin(kind, (L.CYLINDER, L.CONE, L.DISC))):
        m = f"material {{ M{mat[pid]} }}"
        if kind[pid] == L.DISC:
            r = S[L.S_DISC][ref[pid]]
            c, n = r[L.DISC_CENTER:L.DISC_CENTER + 3], r[L.DISC_NORMAL:L.DISC_NORMAL + 3]
            out.append(f"disc {{ {vec(MIRROR * c)}, {vec(MIRROR * n)}, "
                       f"{r[L.DISC_RADIUS]:.9g}, {r[L.DISC_HOLE]:.9g} {m} }}\n")
            continue
        if kind[pid] == L.CYLINDER:
            r = S[L.S_CYL][ref[pid]]
            b, a, h = r[L.CYL_BASE:L.CYL_BASE + 3], r[L.CYL_AXIS:L.CYL_AXIS + 3], r[L.CYL_HEIGHT]
            head = f"cylinder {{ {vec(MIRROR * b)}, {vec(MIRROR * (b + h * a))}, " \
                   f"{r[L.CYL_RADIUS]:.9g}"
            capped = r[L.CYL_CAPPED]
        else:
            r = S[L.S_CONE][ref[pid]]
            b, a, h = (r[L.CONE_BASE:L.CONE_BASE + 3], r[L.CONE_AXIS:L.CONE_AXIS + 3],
                       r[L.CONE_HEIGHT])
            head = f"cone {{ {vec(MIRROR * b)}, {r[L.CONE_R0]:.9g}, " \
                   f"{vec(MIRROR * (b + h * a))}, {r[L.CONE_R1]:.9g}"
            capped = r[L.CONE_CAPPED]
        out.append(f"{head}{'' if capped else ' open'} {m} }}\n")
    return out


def _mesh2(S, pids: np.ndarray, flags: np.ndarray, m: int) -> str:
    """One ``mesh2`` per material, corners shared where position and normal agree (a
    material's triangles may come from several meshes; sharing keeps POV-Ray's parse short)."""
    v = triangle_corners(S, S[L.S_PRIM_REF][pids]).reshape(-1, 3) * MIRROR
    smooth = bool(np.all(flags & L.FLAG_SMOOTH))
    key = np.hstack([v, corner_attributes(S, pids, 0).reshape(-1, 3) * MIRROR]) if smooth \
        else v
    uniq, inv = np.unique(key, axis=0, return_inverse=True)
    out = [f"mesh2 {{\n  vertex_vectors {{ {len(uniq)},\n", _rows(uniq[:, :3]), "  }\n"]
    if smooth:
        out += [f"  normal_vectors {{ {len(uniq)},\n", _rows(uniq[:, 3:]), "  }\n"]
    idx = inv.reshape(-1, 3)
    out += [f"  face_indices {{ {len(idx)},\n", _rows(idx, "%d"),
            f"  }}\n  material {{ M{m} }}\n}}\n"]
    return "".join(out)


def _rows(a: np.ndarray, fmt: str = "%.9g") -> str:
    """``<a,b,c>,`` lines for a (k, 3) array (POV-Ray accepts a trailing comma-less end)."""
    f = f"    <{fmt},{fmt},{fmt}>"
    lines = [f % tuple(r) for r in a]
    return ",\n".join(lines) + "\n"


def write_twin(scene: Scene, packed, pov_path: Path, mesh_include: Path | None = None) -> None:
    """Write ``pov_path``; triangle meshes go to ``mesh_include`` (``#include``-d by name,
    found through POV-Ray's library path) when given, else inline."""
    simple, meshes = primitives(packed)
    text = header(scene, packed) + simple
    if meshes and mesh_include is not None:
        mesh_include.write_text(meshes)
        text += f'#include "{mesh_include.name}"\n'
    else:
        text += meshes
    pov_path.write_text(text)
