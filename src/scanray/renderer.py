"""The retained renderer: what does not depend on the camera is made once and kept.

    r = scanray.Renderer("examples/bunny.toml", renderer="raster")
    for cam in path:                       # dicts in the scene format
        frame = r.render(camera=cam)       # a RenderResult, like scanray.render

Kept across renders (each keyed by the options it depends on, made on first use):

- the loaded scene and its packed arrays (``scene.pack``);
- one accelerator per ``accel`` and build options (``accel.traverse.build``);
- the rasteriser's state (``raster.pipeline.Prepared``): its triangle soup, tessellated for
  the scene camera's eye, and inside it the shadow maps, directional ones and point lights'
  cube maps, which depend on the lights and the geometry, not on the camera, with their PCF
  bounds;
- whether each kind's kernels are loaded (their load is timed once, as ``kernel_seconds``);
- the raster frames' buffers (:class:`FrameBuffers`), handed out again once let go.

A raster frame from another eye therefore uses the levels of detail, plane squares and
shadow maps made for the scene camera's eye, and can differ from ``scanray.render`` with
that camera where those would differ (docs/viewer.md measures it); drawing the maps again
for each eye would cost far more than a frame.

Per render only the camera's work runs: the ray tracer's camera array, settings and tiles
(``job.job_for``), or the rasteriser's view pass and shading (``pipeline.draw_frame``). This
is what an OpenGL program does with its vertex buffers and shadow textures, and what the
viewer, animations and scripts share. :func:`scanray.render` is one Renderer used once, so
its pixels are the Renderer's at the scene's camera.

A renderer kind is one entry of :data:`KINDS`: a function ``(renderer, scene, options,
image_only) -> RenderResult``; a new pipeline registers itself there with :func:`kind`.
"""

from __future__ import annotations

import dataclasses
import sys
import time
from collections.abc import Callable
from typing import Any

import numpy as np

from scanray.api import RenderResult
from scanray.options import ACCEL_OPTIONS, resolve_accel, validate
from scanray.scene.load import camera_from_dict, load_scene
from scanray.scene.model import Camera, Scene

#: renderer name -> function(renderer, scene, options, image_only) -> RenderResult
KINDS: dict[str, Callable[..., RenderResult]] = {}

#: the tessellation's options (a change re-tessellates; the rest are per frame)
TESSELLATION_KEYS = ("sphere_subdiv", "sphere_lod", "cull")


class FrameBuffers:
    """Arrays for the frames a Renderer returns, handed out again once nothing but this
    pool refers to them (CPython's reference count says so): a caller that keeps a frame
    keeps its pixels, one that lets it go -- a viewer or an animation drawing frame after
    frame -- gets the same memory back. A fresh 1920x1080 image is 24 MB of new pages, and
    faulting them in (the kernel zeroes each) took 6 % of a bunny frame's CPU."""

    #: buffers kept per shape and dtype: the frame a caller still holds, the one being drawn
    KEEP = 2

    def __init__(self) -> None:
        self._kept: dict[tuple, list[np.ndarray]] = {}

    def __call__(self, shape: tuple, dtype: type) -> np.ndarray:
        kept = self._kept.setdefault((tuple(shape), np.dtype(dtype).str), [])
        for a in kept:
            # the list's reference, the loop's and getrefcount's own: nobody else's
            if sys.getrefcount(a) == 3:
                return a
        a = np.empty(shape, dtype)
        if len(kept) < self.KEEP:
            kept.append(a)
        return a


def kind(name: str):
    """Register the decorated function as renderer kind ``name``."""
    def register(fn):
        KINDS[name] = fn
        return fn
    return register


