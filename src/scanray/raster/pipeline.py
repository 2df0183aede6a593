"""The rasteriser's entry point: ``render_raster(scene, packed, options)``.

    tessellate (once per scene and eye) -> per light: shadow map(s), depth only
    -> view pass: transform, clip, setup/cull, bin, scan-convert into the z-buffer
    -> deferred Whitted local shading with the shadow maps -> image + AOVs + stats

:func:`prepare` and :func:`draw_frame` split the once-per-scene work from the per-frame work
(an interactive preview re-runs only :func:`draw_frame`, like a GL program that keeps its
vertex buffers). The shadow maps depend on the lights and the soup, not on the camera: they
are drawn once, from the prepared eye, and kept in the :class:`Prepared` state
(:func:`shadow_maps`), so a moving camera redraws only the view pass and the shading.
"""

from __future__ import annotations

import time
from collections.abc import Callable
from dataclasses import dataclass, field

import numpy as np

from scanray import camera as cm
from scanray._native_call import address
from scanray.raster.draw import draw
from scanray.raster.options import resolve
from scanray.raster.shade import (
    GOURAUD,
    PHONG,
    ROW_BLOCK,
    RUN_MIN,
    LocalModel,
    ShadeSettings,
    ShadeSoup,
    ShadeTargets,
    ShadeView,
    ShadowLookup,
    shade,
    shade_block,
    soup_normals,
    vertex_terms,
)
from scanray.raster.shadowmap import (
    ShadowMaps,
    build_shadow_maps,
    directional_bias,
    pcf_bounds,
    scene_extent,
)
from scanray.raster.tessellate import TriSoup, tessellate
from scanray.raster.transform import clip_from_world
from scanray.scene import layout as L
from scanray.schedule import spread_order
from scanray.shading.emitters import with_centroid_lights
from scanray.shading.sky import fill_sky
from scanray.tolerances import RASTER_NEAR_REL

#: shade.shade's run_min (tests set it huge to compare with the per-pixel path)
SHADE_RUN_MIN = RUN_MIN


@dataclass
class Prepared:
    """Once-per-scene state: the triangle soup, its geometric normals, materials and
    objects, the depth range it needs, and the scratch buffers that frames reuse (``ws``:
    one dict a pass)."""

    packed: object
    soup: TriSoup
    options: dict
    near: float
    far: float
    stats: dict
    NG: np.ndarray  # (nt, 3) float64 unit geometric normal of each soup triangle
    MI: np.ndarray  # (nt,) int64 material row of each soup triangle
    OID: np.ndarray  # (nt,) int64 scene object of each soup triangle
    ws: dict = field(default_factory=dict)
    eye: np.ndarray | None = None  # (3,) the eye tessellated for (sphere levels, plane quads)
    lo_hi: np.ndarray | None = None  # (2, 3) bounds of the soup's vertices
    kept: dict = field(default_factory=dict)  # shadow options -> (ShadowMaps, bias, scratch)
    active: np.ndarray | None = None  # (nt,) int8 ones: every soup triangle is drawn


def depth_range(packed, soup: TriSoup, eye: np.ndarray, corners: np.ndarray | None = None
                ) -> tuple[float, float]:
    """(near, far) of the view frustum from ``eye``: far reaches every soup vertex (or, with
    ``corners``, the corners of their bounding box: a cheaper bound for a moving camera) and
    every light (cube maps share the range)."""
    centre, radius = scene_extent(packed.bounds, eye)
    size = radius + float(np.linalg.norm(eye - centre))
    if soup.n:
        pts = soup.P.reshape(-1, 3) if corners is None else corners
        lights = packed.arrays[L.S_LIGHTS]
        reach = float(np.sqrt(((pts - eye) ** 2).sum(axis=1).max()))
        if len(lights):
            reach += float(np.abs(lights[:, L.LIGHT_POS:L.LIGHT_POS + 3] - eye).sum(1).max())
    else:
        reach = size
    return RASTER_NEAR_REL * size, 1.01 * reach + size


