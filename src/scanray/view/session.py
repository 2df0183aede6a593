"""One client of the viewer: its camera, frame size and options, and what it is shown.

While the camera moves, every frame comes from the rasteriser (with its kept shadow maps),
at the client's frame size, JPEG-encoded; moves that arrive during a frame are merged into
the next (the painter always draws the latest camera). Moving frames are pipelined: frame
n + 1 renders on the render thread while frame n is converted, encoded (the server's
encoding thread) and sent; at most one frame waits to be sent, so none queues behind a
stale one. When the camera stops the ray tracer
refines progressively (ray-traced views):

    1. a coarse pass at 1/COARSE of the size, 1 sample a pixel, shown scaled up;
    2. the full size at 1 sample a pixel, band by band of tiles, each band sent as it ends;
    3. passes up to 4, 16, ... samples a pixel and then the chosen spp. All passes trace
       pieces of the one stratified spp-sample pattern: the 1-spp pass its sample 0, the
       next samples 1-3, then 4-15, ...; each adds its samples to running sums (float64, in
       sample order) and shows their mean so far, so no sample is traced twice and the
       last pass's image is bit for bit ``scanray render``'s with the same options. It is
       sent once more as a PNG (lossless). (An adaptive-AA scene has no sample indices:
       one full pass.)

Any move, option or scene change bumps the session's generation; a refinement checks it
between bands and stops at once. The renderer is the server's one :class:`scanray.Renderer`
(shared by all clients: its kept accelerators and shadow maps serve them all); its work runs
on the server's single render thread, one task at a time.
"""

from __future__ import annotations

import asyncio
import logging
import time
from functools import partial
from typing import Any

import numpy as np

from scanray.errors import SceneError
from scanray.image.srgb8 import to_8bit
from scanray.raytrace.settings import AA_ADAPTIVE, SET_AA
from scanray.view import display, orbit
from scanray.view.protocol import ProtocolError, check_size, pack_frame

log = logging.getLogger("scanray.view")

#: the coarse pass's size divisor
COARSE = 4
#: the refinement's tile side: a band of tiles is one kernel launch and one message
REFINE_TILE = 32
#: the stats a frame reports to the page
STATS_KEYS = ("seconds", "t_frame", "t_shadow", "t_view", "t_shade", "mrays_per_s",
              "rays_total", "rays_primary", "rays_shadow", "rays_reflected", "rays_refracted",
              "intersection_tests", "nodes_visited", "build_seconds", "kernel_seconds",
              "triangles_drawn", "triangles_tessellated", "t_tessellate",
              "renderer_setup_seconds", "shadow_maps", "width", "height")


def spp_ladder(spp: int) -> list[int]:
    """The refinement's samples a pixel: 1, 4, 16, ... (square strata) below spp, then spp."""
    out, s = [1], 4
    while s < spp:
        out.append(s)
        s *= 4
    if spp > 1:
        out.append(spp)
    return out


