"""Render options shared by the CLI and the Python API (the same names in both)."""

from __future__ import annotations

from typing import Any

from scanray.accel import AUTO
from scanray.accel import CHOICES as ACCELS
from scanray.errors import SceneError
from scanray.scene.load import INDIRECT, MAX_DEPTH, MAX_LIGHT_SAMPLES, MAX_SIDE, MAX_SPP

RENDERERS = ("raytrace", "raster", "radiosity")
AOVS = ("depth", "normal", "albedo", "id", "cost", "tests", "nodes", "tree_depth")

#: option -> default; None means "from the scene file".
CORE_OPTIONS: dict[str, Any] = {
    "width": None, "height": None, "max_depth": None, "spp": None, "aa": None,
    "accel": AUTO, "renderer": "raytrace", "aov": (), "tile_size": 16, "threads": None,
    "jitter": True, "seed": 0, "aa_levels": 2, "aa_threshold": None,
    "quiet": True, "progress": None, "light_samples": None, "indirect": None,
}
#: accelerator build options, passed to every build (each takes its own)
ACCEL_OPTIONS: dict[str, Any] = {
    "leaf_size": None, "bins": None, "grid_lambda": None, "grid_resolution": None,
    "max_prims": None, "octree_depth": None,
}


def resolve_accel(name: str, packed) -> str:
    """The accelerator option ``name`` stands for over the packed scene ``packed``
    (``auto``: by its count of bounded primitives, :func:`scanray.accel.resolve`)."""
    from scanray.accel import resolve
    from scanray.scene.layout import S_BOUNDED

    return resolve(name, len(packed.arrays[S_BOUNDED]))


def all_defaults() -> dict[str, Any]:
    from scanray.radiosity.options import RADIOSITY_OPTIONS
    from scanray.raster.options import RASTER_OPTIONS

    return {**CORE_OPTIONS, **ACCEL_OPTIONS, **RASTER_OPTIONS, **RADIOSITY_OPTIONS}


def _int(name, v, lo, hi):
    if isinstance(v, bool) or not isinstance(v, int) or not lo <= v <= hi:
        raise SceneError(f"must be an integer in {lo}..{hi}, got {v!r}", "options", name)
    return v


def validate(opts: dict[str, Any]) -> dict[str, Any]:
    """Check every option; unknown names are errors. Returns the full option dict."""
    defaults = all_defaults()
    for k in opts:
        if k not in defaults:
            raise SceneError(f"unknown option (expected one of: {', '.join(sorted(defaults))})",
                             "options", k)
    o = {**defaults, **{k: v for k, v in opts.items() if v is not None}}
    for k, lo, hi in (("width", 1, MAX_SIDE), ("height", 1, MAX_SIDE), ("max_depth", 0, MAX_DEPTH),
                      ("spp", 1, MAX_SPP), ("tile_size", 1, 4096), ("threads", 1, 1024),
                      ("aa_levels", 0, 6), ("seed", 0, 2**31 - 1),
                      ("light_samples", 1, MAX_LIGHT_SAMPLES)):
        if o[k] is not None:
            _int(k, o[k], lo, hi)
    if o["aa"] is not None and o["aa"] not in ("none", "stratified", "adaptive"):
        raise SceneError(f"expected none, stratified or adaptive, got {o['aa']!r}", "options", "aa")
    if o["indirect"] is not None and o["indirect"] not in INDIRECT:
        raise SceneError(f"expected one of {', '.join(INDIRECT)}, got {o['indirect']!r}",
                         "options", "indirect")
    if o["accel"] not in ACCELS:
        raise SceneError(f"expected one of {', '.join(ACCELS)}, got {o['accel']!r}", "options",
                         "accel")
    if o["renderer"] not in RENDERERS:
        raise SceneError(f"expected one of {', '.join(RENDERERS)}, got {o['renderer']!r}",
                         "options", "renderer")
    aov = o["aov"]
    if isinstance(aov, str):
        aov = tuple(a.strip() for a in aov.split(",") if a.strip())
    for a in aov:
        if a not in AOVS:
            raise SceneError(f"unknown AOV {a!r} (expected some of {', '.join(AOVS)})",
                             "options", "aov")
    o["aov"] = tuple(aov)
    if o["aa_threshold"] is not None and not o["aa_threshold"] >= 0:
        raise SceneError(f"must be >= 0, got {o['aa_threshold']!r}", "options", "aa_threshold")
    from scanray.raster.options import validate as validate_raster

    validate_raster(o)
    from scanray.radiosity.options import validate as validate_radiosity

    validate_radiosity(o)
    return o
