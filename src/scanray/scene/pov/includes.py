"""Where ``#include "name"`` looks, in order: the scene's own folder, each
``--include-path`` folder, an installed POV-Ray's standard include folder, and last the
standard include files shipped with scanray (``scanray/data/povray/include``, CC BY-SA 3.0,
see the README there)."""

from __future__ import annotations

import os
from pathlib import Path

#: Where POV-Ray's packages put the standard include files (Debian/Ubuntu, Fedora,
#: Homebrew, a source build into /usr/local).
SYSTEM_DIRS = (
    "/usr/share/povray-3.7/include",
    "/usr/share/povray/include",
    "/usr/local/share/povray-3.7/include",
    "/usr/local/share/povray/include",
    "/opt/homebrew/share/povray-3.7/include",
)
SHIPPED = Path(__file__).resolve().parents[2] / "data" / "povray" / "include"


def search_path(scene_dir: Path | None, include_path) -> list[Path]:
    out = []
    if scene_dir is not None:
        out.append(Path(scene_dir))
    out.extend(Path(p) for p in include_path)
    out.extend(Path(d) for d in SYSTEM_DIRS if os.path.isdir(d))
    out.append(SHIPPED)
    return out