class Session:
    """A client's state. ``send`` is a coroutine function taking str (JSON) or bytes."""

    def __init__(self, server, send) -> None:
        self.server = server
        self.send = send
        self.camera: dict = dict(server.camera)
        self.start_distance = float(np.linalg.norm(np.subtract(self.camera["position"],
                                                               self.camera["look_at"])))
        self.size = (int(self.camera["width"]), int(self.camera["height"]))
        self.options: dict[str, Any] = dict(server.view_options)
        self.gen = 0
        self.moving = False
        self.ack = 0  # the last move id applied
        self.wake = asyncio.Event()
        self.last_rgb: np.ndarray | None = None  # the last ray-traced colour, for picking
        self.last_gen = -1
        self.task: asyncio.Task | None = None
        self.sending: asyncio.Task | None = None  # the moving frame being encoded and sent

    # -- messages -------------------------------------------------------------------------

    def frame_camera(self) -> dict:
        return {**self.camera, "width": self.size[0], "height": self.size[1]}

    def render_options(self, renderer: str) -> dict:
        o = {k: self.options[k] for k in ("accel", "max_depth", "shadows", "hidden_surface")
             if self.options.get(k) is not None}
        return {**o, "renderer": renderer}

    def changed(self, moving: bool) -> None:
        self.gen += 1
        self.moving = moving
        self.wake.set()

    async def handle(self, m: dict) -> None:
        t = m["type"]
        if t == "move":
            if "orbit" in m:
                self.camera = orbit.orbit(self.camera, -m["orbit"][0], -m["orbit"][1])
            elif "pan" in m:
                self.camera = orbit.pan(self.camera, *m["pan"])
            else:
                self.camera = orbit.dolly(self.camera, m["dolly"], self.start_distance)
            self.ack = m.get("id", self.ack)
            self.server.camera, self.server.moved = self.frame_camera(), True
            self.changed(True)
        elif t == "rest":
            self.changed(False)
        elif t == "resize":
            self.size = (m["width"], m["height"])
            self.changed(self.moving)
        elif t == "options":
            self.options.update({k: v for k, v in m.items() if k != "type"})
            self.changed(False)
        elif t == "camera":
            cam = m["camera"] if m["camera"] is not None else self.server.scene_camera()
            self.camera = {**self.camera, **cam}
            self.server.camera, self.server.moved = self.frame_camera(), m["camera"] is not None
            self.changed(False)
        elif t == "pick":
            await self.pick(m["x"], m["y"])
        elif t == "camera_toml":
            await self.send_json({"type": "camera_toml",
                                  "text": orbit.camera_toml(self.frame_camera())})

    async def send_json(self, d: dict) -> None:
        import json

        await self.send(json.dumps(d))

    async def error(self, msg: str) -> None:
        await self.send_json({"type": "error", "message": msg})

    # -- the painter ----------------------------------------------------------------------

    def start(self) -> None:
        self.task = asyncio.get_running_loop().create_task(self.painter())
        self.changed(False)

    async def painter(self) -> None:
        """Draw whatever the latest state asks for, until the session ends."""
        while True:
            await self.wake.wait()
            self.wake.clear()
            gen = self.gen
            try:
                check_size(*self.size)
                if self.moving:
                    await self.raster_frame(gen, final=False)
                else:
                    await self.flush()  # the last moving frame goes before the refinement
                    await self.refine(gen)
            except asyncio.CancelledError:
                raise
            except (SceneError, ProtocolError) as e:
                await self.error(f"scanray: error: {e}")
            except ConnectionError:
                return
            except Exception as e:  # a render bug must not take the server down
                log.exception("frame failed")
                await self.error(f"scanray view: frame failed: {type(e).__name__}: {e}")

    async def send_frame(self, pixels, fmt: str, gen: int, pass_: str, kind="frame",
                         x=0, y=0, W=None, H=None, moving=False, ack=None) -> None:
        """Send ``pixels``, (H, W, 3) uint8 or a function returning them (run on the
        encoding thread with the encoding: to_8bit of a frame is work too). ``moving``: a
        frame drawn for a camera in motion (not a refinement's); ``ack``: the last move it
        shows (default: the last received)."""
        ack = self.ack if ack is None else ack

        def encode():
            rgb8 = pixels() if callable(pixels) else pixels
            return rgb8.shape, display.encode(rgb8, fmt)

        (h, w, _), payload = await self.server.encode(encode)
        header = {"kind": kind, "x": x, "y": y, "w": w, "h": h, "W": W or w, "H": H or h,
                  "format": fmt, "pass": pass_, "seq": gen, "ack": ack, "moving": moving}
        await self.send(pack_frame(header, payload))

    async def flush(self) -> None:
        """Wait for the moving frame being sent, if any (its errors are raised here)."""
        if self.sending is not None:
            t, self.sending = self.sending, None
            await t

    async def send_stats(self, stats: dict, pass_: str, seconds: float) -> None:
        s = {k: stats[k] for k in STATS_KEYS if k in stats}
        await self.send_json({"type": "stats", "pass": pass_, "frame_seconds": seconds,
                              "renderer": stats.get("renderer"), "accel": stats.get("accel"),
                              **s})

    async def render(self, camera: dict, **overrides):
        r = self.server.renderer
        return await self.server.run(lambda: r.render(camera, **overrides))

    async def raster_frame(self, gen: int, final: bool) -> None:
        """A raster frame; a moving one (not ``final``) is handed to :attr:`sending` and
        this returns once it is rendered, so the next can render while it is sent."""
        t0 = time.perf_counter()
        ack = self.ack  # the moves this frame's camera includes
        view = self.options["view"]
        view = view if view in display.RASTER_VIEWS else "color"
        res = await self.render(self.frame_camera(), image_only=view == "color",
                                **self.render_options("raster"))

        async def deliver():
            # the Renderer's frame buffers are reused only once nothing else holds them:
            # res keeps this image from being drawn over while it is encoded
            await self.send_frame(lambda: display.view_rgb8(view, res.image, res.aovs),
                                  "png" if final else "jpeg", gen,
                                  "final" if final else "raster", moving=not final, ack=ack)
            await self.send_stats(res.stats, "raster", time.perf_counter() - t0)

        await self.flush()  # frames go in order, one waiting at most
        if final:
            return await deliver()
        self.sending = asyncio.get_running_loop().create_task(deliver())

    async def refine(self, gen: int) -> None:
        renderer, view = self.options["renderer"], self.options["view"]
        if renderer == "raster":
            return await self.raster_frame(gen, final=True)
        t0 = time.perf_counter()
        cam = self.frame_camera()
        opts = self.render_options("raytrace")
        if renderer in ("split", "diff"):
            ra = await self.render(cam, **self.render_options("raster"))
            rt = await self.render(cam, spp=1, **opts)
            if gen != self.gen:
                return
            img = (display.split(ra.image, rt.image) if renderer == "split"
                   else display.difference(ra.image, rt.image))
            self.keep(rt.image, gen)
            await self.send_frame(lambda: to_8bit(img), "png", gen, renderer)
            return await self.send_stats(rt.stats, renderer, time.perf_counter() - t0)
        if view != "color":
            res = await self.render(cam, spp=1, aov=display.aov_name(view), **opts)
            if gen != self.gen:
                return
            self.keep(res.image, gen)
            await self.send_frame(lambda: display.view_rgb8(view, res.image, res.aovs), "png",
                                  gen, view)
            return await self.send_stats(res.stats, view, time.perf_counter() - t0)
        W, H = self.size
        coarse = {**cam, "width": max(1, W // COARSE), "height": max(1, H // COARSE)}
        res = await self.render(coarse, spp=1, **opts)
        if gen != self.gen:
            return
        await self.send_frame(lambda: to_8bit(res.image), "jpeg", gen, "coarse")
        spp = int(self.options.get("spp") or 1)
        job = await self.server.run(lambda: self.server.renderer.job(
            cam, spp=spp, tile_size=REFINE_TILE, **opts))
        # the passes trace pieces of the one spp-sample pattern and add them up
        ladder = [spp] if job.settings[SET_AA] == AA_ADAPTIVE else spp_ladder(spp)
        acc = np.zeros((job.height, job.width, 3))
        begin = 0
        for end in ladder:
            last = end == ladder[-1]
            img = await self.traced_pass(gen, job, acc, (begin, end), t0, last)
            if img is None:
                return
            begin = end
            self.keep(img, gen)
            if last:
                await self.send_frame(partial(to_8bit, img), "png", gen, "final")

    def keep(self, rgb: np.ndarray, gen: int) -> None:
        self.last_rgb, self.last_gen = rgb, gen

    async def traced_pass(self, gen, job, acc, samples, t0, last) -> np.ndarray | None:
        """One full-size pass tracing the sample indices ``samples`` = [begin, end) of
        ``job``'s pattern into the sums ``acc``, band by band; the mean of samples [0, end)
        (a new image), or None if cancelled. A band is encoded and sent while the next one
        traces."""
        from scanray import stats as st
        from scanray.api import summarize

        end = samples[1]
        img, aov = job.new_buffers()
        counters = []
        ts = time.perf_counter()
        tiles = job.tiles
        sending = None
        try:
            for y0 in np.unique(tiles[:, 1]):
                if gen != self.gen:
                    break
                rows = tiles[tiles[:, 1] == y0]
                counters.append(await self.server.run(
                    partial(job.run_tiles, rows, img, aov, samples=samples, acc=acc)))
                if sending is not None:
                    await sending
                y1 = int(rows[:, 3].max())
                sending = asyncio.get_running_loop().create_task(self.send_frame(
                    partial(to_8bit, img[int(y0):y1]), "jpeg", gen, f"{end} spp", kind="tile",
                    x=0, y=int(y0), W=job.width, H=job.height))
            if sending is not None:
                t, sending = sending, None
                await t
        finally:
            if sending is not None:
                sending.cancel()
        if gen != self.gen:
            return None
        s = summarize(np.concatenate(counters) if counters else st.new(0),
                      time.perf_counter() - ts, job)
        s["renderer"] = "raytrace"
        await self.send_stats(s, f"{end} spp" + (" (final)" if last else ""),
                              time.perf_counter() - t0)
        return img

    async def pick(self, x: int, y: int) -> None:
        """The ray tree of pixel (x, y) of the current frame, with its rays projected."""
        from scanray.raster.shadowmap import scene_extent
        from scanray.raytrace.explain import explain
        from scanray.view.overlay import segments

        W, H = self.size
        if not (0 <= x < W and 0 <= y < H):
            raise ProtocolError(f"pick: pixel ({x}, {y}) is outside the {W}x{H} frame")
        cam = self.frame_camera()
        spp = int(self.options.get("spp") or 1)
        r = self.server.renderer

        def work():
            job = r.job(cam, spp=spp, **self.render_options("raytrace"))
            tree = explain(job, x, y, 0)
            _, radius = scene_extent(job.packed.bounds, np.asarray(cam["position"], float))
            return tree, segments(tree, job.scene.camera, radius)

        tree, segs = await self.server.run(work)
        d = tree.to_dict()
        await self.send_json({"type": "tree", "x": x, "y": y, "tree": d["tree"],
                              "total": d["total"], "pixel_value": d["pixel_value"],
                              "rays": d["rays"], "samples_per_pixel": d["samples_per_pixel"],
                              "segments": segs, "text": tree.to_text()})
