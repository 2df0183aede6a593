"""``scanray compare``: the same scene ray traced and rasterised, side by side, with a
difference heat map, and figures of how well the two pipelines agree.

The rasteriser computes Whitted's *local* model only (no reflection or refraction rays), so
mirrors and glass differ by design; depth and object ids should agree everywhere but on
silhouettes, and diffuse surfaces should agree but for shadow-map sampling.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np


def _interior(ids: np.ndarray) -> np.ndarray:
    """Pixels whose 8 neighbours show the same object (silhouettes excluded)."""
    p = np.pad(ids, 1, mode="edge")
    H, W = ids.shape
    ok = np.ones(ids.shape, bool)
    for dy in (-1, 0, 1):
        for dx in (-1, 0, 1):
            ok &= p[1 + dy:1 + dy + H, 1 + dx:1 + dx + W] == ids
    return ok


def heat(err: np.ndarray, vmax: float) -> np.ndarray:
    """(H, W) >= 0 to (H, W, 3) float RGB: black -> red -> yellow -> white at vmax."""
    x = np.clip(err / max(vmax, 1e-12), 0.0, 1.0)
    return np.stack([np.clip(3 * x, 0, 1), np.clip(3 * x - 1, 0, 1), np.clip(3 * x - 2, 0, 1)],
                    axis=-1)


def psnr(a: np.ndarray, b: np.ndarray) -> float:
    """PSNR in dB of two linear images clipped to [0, 1] (a peak of 1)."""
    mse = float(np.mean((np.clip(a, 0, 1) - np.clip(b, 0, 1)) ** 2))
    return float(10 * np.log10(1.0 / mse)) if mse > 0 else float("inf")


def agreement(rt_img, rt_aovs, ra_img, ra_aovs, depth_rel: float) -> dict:
    """Agreement figures of two renders of one scene (images (H, W, 3), aovs with 'depth'
    and 'id')."""
    tid = np.asarray(rt_aovs["id"]).astype(np.int64)
    rid = np.asarray(ra_aovs["id"]).astype(np.int64)
    inner = _interior(tid)
    same = inner & (tid == rid)
    hit = same & (tid >= 0)
    td = np.asarray(rt_aovs["depth"], dtype=np.float64)
    rd = np.asarray(ra_aovs["depth"], dtype=np.float64)
    rel = np.abs(rd[hit] - td[hit]) / np.maximum(td[hit], 1e-30)
    diff = np.abs(np.asarray(rt_img, np.float64) - np.asarray(ra_img, np.float64)).max(axis=-1)
    return {
        "pixels": int(tid.size),
        "id_agreement": float(same.sum() / max(inner.sum(), 1)),
        "depth_agreement": float(np.mean(rel <= depth_rel)) if rel.size else 1.0,
        "depth_max_rel_error": float(rel.max()) if rel.size else 0.0,
        "color_mean_abs_diff": float(diff.mean()),
        "color_within_0.02": float(np.mean(diff <= 0.02)),
        "psnr_db": psnr(rt_img, ra_img),
    }


def compare(scene, out_path: str | Path, options: dict | None = None,
            reference=None) -> dict:
    """Render ``scene`` both ways, write ray traced | rasterised | |difference| heat map to
    ``out_path`` (PNG), and return :func:`agreement`'s figures plus both timings.

    ``reference``: an already ray-traced ``(image, aovs)`` to use instead of calling
    :func:`scanray.render` (tests pass one).
    """
    import scanray
    from scanray.image.io import write_image
    from scanray.scene.load import load_scene
    from scanray.tolerances import RASTER_DEPTH_REL

    options = dict(options or {})
    scene = load_scene(scene)
    out = {}
    if reference is None:
        r = scanray.render(scene, **{**options, "renderer": "raytrace", "aov": ("depth", "id")})
        rt_img, rt_aovs = r.image, r.aovs
        out["ray_seconds"] = float(r.stats.get("seconds", 0.0))
    else:
        rt_img, rt_aovs = reference
    # through render() like the ray tracer, so option overrides (width, ...) apply to both
    ra = scanray.render(scene, **{**options, "renderer": "raster"})
    ra_img, ra_aovs = ra.image, ra.aovs
    out["raster_seconds"] = float(ra.stats["t_frame"])
    out.update(agreement(rt_img, rt_aovs, ra_img, ra_aovs, RASTER_DEPTH_REL))
    diff = np.abs(np.asarray(rt_img, np.float64) - ra_img).max(axis=-1)
    strip = np.concatenate([np.clip(rt_img, 0, 1), np.clip(ra_img, 0, 1),
                            heat(diff, 0.25)], axis=1)
    out_path = Path(out_path)
    write_image(out_path, strip)
    out["output"] = str(out_path)
    return out
