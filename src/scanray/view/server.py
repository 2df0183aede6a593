"""The viewer's web server (aiohttp): the page, the WebSocket, ``/frame.png``, the watcher.

A local server is still a server (the guards follow Jupyter's):

- it binds 127.0.0.1 unless told otherwise;
- every request, the page's files and the WebSocket included, must carry the random token
  (``?token=`` in the URL; the page then holds it in a same-site cookie);
- a request whose ``Host`` is not the server's own address is refused (DNS rebinding: a page
  on evil.example resolving its name to 127.0.0.1), and so is a WebSocket upgrade from
  another ``Origin``;
- only the package's own static files are served, by name from a table made at start-up: no
  request names a path on disk;
- a message is parsed with limits (protocol.py) and a bad one gets an error reply; frame
  sizes and the number of clients are capped.

Rendering runs on one worker thread (the kernels are compiled ``nogil`` and are parallel
inside), so the event loop stays free to receive moves while a frame is drawn. Frames are
converted to 8-bit sRGB and encoded on a second thread (NumPy's loops and Pillow's JPEG and
PNG encoders release the GIL too), so a moving frame is encoded and sent while the next one
renders. The WebSocket does not compress (permessage-deflate): the frames are JPEG or PNG
already, and deflating them again cost CPU on both ends for nothing.

The kernels' OpenMP threads are made to sleep, not spin, between parallel regions
(:func:`passive_threads`): a raster frame is a dozen short regions with Python between
them, and GNU OpenMP's default spinning burnt about half of a moving frame's CPU (on the
2-core development machine 75-94 ms of CPU a 960x540 bunny frame spinning, 41 ms
sleeping), CPU which the encoding thread and the browser on the same machine needed.
"""

from __future__ import annotations

import asyncio
import hmac
import json
import logging
import os
import secrets
import socket
import threading
from collections.abc import Callable
from concurrent.futures import ThreadPoolExecutor
from importlib import resources
from pathlib import Path
from typing import Any

from aiohttp import WSMsgType, web

from scanray.accel import AUTO
from scanray.errors import SceneError
from scanray.view import protocol
from scanray.view.display import VIEWS
from scanray.view.session import Session

log = logging.getLogger("scanray.view")

#: most clients connected at once
MAX_CLIENTS = 8
#: largest WebSocket message the transport accepts (bigger ones close the connection);
#: anything over protocol.MAX_MESSAGE_BYTES is answered with an error and ignored
TRANSPORT_MAX_BYTES = 1 << 20
STATIC = {"index.html": "text/html", "app.js": "text/javascript", "style.css": "text/css"}
LOOPBACK = ("127.0.0.1", "localhost", "[::1]")


def passive_threads() -> bool:
    """Ask OpenMP (Numba's ``omp`` threading layer) to put idle threads to sleep at once,
    unless ``OMP_WAIT_POLICY`` is already set. It is read when the threads start, that is,
    at the first parallel kernel of the process: True if that is still to come."""
    from numba.np.ufunc import parallel

    if parallel._is_initialized:
        return os.environ.get("OMP_WAIT_POLICY", "").upper() == "PASSIVE"
    os.environ.setdefault("OMP_WAIT_POLICY", "PASSIVE")
    return True


def _static_files() -> dict[str, tuple[bytes, str]]:
    root = resources.files("scanray.view") / "static"
    return {name: ((root / name).read_bytes(), ctype) for name, ctype in STATIC.items()}


