"""``scanray view [SCENE]``: explore a scene live in the browser (scanray.view.server)."""

from __future__ import annotations

import argparse
import signal
import sys


def add_parser(sub) -> None:
    from scanray.commands.render import add_common_scene_arguments

    p = sub.add_parser("view", help="explore a scene live in the browser: z-buffer while "
                                    "moving, ray tracing when still, any pixel's ray tree")
    add_common_scene_arguments(p)
    p.add_argument("--port", type=int, default=0,
                   help="port to listen on (default: a free one)")
    p.add_argument("--host", default="127.0.0.1",
                   help="address to listen on (default 127.0.0.1; anything else exposes the "
                        "scene to the network)")
    p.add_argument("--no-browser", dest="browser", action="store_false",
                   help="print the URL only; do not open a browser")
    p.set_defaults(run=run)


def run(args: argparse.Namespace) -> int:
    import asyncio

    from scanray.commands.render import options_from_args, scene_from_args
    from scanray.errors import SceneError
    from scanray.view import require_extra

    require_extra()
    from scanray.view.server import ViewServer

    if not 0 <= args.port <= 65535:
        raise SceneError(f"expected a port in 0..65535, got {args.port}", "--port")
    opts = options_from_args(args)
    from pathlib import Path

    from scanray.scene.load import MESH_SUFFIXES

    watch = args.scene if args.scene and Path(args.scene).suffix.lower() not in MESH_SUFFIXES \
        else None
    server = ViewServer(lambda: scene_from_args(args), {**opts, "quiet": True},
                        host=args.host, port=args.port, watch=watch)

    interrupted = []

    def on_sigint() -> None:
        interrupted.append(True)
        server.stopping.set()

    def started(s: ViewServer) -> None:
        # Ctrl-C through the loop's own signal handler: the signal then wakes the loop
        # through its self-pipe whichever thread the kernel hands it to. With asyncio.run's
        # plain handler, a SIGINT taken by one of the render, encoding or Numba threads
        # waited for the main thread to wake on its own, which an idle server never did.
        asyncio.get_running_loop().add_signal_handler(signal.SIGINT, on_sigint)
        if args.host not in ("127.0.0.1", "localhost", "::1"):
            print(f"scanray view: warning: listening on {args.host}: the scene is exposed to "
                  f"the network (the token is still required)", file=sys.stderr)
        print(f"scanray view: {s.url}", flush=True)
        if args.browser:
            import webbrowser

            webbrowser.open(s.url)

    try:
        asyncio.run(server.serve_forever(started))
    except OSError as e:
        raise SceneError(f"cannot listen on {args.host}:{args.port}: {e.strerror or e}",
                         "--port") from None
    if interrupted:
        raise KeyboardInterrupt  # exit 130, as Ctrl-C ends every command
    return 0
