"""A prepared render: the packed scene, its accelerator, camera and settings as arrays,
and the tiles to trace. The API, the CLI, checkpoints and Dask workers all run tiles
through :meth:`Job.run_tiles`, so every path renders the same pixels."""

from __future__ import annotations

import dataclasses
import time
from dataclasses import dataclass, field

import numpy as np

from scanray import _compile_ahead, stats
from scanray._jit import one_at_a_time
from scanray._native_call import address
from scanray.accel import KINDS, traverse
from scanray.accel.brute import empty_accel
from scanray.accel.traverse import specialised
from scanray.camera import pack_camera
from scanray.options import ACCEL_OPTIONS, resolve_accel, validate
from scanray.raytrace.kernel import (
    AOV_N,
    empty_acc,
    empty_aov,
    render_tile,
    render_tile_adaptive,
    render_tiles,
    tile_buffers,
)
from scanray.raytrace.settings import (
    AA_ADAPTIVE,
    SET_AA,
    SET_MAX_DEPTH,
    SET_SAMPLE_BEGIN,
    SET_SAMPLE_END,
    SET_SPP,
    pack_settings,
)
from scanray.scene.load import check_camera, load_scene
from scanray.scene.model import Scene
from scanray.scene.pack import PackedScene, pack


def tiles_for(width: int, height: int, size: int) -> np.ndarray:
    """(n, 4) int64 tiles x0, y0, x1, y1 in scanline order covering the image."""
    # vectorised: a 1080p frame has 8,160 tiles, and a moving camera asks for them each frame
    y0, x0 = (a.ravel() for a in np.meshgrid(np.arange(0, height, size, dtype=np.int64),
                                             np.arange(0, width, size, dtype=np.int64),
                                             indexing="ij"))
    return np.stack([x0, y0, np.minimum(x0 + size, width), np.minimum(y0 + size, height)],
                    axis=1).reshape(-1, 4)


@dataclass
class Job:
    scene: Scene
    packed: PackedScene
    options: dict
    accel: tuple | None  # None for renderer="raster"
    cam: np.ndarray
    settings: np.ndarray
    tiles: np.ndarray
    build_seconds: float
    info: dict = field(default_factory=dict)
    #: a first run's helper, started before the accelerator was built (begin_compile)
    ahead: _compile_ahead.Ahead | None = None

    @property
    def width(self) -> int:
        return self.scene.camera.width

    @property
    def height(self) -> int:
        return self.scene.camera.height

    @property
    def want_aov(self) -> bool:
        return bool(self.options["aov"])

    def new_buffers(self) -> tuple[np.ndarray, np.ndarray]:
        img = np.zeros((self.height, self.width, 3), np.float32)
        aov = np.zeros((self.height, self.width, AOV_N), np.float32) if self.want_aov \
            else empty_aov()
        return img, aov

    def load_kernel(self) -> float:
        """Compile the render kernel, or load it from the on-disk cache, by running it on no
        tiles; seconds taken (tens of seconds the first time on a new machine). Keeps that
        cost out of the render's own time and rate."""
        t0 = time.perf_counter()
        none = _no_tiles()
        tile, args, _ = self._tile_call(*none)
        # a first run compiles on two cores where it can (_compile_ahead.py)
        ahead = self.ahead or _compile_ahead.begin(tile, args, int(self.accel[0]),
                                                   render_tiles)
        self.ahead = None
        self.info["compile_helper"] = ahead.finish(tile, args) if ahead else {"helper": False}
        _launch(tile, args)  # loads what is not loaded yet
        self.info["kernel_seconds"] = time.perf_counter() - t0
        return self.info["kernel_seconds"]

    @property
    def spp(self) -> int:
        return int(self.settings[SET_SPP])

    def run_tiles(self, tile_rows: np.ndarray, image: np.ndarray, aov: np.ndarray, *,
                  samples: tuple[int, int] | None = None,
                  acc: np.ndarray | None = None) -> np.ndarray:
        """Trace the tiles ``tile_rows`` ((n, 4)) into ``image`` / ``aov``; returns their
        (n, N_COUNTERS) counters.

        A progressive render traces the spp-sample pattern in pieces: ``samples`` = (begin,
        end) traces the sample indices [begin, end) only, ``acc`` ((H, W, 3) float64)
        holding each pixel's sum of the samples before ``begin`` and getting the sum through
        ``end``; ``image`` gets the mean of samples [0, end). Pieces [0, k1), [k1, k2), ...,
        [., spp) leave ``image`` bit for bit what one call with all samples leaves
        (stratified sampling; an adaptive job traces whole pixels each call)."""
        tile, args, counters = self._tile_call(tile_rows, image, aov, samples=samples, acc=acc)
        _launch(tile, args)
        return counters

    def _tile_call(self, tile_rows: np.ndarray, image: np.ndarray, aov: np.ndarray, *,
                   samples: tuple[int, int] | None = None,
                   acc: np.ndarray | None = None) -> tuple:
        """(tile loop, its arguments, the counters among them) for :meth:`run_tiles`'
        arguments, checked."""
        if self.accel is None:
            raise ValueError("a raster job has no accelerator to trace tiles with")
        st = self.settings
        if samples is not None:
            begin, end = samples
            if not 0 <= begin < end <= self.spp:
                raise ValueError(f"samples: expected 0 <= begin < end <= {self.spp}, got "
                                 f"{samples}")
            if begin > 0 and acc is None:
                raise ValueError("samples after the first need acc, the sums before them")
            st = st.copy()
            st[SET_SAMPLE_BEGIN], st[SET_SAMPLE_END] = begin, end
        if acc is None:
            acc = empty_acc()
        elif acc.shape != image.shape or acc.dtype != np.float64:
            raise ValueError(f"acc: expected {image.shape} float64, got {acc.shape} "
                             f"{acc.dtype}")
        counters = stats.new(len(tile_rows))
        adaptive = self.settings[SET_AA] == AA_ADAPTIVE
        scr = tile_buffers(len(tile_rows), self.options["tile_size"],
                           int(self.settings[SET_MAX_DEPTH]), adaptive)
        # this accelerator's code only, and only the anti-aliasing loop the render uses
        tile = specialised(render_tile_adaptive if adaptive else render_tile, self.accel)
        args = (self.accel, self.packed.arrays, self.cam, st,
                np.ascontiguousarray(tile_rows, dtype=np.int64), image, aov, acc, counters,
                *scr)
        return tile, args, counters


