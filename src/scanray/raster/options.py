"""Options of the rasteriser: defaults, the ``scanray render`` flags, and validation.

Every option has a default in :data:`RASTER_OPTIONS`; the CLI flags are added with
:func:`add_arguments` (their ``dest`` equals the option name and their default is ``None``,
meaning "not given": :func:`resolve` fills it from the defaults).
"""

from __future__ import annotations

import argparse
import math
from typing import Any

from scanray.errors import SceneError

RASTER_OPTIONS: dict[str, Any] = {
    "hidden_surface": "zbuffer",  # zbuffer | painter
    "shading": "phong",  # phong (per pixel) | gouraud (per vertex)
    "shadows": True,  # shadow z-buffers, one per directional light, a cube per point light
    "shadow_map_size": 2048,  # texels on a side of each map (each cube face)
    "shadow_bias": 1.0,  # constant depth bias, in shadow-map texels at the receiver
    "shadow_slope_bias": 1.0,  # slope-scaled bias: texels per unit tan(angle to the light)
    "pcf": 3,  # percentage-closer filtering kernel width in texels (odd; 1 = off)
    "sphere_subdiv": 5,  # finest icosphere level of a sphere (5: 20480 triangles a sphere)
    "sphere_lod": True,  # level per sphere from its projected size; off: all at sphere_subdiv
    "cull": True,  # back-face culling of closed, one-sided surfaces
    # scan-conversion tile side in pixels (a tile is one parallel task); 128 measured 1-3 ms
    # faster than 64 on a 50 ms 1080p frame (fewer triangle-tile entries and borders), 256
    # another 2-3 ms than 128 on the bunny's 1080p view pass, two threads (17.7 -> 15 ms:
    # fewer tiles to walk each floor piece's rows in; 320 and larger were slower again)
    "raster_tile": 256,
}

HIDDEN_SURFACE = ("zbuffer", "painter")
SHADING = ("phong", "gouraud")
MAX_MAP = 16384
MAX_SUBDIV = 8


def add_arguments(parser: argparse.ArgumentParser) -> None:
    """Add the rasteriser's flags to the ``scanray render`` parser (dest = option name).

    A flag the parser already has (the ray tracer's ``--cull``, say) is left as it is: both
    renderers then read the same option."""
    g = parser.add_argument_group("rasteriser (--renderer raster)")
    d = RASTER_OPTIONS
    taken = set(parser._option_string_actions)  # a flag the parser has already (--cull) stays

    def add(flag, **kw):
        if flag not in taken:
            g.add_argument(flag, **kw)

    add("--hidden-surface", dest="hidden_surface", choices=HIDDEN_SURFACE,
                   default=None, help=f"visible-surface algorithm (default {d['hidden_surface']})")
    add("--shading", dest="shading", choices=SHADING, default=None,
                   help=f"per-pixel (phong) or per-vertex (gouraud) lighting "
                        f"(default {d['shading']})")
    add("--shadows", dest="shadows", action=argparse.BooleanOptionalAction,
                   default=None, help="shadow z-buffers (default on)")
    add("--shadow-map-size", dest="shadow_map_size", type=int, default=None,
                   metavar="N", help=f"texels on a shadow map's side (default "
                                     f"{d['shadow_map_size']})")
    add("--shadow-bias", dest="shadow_bias", type=float, default=None,
                   metavar="TEXELS", help=f"constant shadow bias (default {d['shadow_bias']})")
    add("--shadow-slope-bias", dest="shadow_slope_bias", type=float, default=None,
                   metavar="TEXELS", help=f"slope-scaled shadow bias (default "
                                          f"{d['shadow_slope_bias']})")
    add("--pcf", dest="pcf", type=int, default=None, metavar="K",
                   help=f"percentage-closer filter width, odd (default {d['pcf']}; 1 = off)")
    add("--sphere-subdiv", dest="sphere_subdiv", type=int, default=None,
                   metavar="L", help=f"finest icosphere level of spheres, every sphere's with "
                                     f"--no-sphere-lod (default {d['sphere_subdiv']})")
    add("--sphere-lod", dest="sphere_lod", action=argparse.BooleanOptionalAction,
                   default=None, help="each sphere's level from its size on screen: the "
                                      "coarsest with facets under 1/4 pixel (default on)")
    add("--cull", dest="cull", action=argparse.BooleanOptionalAction, default=None,
                   help="back-face culling of closed one-sided surfaces (default on)")
    add("--raster-tile", dest="raster_tile", type=int, default=None, metavar="PX",
                   help=f"scan-conversion tile side (default {d['raster_tile']})")


def from_namespace(ns: argparse.Namespace) -> dict[str, Any]:
    """The raster options given on the command line (flags left out are omitted)."""
    return {k: getattr(ns, k) for k in RASTER_OPTIONS if getattr(ns, k, None) is not None}


def _fail(name: str, msg: str) -> SceneError:
    return SceneError(msg, field=f"option {name} (--{name.replace('_', '-')})")


def _int(o: dict, name: str, lo: int, hi: int) -> None:
    v = o[name]
    if isinstance(v, bool) or not isinstance(v, int) or not lo <= v <= hi:
        raise _fail(name, f"expected an integer from {lo} to {hi}, got {v!r}")


def _nonneg(o: dict, name: str) -> None:
    v = o[name]
    if isinstance(v, bool) or not isinstance(v, (int, float)) or not math.isfinite(v) or v < 0:
        raise _fail(name, f"expected a finite number >= 0, got {v!r}")


def validate(options: dict[str, Any]) -> None:
    """Raise :class:`SceneError` (one line) for a nonsense value; keys not ours are ignored."""
    o = dict(RASTER_OPTIONS)
    o.update({k: v for k, v in options.items() if k in RASTER_OPTIONS and v is not None})
    if o["hidden_surface"] not in HIDDEN_SURFACE:
        raise _fail("hidden_surface", f"expected one of {', '.join(HIDDEN_SURFACE)}, "
                                      f"got {o['hidden_surface']!r}")
    if o["shading"] not in SHADING:
        raise _fail("shading", f"expected one of {', '.join(SHADING)}, got {o['shading']!r}")
    for name in ("shadows", "cull", "sphere_lod"):
        if not isinstance(o[name], bool):
            raise _fail(name, f"expected true or false, got {o[name]!r}")
    _int(o, "shadow_map_size", 16, MAX_MAP)
    _nonneg(o, "shadow_bias")
    _nonneg(o, "shadow_slope_bias")
    _int(o, "pcf", 1, 15)
    if o["pcf"] % 2 == 0:
        raise _fail("pcf", f"expected an odd kernel width (1, 3, 5, ...), got {o['pcf']}")
    _int(o, "sphere_subdiv", 0, MAX_SUBDIV)
    _int(o, "raster_tile", 8, 1024)


def resolve(options: dict[str, Any] | None) -> dict[str, Any]:
    """Validated options with defaults filled in (``None`` means "use the default")."""
    options = options or {}
    validate(options)
    o = dict(RASTER_OPTIONS)
    o.update({k: v for k, v in options.items() if k in RASTER_OPTIONS and v is not None})
    return o