class Renderer:
    """A scene kept ready to render from any camera.

    scene   : a path, dict, Scene or None (the built-in scene), as for :func:`scanray.render`
    options : the render options of :func:`scanray.render`; each :meth:`render` may
              override any of them
    """

    def __init__(self, scene: Any = None, **options: Any) -> None:
        from scanray.job import apply_overrides
        from scanray.scene.pack import pack

        t0 = time.perf_counter()
        self._given = {k: v for k, v in options.items() if v is not None}
        self.options = self._validated(self._given)
        self.scene: Scene = apply_overrides(load_scene(scene), self.options)
        self.packed = pack(self.scene)
        self.setup_seconds = time.perf_counter() - t0
        self._accels: dict[tuple, tuple[tuple, float]] = {}
        self._raster: dict[tuple, Any] = {}
        self._kernels: dict[str, float] = {}
        self._radiosity: dict[tuple, Any] = {}  # radiosity solutions by their settings
        self._hybrid: dict[int, Any] = {}  # (solution, packed scene with its lookup tables)
        self.buffers = FrameBuffers()  # the raster frames' images and AOVs

    @staticmethod
    def _validated(given: dict) -> dict:
        o = validate(given)
        # "cull" is shared with the rasteriser: the ray tracer takes render.cull unless named
        o["_cull_given"] = given.get("cull") is not None
        return o

    # -- what is kept ---------------------------------------------------------------------

    def accelerator(self, o: dict) -> tuple[tuple, float]:
        """The ray-tracing accelerator for options ``o`` and its build seconds (built once)."""
        from scanray.accel import traverse

        opts = {k: o[k] for k in ACCEL_OPTIONS if o[k] is not None}
        key = (o["accel"], tuple(sorted((k, str(v)) for k, v in opts.items())))
        if key not in self._accels:
            t0 = time.perf_counter()
            A = traverse.build(self.packed, o["accel"], **opts)
            self._accels[key] = (A, time.perf_counter() - t0)
        return self._accels[key]

    def raster_state(self, camera: Camera, o: dict):
        """The rasteriser's kept state (``pipeline.Prepared``): the soup tessellated from the
        scene camera's eye (sphere levels of detail for ``camera``'s fov and height), and the
        shadow maps it keeps."""
        from scanray.raster.pipeline import prepare

        base = self.scene.camera
        key = tuple(o[k] for k in TESSELLATION_KEYS) + (camera.fov, camera.height)
        if key not in self._raster:
            cam = dataclasses.replace(base, fov=camera.fov, width=camera.width,
                                      height=camera.height)
            self._raster[key] = prepare(dataclasses.replace(self.scene, camera=cam),
                                        self.packed, o)
        return self._raster[key]

    def radiosity_solution(self, sc: Scene, o: dict):
        """The radiosity solution for options ``o`` (a radiosity.render.Solved), solved once
        per radiosity setting: it does not depend on the camera."""
        from scanray.radiosity.options import RADIOSITY_OPTIONS
        from scanray.radiosity.render import solve_scene

        key = tuple(o[k] for k in RADIOSITY_OPTIONS)
        if key not in self._radiosity:
            self._radiosity[key] = solve_scene(sc, self.packed, o)
        return self._radiosity[key]

    def traced_scene(self, sc: Scene, o: dict):
        """The packed scene the ray tracer reads: with ``indirect = "radiosity"``, the kept
        one with the solution's lookup tables (radiosity/hybrid.py); else the kept one."""
        if sc.render.indirect != "radiosity":
            return self.packed
        from scanray.radiosity.hybrid import with_radiosity

        solved = self.radiosity_solution(sc, o)
        key = id(solved)
        if key not in self._hybrid:
            self._hybrid[key] = (solved, with_radiosity(self.packed, solved))
        return self._hybrid[key][1]

    def kernels(self, name: str, load: Callable[[], float]) -> float:
        """Seconds ``load`` took to compile or load the kernels named ``name`` (a kind, and
        for the ray tracer its accelerator: each has its own specialised kernel): run the
        first time only (0.0 afterwards)."""
        if name in self._kernels:
            return 0.0
        self._kernels[name] = load()
        return self._kernels[name]

    # -- per render -----------------------------------------------------------------------

    def options_for(self, **overrides: Any) -> dict:
        """The validated options of a render: the constructor's, then ``overrides``; an
        ``auto`` accelerator resolved for the kept scene."""
        o = self._validated({**self._given,
                             **{k: v for k, v in overrides.items() if v is not None}})
        o["accel"] = resolve_accel(o["accel"], self.packed)
        return o

    def camera(self, camera: dict | Camera | None = None) -> Camera:
        """The scene's camera with ``camera``'s keys (a ``[camera]`` dict) over it."""
        if camera is None:
            return self.scene.camera
        if isinstance(camera, Camera):
            return camera
        d = {**dataclasses.asdict(self.scene.camera), **camera}
        return camera_from_dict(d)

    def frame_scene(self, camera: dict | Camera | None, o: dict,
                    overrides: dict | None = None) -> Scene:
        """The scene as one render sees it: ``camera``, then the size options over it (a
        size the call's ``overrides`` name wins over the camera dict's)."""
        from scanray.job import apply_overrides

        cam = self.camera(camera)
        o = dict(o)
        overrides = overrides or {}
        for k in ("width", "height"):
            if overrides.get(k) is None and isinstance(camera, (dict, Camera)):
                o[k] = getattr(cam, k)
        return apply_overrides(dataclasses.replace(self.scene, camera=cam), o)

    def job(self, camera: dict | Camera | None = None, **overrides: Any):
        """The ray tracer's prepared job (:class:`scanray.job.Job`) for ``camera``: what
        progressive refinement runs tile by tile, and :func:`scanray.raytrace.explain`
        follows."""
        o = self.options_for(**overrides)
        return self.traced_job(self.frame_scene(camera, o, overrides), o)

    def traced_job(self, sc: Scene, o: dict):
        """The ray tracer's job for scene ``sc`` (framed) and options ``o``: the kept
        accelerator, the kernels loaded (on a first run compiled, a helper process taking
        part of it from before the accelerator is built: _compile_ahead.py)."""
        from scanray.job import begin_compile, job_for

        name = f"raytrace/{o['accel']}"
        ahead = None if name in self._kernels else begin_compile(sc, self.packed, o)
        # the hybrid's tables change no primitive: the same accelerator serves it
        A, build_s = self.accelerator(o)
        job = job_for(sc, self.traced_scene(sc, o), o, A, build_s)
        job.ahead = ahead
        job.info["kernel_seconds"] = self.kernels(name, job.load_kernel)
        return job

    def render(self, camera: dict | Camera | None = None, *, image_only: bool = False,
               **overrides: Any) -> RenderResult:
        """Render from ``camera`` (a dict in the scene format: position, look_at, up, fov,
        width, height; None: the scene's camera) with ``overrides`` over the options.

        image_only : leave out what the options did not ask for (the rasteriser's depth,
                     normal and id images): an interactive frame needs the colour alone.
        """
        o = self.options_for(**overrides)
        if o["threads"] is not None:
            import numba

            numba.set_num_threads(min(o["threads"], numba.config.NUMBA_NUM_THREADS))
        sc = self.frame_scene(camera, o, overrides)
        return KINDS[o["renderer"]](self, sc, o, image_only)


