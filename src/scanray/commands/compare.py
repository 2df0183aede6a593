"""``scanray compare [SCENE] -o compare.png``: both pipelines side by side, with agreement."""

from __future__ import annotations

import argparse
import json

from scanray.commands.render import add_common_scene_arguments, options_from_args, scene_from_args


def add_parser(sub) -> None:
    p = sub.add_parser("compare", help="ray traced | rasterised | difference, with figures")
    add_common_scene_arguments(p)
    p.add_argument("-o", "--output", default="compare.png", help="side-by-side PNG")
    p.add_argument("--json", action="store_true", help="print the agreement figures as JSON")
    p.set_defaults(run=run)


def run(args: argparse.Namespace) -> int:
    from scanray.inspect.compare import compare

    opts = options_from_args(args)
    opts.pop("renderer", None)
    figures = compare(scene_from_args(args), args.output, opts)
    if args.json:
        print(json.dumps(figures, indent=2))
    else:
        for k, v in figures.items():
            print(f"{k:>24}: {v:.4f}" if isinstance(v, float) else f"{k:>24}: {v}")
    return 0