def prepare(scene, packed, options: dict | None = None) -> Prepared:
    """Validate options and tessellate ``packed`` for the scene's camera position."""
    if getattr(scene.camera, "projection", "perspective") != "perspective":
        from scanray.errors import SceneError

        raise SceneError("the rasteriser draws perspective cameras only (use --renderer "
                         "raytrace for an orthographic camera)", scene.source,
                         "camera.projection")
    opts = resolve(options)
    t0 = time.perf_counter()
    # emitters light the rasteriser as point lights at their centroids (shading/emitters.py)
    packed = with_centroid_lights(packed)
    eye = np.asarray(scene.camera.position, dtype=np.float64)
    # sphere level of detail from the angle a pixel subtends (camera.py's pinhole model)
    pixel = (2 * float(np.tan(np.radians(scene.camera.fov) / 2)) / scene.camera.height
             if opts["sphere_lod"] else None)
    soup = tessellate(packed, eye, opts["sphere_subdiv"], opts["cull"], pixel)
    if len(packed.arrays[L.S_EMITTERS]):
        # an emitter's surface would hide its own stand-in light: emitters cast no shadow
        M = packed.arrays[L.S_MAT]
        mi = packed.arrays[L.S_PRIM_MAT][soup.PID]
        soup.CAST[(M[mi, L.MAT_EMISSION:L.MAT_EMISSION + 3] > 0).any(axis=1)] = 0
    near, far = depth_range(packed, soup, eye)
    NG = np.empty((soup.n, 3))
    if soup.n:
        soup_normals(soup.P, NG)
    S = packed.arrays
    MI = S[L.S_PRIM_MAT][soup.PID].astype(np.int64)
    OID = S[L.S_PRIM_OBJ][soup.PID].astype(np.int64)
    stats = {"triangles_tessellated": soup.n, "t_tessellate": time.perf_counter() - t0}
    lo_hi = None
    if soup.n:
        pts = soup.P.reshape(-1, 3)
        lo_hi = np.stack([pts.min(axis=0), pts.max(axis=0)])
    return Prepared(packed, soup, opts, near, far, stats, NG, MI, OID, eye=eye, lo_hi=lo_hi,
                    active=np.ones(soup.n, np.int8))


def shadow_maps(prep: Prepared, opts: dict) -> tuple[ShadowMaps, np.ndarray, np.ndarray]:
    """The shadow maps for ``opts``, each triangle's directional bias (KB) and the maps' PCF
    bounds (shadowmap.pcf_bounds), drawn once from the prepared eye and kept in ``prep``
    (keyed by the options they depend on)."""
    key = (opts["shadow_map_size"], opts["shadows"], opts["cull"], opts["raster_tile"])
    if key not in prep.kept:
        ws: dict = {}
        sm = build_shadow_maps(prep.soup, prep.packed, prep.eye, opts["shadow_map_size"],
                               opts["shadows"], opts["cull"], opts["raster_tile"], prep.far,
                               ws=ws)
        prep.kept[key] = (sm, {}, ws)
    sm, biases, _ = prep.kept[key]
    bias, slope, r = float(opts["shadow_bias"]), float(opts["shadow_slope_bias"]), opts["pcf"] // 2
    if (bias, slope, r) not in biases:
        S = prep.packed.arrays
        nl = len(S[L.S_LIGHTS])
        KB = np.zeros((prep.soup.n, max(nl, 1)))
        if prep.soup.n and nl:
            directional_bias(prep.NG, S[L.S_LIGHTS], sm.info, bias, slope, r, KB)
        biases[(bias, slope, r)] = KB
    if ("bounds", r) not in biases:
        biases[("bounds", r)] = pcf_bounds(sm.maps, r)
        sm.stats["shadow_bounds_bytes"] = int(biases[("bounds", r)].nbytes)
    return sm, biases[(bias, slope, r)], biases[("bounds", r)]


