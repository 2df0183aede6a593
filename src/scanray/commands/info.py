"""``scanray info [SCENE]``: what the scene holds and what each accelerator costs over it."""

from __future__ import annotations

import argparse
import json

from scanray.commands.render import add_common_scene_arguments, options_from_args, scene_from_args


def add_parser(sub) -> None:
    p = sub.add_parser("info", help="objects, primitives, materials, lights, accelerators")
    add_common_scene_arguments(p)
    p.add_argument("--json", action="store_true", help="print the figures as JSON")
    p.set_defaults(run=run)


def run(args: argparse.Namespace) -> int:
    from scanray.accel import NAMES
    from scanray.inspect.info import format_info, scene_info
    from scanray.options import ACCEL_OPTIONS

    opts = options_from_args(args)
    build = {k: opts[k] for k in ACCEL_OPTIONS if opts.get(k) is not None}
    accels = (args.accel,) if args.accel else NAMES
    info = scene_info(scene_from_args(args), accels, build)
    print(json.dumps(info, indent=1) if args.json else format_info(info))
    return 0
