"""Options of the radiosity renderer: the ``[radiosity]`` keys, overridable from the CLI and
the API under the same names (``--threshold``, ``render(..., threshold=...)``)."""

from __future__ import annotations

import argparse
import dataclasses
from typing import Any

#: option -> default; None means "from the scene's [radiosity] table"
RADIOSITY_OPTIONS: dict[str, Any] = {
    "patch_size": None, "hemicube": None, "threshold": None, "max_shots": None,
    "elements_per_patch": None,
}


def add_arguments(parser: argparse.ArgumentParser) -> None:
    """The radiosity flags of ``scanray render`` (dest = option name, default None)."""
    g = parser.add_argument_group("radiosity (--renderer radiosity)")
    g.add_argument("--patch-size", dest="patch_size", type=float, metavar="UNITS",
                   help="largest element edge in scene units (default: 1/24 of the scene)")
    g.add_argument("--hemicube", type=int, metavar="N",
                   help="pixels on a side of the hemicube's top face (default 128)")
    g.add_argument("--threshold", type=float,
                   help="stop when unshot / emitted energy < this (default 0.001)")
    g.add_argument("--max-shots", dest="max_shots", type=int, help="most shots")
    g.add_argument("--elements-per-patch", dest="elements_per_patch", type=int, metavar="K",
                   help="a patch is split K x K into elements (default 2)")


def from_namespace(ns: argparse.Namespace) -> dict[str, Any]:
    return {k: getattr(ns, k) for k in RADIOSITY_OPTIONS if getattr(ns, k, None) is not None}


def settings(scene_settings, options: dict[str, Any]):
    """The scene's RadiositySettings with the given options over them, validated by the
    scene loader's own rules (one-line errors naming the option)."""
    from scanray.scene.load import _Ctx, _radiosity

    given = {k: options[k] for k in RADIOSITY_OPTIONS if options.get(k) is not None}
    base = {f.name: getattr(scene_settings, f.name) for f in dataclasses.fields(scene_settings)
            if getattr(scene_settings, f.name) is not None}
    return _radiosity(_Ctx("options", None), {**base, **given})


def validate(options: dict[str, Any]) -> None:
    from scanray.scene.model import RadiositySettings

    settings(RadiositySettings(), options)