def corners(lo_hi: np.ndarray) -> np.ndarray:
    """(8, 3) corners of the box ``lo_hi`` ((2, 3) min and max)."""
    return np.array([[lo_hi[i, 0], lo_hi[j, 1], lo_hi[k, 2]]
                     for i in (0, 1) for j in (0, 1) for k in (0, 1)])


def draw_frame(prep: Prepared, camera, aovs: bool = True,
               out: np.ndarray | None = None,
               options: dict | None = None,
               alloc: Callable[[tuple, type], np.ndarray] = np.empty
               ) -> tuple[np.ndarray, dict, dict]:
    """Render one frame of the prepared scene from ``camera`` (a scene.model.Camera).

    aovs : False leaves out the depth, normal, id and visibility images (the returned dict
           is then empty): the colour alone is what an interactive frame needs, and writing
           the AOVs is a third of the shading pass's memory traffic
    out  : (H, W, 3) float32 to draw the image into (a caller's reused frame buffer)
    options : raster options for this frame (default: the prepared ones); the tessellation
           stays the prepared one, the shadow maps are drawn once per shadow setting
    alloc : ``alloc(shape, dtype)`` makes the image (without ``out``) and the AOVs: new
           arrays by default; the Renderer hands out its frame buffers again
           (renderer.FrameBuffers), as a fresh 1080p image costs its page faults

    The image and AOVs are ``alloc``'s arrays unless ``out`` is given; the passes' buffers
    are ``prep.ws``'s, reused by the next frame of the same size."""
    opts = prep.options if options is None else resolve(options)
    soup = prep.soup
    S = prep.packed.arrays
    W, H = int(camera.width), int(camera.height)
    eye = np.asarray(camera.position, dtype=np.float64)
    stats: dict = {}
    t0 = time.perf_counter()
    c0 = time.process_time()  # CPU seconds of all threads: the cost on a loaded machine
    sm, KB, bounds = shadow_maps(prep, opts)
    t1 = time.perf_counter()
    c1 = time.process_time()
    near, far = prep.near, prep.far
    if not np.array_equal(eye, prep.eye) and prep.lo_hi is not None:
        near, far = depth_range(prep.packed, soup, eye, corners(prep.lo_hi))
    clip_m = clip_from_world(cm.camera_from_world(camera),
                             cm.clip_from_camera(camera, near, far))
    view = draw(soup, clip_m, W, H, True, prep.active, cull=opts["cull"],
                tile=opts["raster_tile"], hidden_surface=opts["hidden_surface"],
                ws=prep.ws.setdefault("view", {}))
    t2 = time.perf_counter()
    c2 = time.process_time()
    nl = len(S[L.S_LIGHTS])
    camarr = cm.pack_camera(camera)
    ambient = np.ascontiguousarray(prep.packed.ambient, dtype=np.float64)
    background = np.ascontiguousarray(prep.packed.background, dtype=np.float64)
    mode = GOURAUD if opts["shading"] == "gouraud" else PHONG
    if mode == GOURAUD:
        G = np.empty((soup.n, 3, 1 + nl, 3), np.float32)
        vertex_terms(S, soup.P, soup.N, soup.UV, soup.PID, eye, ambient, G)
    else:
        G = np.zeros((1, 1, 1, 1), np.float32)
    bias, slope, r = float(opts["shadow_bias"]), float(opts["shadow_slope_bias"]), opts["pcf"] // 2
    img = alloc((H, W, 3), np.float32) if out is None else out
    if img.shape != (H, W, 3) or img.dtype != np.float32 or not img.flags.c_contiguous:
        raise ValueError(f"out must be a C-contiguous ({H}, {W}, 3) float32 array")
    ah, aw = (H, W) if aovs else (1, 1)
    depth = alloc((ah, aw), np.float32)
    normal = alloc((ah, aw, 3), np.float32)
    ids = alloc((ah, aw), np.float32)
    vis = alloc((ah, aw, nl), np.float32)
    covered = np.empty(H, np.int64)
    blocks = prep.ws.get(("blocks", H))
    if blocks is None:
        blocks = prep.ws[("blocks", H)] = spread_order(-(-H // ROW_BLOCK))
    args = (S, camarr, ShadeSoup(soup.P, soup.N, soup.UV, soup.PID, prep.NG, prep.MI,
                                 prep.OID),
            ShadeView(view.tri, view.QP, view.SRC),
            LocalModel(S[L.S_LIGHTS], S[L.S_MAT], ambient, background),
            ShadowLookup(sm.maps, bounds, sm.mats, sm.info, KB, bias, slope, r),
            ShadeSettings(mode, G, blocks, SHADE_RUN_MIN),
            ShadeTargets(img, depth, normal, ids, vis, covered, aovs))
    shade(address(shade_block, args), *args)
    if len(S[L.S_SKY]):  # a sky: empty pixels see it along their centre's camera ray
        fill_sky(S[L.S_SKY], camarr, view.tri, background, img)
    add_emission(S, soup.PID, view.tri, view.SRC, img)
    t3 = time.perf_counter()
    c3 = time.process_time()
    stats.update(view.stats)
    stats.update(sm.stats)
    stats.update({"pixels": W * H, "pixels_covered": int(covered.sum()),
                  "t_shadow": t1 - t0, "t_view": t2 - t1, "t_shade": t3 - t2,
                  "t_frame": t3 - t0, "cpu_shadow": c1 - c0, "cpu_view": c2 - c1,
                  "cpu_shade": c3 - c2, "cpu_frame": c3 - c0})
    aov = {"depth": depth, "normal": normal, "id": ids, "visibility": vis} if aovs else {}
    return img, aov, stats


def add_emission(S: tuple, PID: np.ndarray, tri: np.ndarray, SRC: np.ndarray,
                 img: np.ndarray) -> None:
    """Add each visible emitter's emitted radiance to its pixels (scenes without emitters
    skip this: one test of the material table)."""
    em = S[L.S_MAT][:, L.MAT_EMISSION:L.MAT_EMISSION + 3]
    if not em.any() or not len(PID):
        return
    hit = tri >= 0
    img[hit] += em[S[L.S_PRIM_MAT][PID[SRC[tri[hit]]]]].astype(np.float32)


def render_raster(scene, packed, options: dict | None = None):
    """Render ``scene`` (a Scene; ``packed`` = scene.pack.pack(scene)) with the rasteriser.

    Returns ``(image, aovs, stats)``: image (H, W, 3) float32 linear RGB, row 0 at the top;
    aovs 'depth' (H, W) float32 Euclidean distance from the eye (inf where empty), 'normal'
    (H, W, 3) float32 unit shading normal facing the eye (0 where empty), 'id' (H, W)
    float32 object index or -1, 'visibility' (H, W, n_lights) float32 shadow-map visibility;
    stats: counters and per-stage seconds.
    """
    prep = prepare(scene, packed, options)
    img, aovs, stats = draw_frame(prep, scene.camera)
    stats.update(prep.stats)
    stats["renderer"] = "raster"
    return img, aovs, stats


def load_kernels(options: dict | None = None) -> float:
    """Compile the rasteriser's kernels, or load them from the on-disk cache, by drawing one
    triangle into an 8 x 8 image with the same options; seconds taken. Keeps that cost out
    of a frame's own time (the kernels' argument types do not depend on the scene)."""
    from scanray.scene import model as m
    from scanray.scene.pack import pack

    t0 = time.perf_counter()
    opts = dict(options or {})
    opts["shadow_map_size"] = 16  # the smallest allowed
    tri = m.Mesh("mesh", material="d", vertices=np.array([[-1.0, -1, 3], [1, -1, 3], [0, 1, 3]]),
                 faces=np.array([[0, 1, 2]]))
    sc = m.Scene(camera=m.Camera(position=(0.0, 0.0, 0.0), look_at=(0.0, 0.0, 1.0), width=8,
                                 height=8),
                 lights=[m.Light(kind="directional", direction=(0.0, 0.0, 1.0))],
                 materials={"d": m.Material()}, objects=[tri])
    render_raster(sc, pack(sc), opts)
    return time.perf_counter() - t0
