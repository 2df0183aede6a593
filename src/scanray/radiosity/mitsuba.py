"""A scanray scene of Lambertian surfaces and emitters as a Mitsuba 3 scene, for references.

What radiosity computes is what a path tracer computes for diffuse surfaces: each material
becomes a ``diffuse`` BSDF of reflectance kd C (wrapped in ``twosided`` where the material
is two-sided), an ``area`` emitter of radiance ``emission`` where it has one, on the same
triangles the radiosity mesh starts from (raster/tessellate.py); the camera is a
``perspective`` one with the same vertical field of view and a box filter. Mitsuba
(PyPI ``mitsuba``, variant ``scalar_rgb``) is needed only here, by the references and the
benchmark; it is imported when called.
"""

from __future__ import annotations

import tempfile
from pathlib import Path

import numpy as np

from scanray.raster.tessellate import tessellate
from scanray.scene import layout as L


def _write_obj(path: Path, tris: np.ndarray) -> None:
    v = tris.reshape(-1, 3)
    lines = [f"v {x:.9g} {y:.9g} {z:.9g}" for x, y, z in v]
    lines += [f"f {3 * i + 1} {3 * i + 2} {3 * i + 3}" for i in range(len(tris))]
    path.write_text("\n".join(lines) + "\n")


def render_mitsuba(scene, spp: int, width: int | None = None, height: int | None = None,
                   seed: int = 0, threads: int | None = None) -> np.ndarray:
    """(H, W, 3) float32 linear radiance of ``scene`` (a scene.model.Scene) by Mitsuba 3's
    ``path`` integrator (unbounded depth) at ``spp`` samples a pixel."""
    import mitsuba as mi

    mi.set_variant("scalar_rgb")
    if threads is not None:
        mi.set_log_level(mi.LogLevel.Warn)
    from scanray.scene.pack import pack

    packed = pack(scene)
    S = packed.arrays
    cam = scene.camera
    W, H = int(width or cam.width), int(height or cam.height)
    centre = 0.5 * (packed.bounds[0] + packed.bounds[1])
    soup = tessellate(packed, centre, 4, cull=False)
    obj = S[L.S_PRIM_OBJ][soup.PID]
    M = S[L.S_MAT]
    d = {"type": "scene", "integrator": {"type": "path", "max_depth": -1},
         "sensor": {"type": "perspective", "fov": float(cam.fov), "fov_axis": "y",
                    "to_world": mi.ScalarTransform4f().look_at(
                        origin=list(cam.position), target=list(cam.look_at), up=list(cam.up)),
                    "film": {"type": "hdrfilm", "width": W, "height": H,
                             "rfilter": {"type": "box"}, "pixel_format": "rgb"},
                    "sampler": {"type": "independent", "sample_count": int(spp),
                                "seed": int(seed)}}}
    with tempfile.TemporaryDirectory() as tmp:
        for oi in np.unique(obj):
            sel = obj == oi
            mi_row = M[S[L.S_PRIM_MAT][soup.PID[sel][0]]]
            path = Path(tmp) / f"o{oi}.obj"
            _write_obj(path, soup.P[sel])
            rho = (mi_row[L.MAT_KD] * mi_row[L.MAT_COLOR:L.MAT_COLOR + 3]).tolist()
            bsdf = {"type": "diffuse", "reflectance": {"type": "rgb", "value": rho}}
            if mi_row[L.MAT_TWO_SIDED] != 0:
                bsdf = {"type": "twosided", "material": bsdf}
            shape = {"type": "obj", "filename": str(path), "face_normals": True, "bsdf": bsdf}
            em = mi_row[L.MAT_EMISSION:L.MAT_EMISSION + 3]
            if em.any():
                shape["emitter"] = {"type": "area",
                                    "radiance": {"type": "rgb", "value": em.tolist()}}
            d[f"o{oi}"] = shape
        sc = mi.load_dict(d)
        img = mi.render(sc, spp=int(spp), seed=int(seed))
    return np.asarray(img, dtype=np.float32)[:, :, :3]
