"""Where the benchmarks find their meshes: the ones the project ships (``examples/models``:
the Stanford bunny, the Utah teapot) and larger ones from a folder the user names, with
``--models DIR`` on any benchmark script or the environment variable ``SCANRAY_MODELS``.

A benchmark row that needs a model found in neither place is skipped with a line saying
which file is missing and where it was looked for (:func:`missing`).
"""

from __future__ import annotations

import argparse
import os
from pathlib import Path

ENV = "SCANRAY_MODELS"
SHIPPED = Path(__file__).resolve().parents[1] / "examples" / "models"
#: the models the benchmarks use beyond the shipped ones, and where they come from
SOURCES = {
    "dragon.obj": "the Stanford dragon, 100,000 triangles (Stanford 3D Scanning Repository, "
                  "decimated)",
    "spot.obj": "Keenan Crane's Spot, 5,856 triangles (his 3D model repository)",
}


def folders() -> list[Path]:
    """The folders searched, in order: ``$SCANRAY_MODELS`` (if set), then the shipped one."""
    named = os.environ.get(ENV)
    return ([Path(named).expanduser()] if named else []) + [SHIPPED]


def find(name: str) -> Path | None:
    """The first ``folder/name`` that exists, or None."""
    return next((f / name for f in folders() if (f / name).is_file()), None)


def missing(name: str) -> str:
    """One line: which model is missing, where it was looked for, how to name a folder."""
    where = ", ".join(str(f) for f in folders())
    what = f" ({SOURCES[name]})" if name in SOURCES else ""
    return (f"skipped: {name}{what} not found in {where}; put it in a folder and name that "
            f"with --models DIR or {ENV}=DIR")


def add_argument(ap: argparse.ArgumentParser) -> None:
    ap.add_argument("--models", type=Path, metavar="DIR",
                    help=f"folder of larger models (dragon.obj, spot.obj); default ${ENV}, "
                         "else only the shipped examples/models")


def use(args: argparse.Namespace) -> None:
    """Make ``--models`` the folder every later lookup (and child process) sees."""
    if getattr(args, "models", None) is not None:
        os.environ[ENV] = str(args.models.resolve())
