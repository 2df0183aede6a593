"""POV-Ray scene files (``.pov``): the SDL read by an interpreter (docs/povray.md).

``lexer`` (Lark) -> ``interp`` (directives, scopes, macros, expressions; ``builtins``) ->
``objects`` (blocks to values) -> ``toscene`` (values to a :class:`Scene`); ``convert``
writes the result as a TOML scene.
"""

from __future__ import annotations

import warnings
from collections.abc import Callable, Iterable
from pathlib import Path

from scanray.errors import SceneWarning
from scanray.scene.model import Scene

#: POV-Ray's own default image size, used for image_width / image_height when the caller
#: does not say how large the picture will be.
DEFAULT_SIZE = (320, 240)
SUFFIXES = (".pov",)


def _warn(msg: str) -> None:
    """Warnings go through Python's warnings as SceneWarning: the CLI prints each as one
    line ``scanray: warning: ...``, and a program may filter or collect them."""
    warnings.warn(msg, SceneWarning, stacklevel=2)


def load_pov(path: str | Path, include_path: Iterable[str | Path] = (), strict: bool = False,
             warn: Callable[[str], None] | None = _warn, width: int | None = None,
             height: int | None = None, clock: float = 0.0) -> Scene:
    """Read a POV-Ray scene file into a :class:`Scene`.

    include_path : folders searched for ``#include`` after the scene's own folder and
        before an installed POV-Ray's standard include folder.
    strict : the first unsupported feature raises SceneError instead of warning.
    warn : called with each warning line (``#warning``, ``#debug`` and unsupported
        features); None keeps them quiet.
    width, height : the picture's size (POV-Ray's image_width / image_height).
    """
    from scanray.scene.pov.objects import SceneParser
    from scanray.scene.pov.toscene import build_scene

    w = width or DEFAULT_SIZE[0]
    h = height or (round(w * DEFAULT_SIZE[1] / DEFAULT_SIZE[0]) if width else DEFAULT_SIZE[1])
    p = SceneParser(include_path=list(include_path), strict=strict,
                    warn=warn or (lambda m: None), width=w, height=h, clock=clock)
    p.run(str(path))
    return build_scene(p, w, h, str(path))
