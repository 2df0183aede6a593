"""``scanray explain [SCENE] --pixel X Y``: the ray tree of one pixel, traced by the render's
own kernel, as text, JSON (``--json``) or an SVG drawing (``--svg FILE``); with
``--renderer radiosity``, the element the pixel shows and its light (radiosity/explain.py)."""

from __future__ import annotations

import argparse
import json
import os
import sys

from scanray.commands.render import add_common_scene_arguments, options_from_args, scene_from_args


def add_parser(sub) -> None:
    p = sub.add_parser("explain", help="the ray tree of one pixel: every ray, hit and term "
                       "(radiosity: the element it shows, emitted and reflected)")
    add_common_scene_arguments(p)
    p.add_argument("--pixel", type=int, nargs=2, metavar=("X", "Y"), required=True,
                   help="the pixel: X the column from the left, Y the row from the top")
    p.add_argument("--sample", type=int, default=0,
                   help="which camera sample of the pixel with --spp > 1 (default 0)")
    p.add_argument("--json", action="store_true", help="print the tree as JSON")
    p.add_argument("--svg", metavar="FILE", help="also draw the tree as SVG into FILE")
    p.set_defaults(run=run)


def _radiosity(args: argparse.Namespace, opts: dict):
    """Solve and draw the scene as ``scanray render`` would, then explain the pixel."""
    import scanray
    from scanray.errors import SceneError
    from scanray.radiosity.explain import check_pixel, explain_result

    for flag, given in (("--svg", args.svg), ("--sample", args.sample)):
        if given:
            raise SceneError("radiosity pixels have no ray tree: no " + flag, "explain", flag)
    scene = scene_from_args(args)
    # a pixel outside the picture fails before the solve, not after it
    check_pixel(*args.pixel, opts.get("width") or scene.camera.width,
                opts.get("height") or scene.camera.height)
    opts.setdefault("quiet", True)
    return explain_result(scanray.render(scene, **opts), *args.pixel)


def run(args: argparse.Namespace) -> int:
    from scanray.image.io import atomic_write_bytes
    from scanray.job import prepare
    from scanray.raytrace.explain import explain

    opts = options_from_args(args)
    if opts.get("renderer") == "radiosity":
        tree = _radiosity(args, opts)
    else:
        job = prepare(scene_from_args(args), **opts)
        x, y = args.pixel
        tree = explain(job, x, y, args.sample)
    if args.svg:
        atomic_write_bytes(args.svg, tree.to_svg().encode())
    text = json.dumps(tree.to_dict(), indent=1, allow_nan=False) if args.json else tree.to_text()
    try:
        print(text)
    except BrokenPipeError:  # `scanray explain ... | head`: the reader has seen enough
        sys.stdout = open(os.devnull, "w")  # Python flushes stdout again at exit
        return 0
    if args.svg and not args.json:
        print(f"wrote {args.svg}", file=sys.stderr)
    return 0