def _launch(tile, args: tuple) -> None:
    """Run tile loop ``tile`` on the tiles of ``args`` (:meth:`Job._tile_call`'s), one tile
    at a time to a free thread."""
    with one_at_a_time():  # tiles differ in cost
        render_tiles(address(tile, args), *args)


def _no_tiles() -> tuple:
    """run_tiles' arguments for no tiles: the kernel's argument types do not depend on the
    sizes, so tiny buffers will do."""
    return np.zeros((0, 4), np.int64), np.zeros((1, 1, 3), np.float32), empty_aov()


def begin_compile(scene: Scene, packed: PackedScene, o: dict) -> _compile_ahead.Ahead | None:
    """A first run's helper (_compile_ahead.py) started before the accelerator ``o`` names
    is built, where its kernels will compile: the helper's share of them overlaps the
    build's own compile. Needs only the accelerator's kind: every accelerator tuple has the
    same types. For a caller that then loads the tile loop (:meth:`Job.load_kernel`, with
    the Job's ``ahead`` set to it); one that does not (``explain``, whose kernel is another)
    would leave the helper's work unused."""
    if o["renderer"] not in ("raytrace", None) or not _compile_ahead.wanted():
        return None
    kind = KINDS[o["accel"]]
    job = job_for(scene, packed, o, empty_accel(kind), 0.0)
    tile, args, _ = job._tile_call(*_no_tiles())
    return _compile_ahead.begin(tile, args, kind, render_tiles)


def apply_overrides(scene: Scene, o: dict) -> Scene:
    """A copy of ``scene`` with the options that override it (width, height, ...)."""
    cam = dataclasses.replace(scene.camera)
    rs = dataclasses.replace(scene.render)
    if o["width"] is not None:
        cam.width = o["width"]
    if o["height"] is not None:
        cam.height = o["height"]
    for k in ("max_depth", "spp", "aa", "aa_threshold", "light_samples", "indirect"):
        if o[k] is not None:
            setattr(rs, k, o[k])
    if o.get("_cull_given"):
        rs.cull = bool(o["cull"])
    check_camera(cam)
    return dataclasses.replace(scene, camera=cam, render=rs)


def prepare(scene, **options) -> Job:
    """Validate options, pack the scene, build the accelerator: everything before tracing."""
    o = validate(options)
    # "cull" is shared with the rasteriser (default on there); the ray tracer takes the
    # scene's render.cull unless the caller named it
    o["_cull_given"] = options.get("cull") is not None
    scene = apply_overrides(load_scene(scene), o)
    if o["threads"] is not None:
        import numba

        numba.set_num_threads(min(o["threads"], numba.config.NUMBA_NUM_THREADS))
    packed = pack(scene)
    o["accel"] = resolve_accel(o["accel"], packed)
    if o["renderer"] == "raytrace" and scene.render.indirect == "radiosity":
        from scanray.radiosity.hybrid import with_radiosity
        from scanray.radiosity.render import solve_scene

        packed = with_radiosity(packed, solve_scene(scene, packed, o))
    t0 = time.perf_counter()
    A = None  # the rasteriser and radiosity need no ray-tracing accelerator
    if o["renderer"] not in ("raster", "radiosity"):
        accel_opts = {k: o[k] for k in ACCEL_OPTIONS if o[k] is not None}
        A = traverse.build(packed, o["accel"], **accel_opts)
    return job_for(scene, packed, o, A, time.perf_counter() - t0)


def job_for(scene: Scene, packed: PackedScene, o: dict, accel: tuple | None,
            build_seconds: float) -> Job:
    """The job of ``scene`` (overrides applied) over an already packed scene and built
    accelerator: the per-camera part of :func:`prepare` (camera, settings, tiles)."""
    rs = scene.render
    st = pack_settings(rs, packed, max_depth=rs.max_depth, spp=rs.spp, aa=rs.aa, cull=rs.cull,
                       jitter=o["jitter"], aa_levels=o["aa_levels"], seed=o["seed"])
    return Job(scene=scene, packed=packed, options=o, accel=accel,
               cam=pack_camera(scene.camera), settings=st,
               tiles=tiles_for(scene.camera.width, scene.camera.height, o["tile_size"]),
               build_seconds=build_seconds)