class ViewServer:
    """The viewer over one scene.

    load    : a function returning the scene (a Scene, path, dict or None), called at start
              and again when ``watch`` (a file path) changes on disk
    options : the render options the view starts with (``scanray render``'s names)
    """

    def __init__(self, load: Callable[[], Any], options: dict | None = None, *,
                 host: str = "127.0.0.1", port: int = 0, watch: str | Path | None = None):
        self.load = load
        self.options = {k: v for k, v in (options or {}).items() if v is not None}
        self.host, self.port = host, port
        self.watch_path = Path(watch).resolve() if watch else None
        self.token = secrets.token_urlsafe(24)
        passive_threads()  # before the Renderer runs its first parallel kernel
        self.pool = ThreadPoolExecutor(1, thread_name_prefix="scanray-render")
        self.encoder = ThreadPoolExecutor(1, thread_name_prefix="scanray-encode")
        self.renderer = self.make_renderer()  # a bad scene fails here, before serving
        self.camera: dict = self.scene_camera()
        self.moved = False
        o = self.options
        self.view_options = {"renderer": o.get("renderer", "raytrace"),
                             "accel": o.get("accel", AUTO),
                             "max_depth": self.renderer.scene.render.max_depth,
                             "spp": o.get("spp") or self.renderer.scene.render.spp,
                             "shadows": o.get("shadows", True),
                             "hidden_surface": o.get("hidden_surface", "zbuffer"),
                             "view": "color"}
        self.sessions: set[Session] = set()
        self.static = _static_files()
        self.runner: web.AppRunner | None = None
        self.stopping: asyncio.Event | None = None
        self.allowed_hosts: set[str] = set()

    # -- state ----------------------------------------------------------------------------

    def make_renderer(self):
        from scanray.renderer import Renderer

        return Renderer(self.load(), **self.options)

    def scene_camera(self) -> dict:
        from scanray.renderer import as_camera_dict

        return as_camera_dict(self.renderer.scene.camera)

    async def run(self, fn, *args):
        """``fn(*args)`` on the render thread."""
        return await asyncio.get_running_loop().run_in_executor(self.pool, fn, *args)

    async def encode(self, fn, *args):
        """``fn(*args)`` on the encoding thread (beside the render thread)."""
        return await asyncio.get_running_loop().run_in_executor(self.encoder, fn, *args)

    @property
    def url(self) -> str:
        host = self.host if self.host not in ("0.0.0.0", "::", "") else "127.0.0.1"
        if ":" in host and not host.startswith("["):
            host = f"[{host}]"
        return f"http://{host}:{self.port}/?token={self.token}"

    # -- the guards -----------------------------------------------------------------------

    def _hosts(self) -> set[str]:
        names = set(LOOPBACK)
        if self.host not in ("127.0.0.1", "localhost", "::1"):
            names |= {self.host, socket.gethostname()}
            try:
                names |= {a[4][0] for a in socket.getaddrinfo(socket.gethostname(), None)}
            except OSError:
                pass
        return {f"{h}:{self.port}" for h in names}

    def _token_ok(self, request: web.Request) -> bool:
        given = request.query.get("token") or request.cookies.get(self.cookie) or ""
        return hmac.compare_digest(given.encode(), self.token.encode())

    @property
    def cookie(self) -> str:
        return f"scanray-view-{self.port}"

    @web.middleware
    async def guard(self, request: web.Request, handler):
        if request.host not in self.allowed_hosts:
            return web.Response(status=403, text="scanray view: Host not allowed\n")
        if not self._token_ok(request):
            return web.Response(status=403, text="scanray view: a valid token is required\n")
        return await handler(request)

    # -- handlers -------------------------------------------------------------------------

    async def index(self, request: web.Request) -> web.Response:
        body, ctype = self.static["index.html"]
        resp = web.Response(body=body, content_type=ctype,
                            headers={"Cache-Control": "no-store",
                                     "X-Content-Type-Options": "nosniff"})
        resp.set_cookie(self.cookie, self.token, httponly=True, samesite="Strict")
        return resp

    async def static_file(self, request: web.Request) -> web.Response:
        f = self.static.get(request.match_info["name"])
        if f is None or f[1] == "text/html":
            raise web.HTTPNotFound()
        return web.Response(body=f[0], content_type=f[1],
                            headers={"X-Content-Type-Options": "nosniff"})

    async def frame_png(self, request: web.Request) -> web.Response:
        """The image at the current camera with the query's options, as scanray render
        gives it (before any motion: the scene's camera)."""
        from scanray.image.io import png_bytes

        try:
            opts = protocol.options_from_query(request.query)
            cam = self.camera if self.moved else None
            base = self.renderer.camera(cam)
            w, h = opts.get("width", base.width), opts.get("height", base.height)
            protocol.check_size(w, h, "/frame.png")
            res = await self.run(lambda: self.renderer.render(cam, **opts))
        except (SceneError, protocol.ProtocolError) as e:
            return web.Response(status=400, text=f"scanray: error: {e}\n")
        body = await self.run(png_bytes, res.image)
        return web.Response(body=body, content_type="image/png",
                            headers={"Cache-Control": "no-store"})

    async def websocket(self, request: web.Request) -> web.StreamResponse:
        origin = request.headers.get("Origin")
        if origin is not None and origin not in {f"http://{h}" for h in self.allowed_hosts}:
            return web.Response(status=403, text="scanray view: Origin not allowed\n")
        if len(self.sessions) >= MAX_CLIENTS:
            return web.Response(status=503, text=f"scanray view: {MAX_CLIENTS} clients "
                                                 f"already connected\n")
        ws = web.WebSocketResponse(max_msg_size=TRANSPORT_MAX_BYTES, heartbeat=30.0,
                                   compress=False)
        await ws.prepare(request)
        lock = asyncio.Lock()

        async def send(data: str | bytes) -> None:
            async with lock:
                if ws.closed:
                    raise ConnectionResetError("closed")
                await (ws.send_bytes(data) if isinstance(data, bytes) else ws.send_str(data))

        s = Session(self, send)
        self.sessions.add(s)
        picks: set[asyncio.Task] = set()
        try:
            await s.send_json(self.hello(s))
            s.start()
            async for msg in ws:
                if msg.type == WSMsgType.TEXT:
                    try:
                        m = protocol.parse(msg.data)
                        if m["type"] == "pick":  # a tree may take a moment: keep receiving
                            t = asyncio.get_running_loop().create_task(self._pick(s, m))
                            picks.add(t)
                            t.add_done_callback(picks.discard)
                        else:
                            await s.handle(m)
                    except (protocol.ProtocolError, SceneError) as e:
                        await s.error(f"scanray view: bad message: {e}")
                elif msg.type == WSMsgType.BINARY:
                    await s.error("scanray view: bad message: binary messages are not accepted")
                elif msg.type == WSMsgType.ERROR:
                    break
        except ConnectionError:
            pass
        finally:
            self.sessions.discard(s)
            for t in [s.task, s.sending, *picks]:
                if t is not None:
                    t.cancel()
        return ws

    async def _pick(self, s: Session, m: dict) -> None:
        try:
            await s.handle(m)
        except (protocol.ProtocolError, SceneError) as e:
            await s.error(f"scanray: error: {e}")
        except ConnectionError:
            pass

    def hello(self, s: Session) -> dict:
        from scanray.options import ACCELS
        from scanray.raster.options import HIDDEN_SURFACE

        return {"type": "hello", "camera": s.frame_camera(), "options": s.options,
                "scene": str(self.watch_path.name) if self.watch_path else "",
                "choices": {"renderer": list(protocol.VIEW_RENDERERS), "accel": list(ACCELS),
                            "hidden_surface": list(HIDDEN_SURFACE), "view": list(VIEWS),
                            "max_spp": protocol.MAX_VIEW_SPP}}

    async def broadcast(self, d: dict) -> None:
        text = json.dumps(d)
        for s in list(self.sessions):
            try:
                await s.send(text)
            except ConnectionError:
                pass

    # -- the scene file -------------------------------------------------------------------

    async def reload(self) -> None:
        """Load the scene again; a bad edit shows its one-line error and keeps the last
        good scene on screen."""
        try:
            r = await self.run(self.make_renderer)
        except SceneError as e:
            return await self.broadcast({"type": "error", "message": f"scanray: error: {e}"})
        self.renderer = r
        await self.broadcast({"type": "scene", "message": "scene reloaded"})
        for s in list(self.sessions):
            s.changed(False)

    async def watch(self) -> None:
        from watchfiles import awatch

        path = self.watch_path
        # the folder, not the file: editors save by replacing the file
        async for _ in awatch(path.parent, stop_event=self.stopping,
                              watch_filter=lambda _c, p: Path(p).resolve() == path):
            await self.reload()

    # -- running --------------------------------------------------------------------------

    def app(self) -> web.Application:
        app = web.Application(middlewares=[self.guard], client_max_size=64 * 1024)
        app.router.add_get("/", self.index)
        app.router.add_get("/static/{name}", self.static_file)
        app.router.add_get("/ws", self.websocket)
        app.router.add_get("/frame.png", self.frame_png)
        return app

    async def start(self) -> None:
        self.stopping = asyncio.Event()
        self.runner = web.AppRunner(self.app(), access_log=None, handle_signals=False,
                                    shutdown_timeout=1.0)
        await self.runner.setup()
        site = web.TCPSite(self.runner, self.host, self.port)
        await site.start()
        self.port = site._server.sockets[0].getsockname()[1]
        self.allowed_hosts = self._hosts()
        self.tasks = []
        if self.watch_path is not None:
            self.tasks.append(asyncio.get_running_loop().create_task(self.watch()))

    async def stop(self) -> None:
        if self.stopping is not None:
            self.stopping.set()
        for t in getattr(self, "tasks", []):
            t.cancel()
        if self.runner is not None:
            await self.runner.cleanup()
        self.pool.shutdown(wait=False, cancel_futures=True)
        self.encoder.shutdown(wait=False, cancel_futures=True)

    async def serve_forever(self, on_start: Callable[[ViewServer], None] | None = None) -> None:
        await self.start()
        try:
            if on_start is not None:
                on_start(self)
            await self.stopping.wait()
        finally:
            await self.stop()

    def start_in_thread(self) -> ViewServer:
        """Serve from a background thread (notebooks, tests); :meth:`stop_thread` ends it."""
        started = threading.Event()
        failure: list[BaseException] = []

        def main() -> None:
            self.loop = asyncio.new_event_loop()
            try:
                self.loop.run_until_complete(self.serve_forever(lambda _s: started.set()))
            except BaseException as e:  # reported to the starting thread
                failure.append(e)
                started.set()
            finally:
                self.loop.close()

        self.thread = threading.Thread(target=main, name="scanray-view", daemon=True)
        self.thread.start()
        started.wait()
        if failure:
            raise failure[0]
        return self

    def stop_thread(self) -> None:
        if getattr(self, "thread", None) is not None and self.thread.is_alive():
            self.loop.call_soon_threadsafe(self.stopping.set)
            self.thread.join(timeout=10)