@kind("raytrace")
def _raytrace(r: Renderer, sc: Scene, o: dict, image_only: bool) -> RenderResult:
    from scanray.api import aovs_from_buffer, run_with_progress, summarize

    t_start = time.perf_counter()
    job = r.traced_job(sc, o)
    img, aov = job.new_buffers()
    t0 = time.perf_counter()
    counters = run_with_progress(job, img, aov)
    secs = time.perf_counter() - t0
    s = summarize(counters, secs, job)
    if sc.render.indirect == "radiosity":  # the hybrid's first pass, solved once and kept
        s["indirect"] = "radiosity"
        s["radiosity"] = dict(r.radiosity_solution(sc, o).stats)
    s["total_seconds"] = time.perf_counter() - t_start
    aovs = aovs_from_buffer(aov, o["aov"]) if job.want_aov else {}
    return RenderResult(image=img, stats=s, aovs=aovs, job=job)


@kind("raster")
def _raster(r: Renderer, sc: Scene, o: dict, image_only: bool) -> RenderResult:
    from scanray.job import job_for
    from scanray.raster.pipeline import draw_frame, load_kernels

    kernel_seconds = r.kernels("raster", lambda: load_kernels(o))
    t0 = time.perf_counter()
    prep = r.raster_state(sc.camera, o)  # kept: only the first frame (of a size) pays
    img, aovs, rstats = draw_frame(prep, sc.camera, aovs=not image_only or bool(o["aov"]),
                                   options=o, alloc=r.buffers)
    secs = time.perf_counter() - t0
    s = {"renderer": "raster", "width": sc.camera.width, "height": sc.camera.height,
         "seconds": secs, "kernel_seconds": kernel_seconds, **rstats, **prep.stats,
         "renderer_setup_seconds": r.setup_seconds}
    job = job_for(sc, r.packed, o, None, 0.0)
    return RenderResult(image=img, stats=s, aovs=aovs, job=job)


@kind("radiosity")
def _radiosity(r: Renderer, sc: Scene, o: dict, image_only: bool) -> RenderResult:
    """The solution is view-independent: solved once per radiosity setting and kept, so a
    later camera costs one rasteriser pass (docs/radiosity.md)."""
    from scanray.job import job_for
    from scanray.radiosity.render import draw_view

    t0 = time.perf_counter()
    solved = r.radiosity_solution(sc, o)
    img, elem, st = draw_view(solved, sc.camera, o.get("raster_tile", 128),
                              o.get("spp") or sc.render.spp)
    s = {**solved.stats, **st, "width": int(sc.camera.width),
         "height": int(sc.camera.height), "seconds": time.perf_counter() - t0}
    job = job_for(sc, r.packed, o, None, 0.0)
    job.info["radiosity"] = solved
    return RenderResult(image=img, stats=s, aovs={"element": elem}, job=job)


def as_camera_dict(cam: Camera) -> dict:
    """A Camera as the ``[camera]`` dict :meth:`Renderer.render` takes."""
    d = dataclasses.asdict(cam)
    d["position"], d["look_at"], d["up"] = (list(map(float, d[k]))
                                            for k in ("position", "look_at", "up"))
    return d


__all__ = ["KINDS", "FrameBuffers", "Renderer", "as_camera_dict", "kind"]
