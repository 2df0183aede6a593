"""The live viewer (``scanray view``): a local web server over :class:`scanray.Renderer`.

    server.py    aiohttp app: the page, the WebSocket, /frame.png, the guards (token, Host,
                 Origin, limits), the scene-file watcher
    session.py   one client's camera and options; raster frames while moving, progressive
                 ray-traced refinement at rest, picking
    protocol.py  the messages: parsing with limits, binary frame packing, query options
    orbit.py     camera moves (orbit, pan, dolly) and the ``[camera]`` TOML block
    display.py   what a frame shows: colour, AOVs and heat maps, split and difference views
    overlay.py   a pixel's ray tree projected into the image (segments to draw)
    notebook.py  ``scanray.view(scene)``: the server in a thread, the page in an IFrame
    static/      the page: HTML, JavaScript, CSS (no build step, no CDN)
"""

import importlib.util
import sys
import types

#: the viewer's own dependencies: the ``view`` extra (pyproject.toml), not installed by a
#: plain ``pip install scanray``
EXTRA = ("aiohttp", "watchfiles")


def require_extra() -> None:
    """Raise a SceneError (exit code 2 from the CLI) naming the ``view`` extra when any of
    its packages is missing, before the server module imports them."""
    missing = [m for m in EXTRA if importlib.util.find_spec(m) is None]
    if missing:
        from scanray.errors import SceneError

        raise SceneError(f"the live viewer needs {' and '.join(missing)}: "
                         "pip install 'scanray[view]'")


class _ViewModule(types.ModuleType):
    """``scanray.view`` is this package and, called, :func:`scanray.view.notebook.view`
    (the issue's ``scanray.view(scene)``), whether or not the package was imported first."""

    def __call__(self, *args, **kwargs):
        from scanray.view.notebook import view

        return view(*args, **kwargs)


sys.modules[__name__].__class__ = _ViewModule
