"""``scanray.view(scene)``: the viewer from a notebook (the server in a background thread,
the page displayed inline in an IFrame)."""

from __future__ import annotations

from typing import Any


class ViewHandle:
    """A running viewer: ``.url`` to open, ``.stop()`` to end it. Displays as the page."""

    def __init__(self, server, width: int, height: int) -> None:
        self.server, self.width, self.height = server, width, height

    @property
    def url(self) -> str:
        return self.server.url

    def stop(self) -> None:
        self.server.stop_thread()

    def _repr_html_(self) -> str:
        return (f'<iframe src="{self.url}" width="{self.width}" height="{self.height}" '
                f'style="border:0"></iframe>')

    def __repr__(self) -> str:
        return f"<scanray view at {self.url}>"


def view(scene: Any = None, *, port: int = 0, host: str = "127.0.0.1", display: bool = True,
         iframe_width: int = 1100, iframe_height: int = 600, **options: Any) -> ViewHandle:
    """Start the viewer on ``scene`` (a path, dict, Scene or None) in the background and, in
    IPython, display it inline (an IFrame of iframe_width x iframe_height). Options are
    :func:`scanray.render`'s; a scene file is watched. ``.stop()`` on the result ends it."""
    from pathlib import Path

    from scanray.scene.load import MESH_SUFFIXES
    from scanray.view import require_extra

    require_extra()
    from scanray.view.server import ViewServer

    watch = None
    if isinstance(scene, (str, Path)) and Path(scene).suffix.lower() not in MESH_SUFFIXES:
        watch = scene
    server = ViewServer(lambda: scene, options, host=host, port=port, watch=watch)
    handle = ViewHandle(server.start_in_thread(), iframe_width, iframe_height)
    if display:
        try:
            from IPython.display import display as show

            show(handle)
        except ImportError:
            pass
    return handle
