"""``scanray convert scene.pov -o scene.toml``: a POV-Ray scene as scanray's TOML format."""

from __future__ import annotations

import argparse
import sys
from pathlib import Path

from scanray.errors import SceneError


def add_parser(sub) -> None:
    from scanray.commands.render import add_pov_arguments

    p = sub.add_parser("convert", help="write a POV-Ray scene (.pov) as a TOML scene")
    p.add_argument("scene", help="the POV-Ray scene file (.pov)")
    p.add_argument("-o", "--output", help="the TOML file to write (default: SCENE with .toml)")
    p.add_argument("--width", type=int, help="image width (POV-Ray's image_width; default 320)")
    p.add_argument("--height", type=int, help="image height (image_height; default 240)")
    add_pov_arguments(p)
    p.set_defaults(run=run)


def run(args: argparse.Namespace) -> int:
    from scanray.image.io import atomic_write_bytes
    from scanray.scene.pov import load_pov
    from scanray.scene.pov.convert import scene_to_dict, to_toml

    src = Path(args.scene)
    if src.suffix.lower() != ".pov":
        raise SceneError("convert reads POV-Ray scenes (.pov)", str(src))
    out = Path(args.output) if args.output else src.with_suffix(".toml")
    if out.suffix.lower() != ".toml":
        raise SceneError("the output must be a .toml file", str(out))
    scene = load_pov(src, include_path=args.include_path, strict=args.strict,
                     width=args.width, height=args.height)
    text = to_toml(scene_to_dict(scene), header=f"Converted by scanray from {src.name} "
                   f"(docs/povray.md)")
    atomic_write_bytes(out, text.encode("utf-8"))
    print(f"{out}: {len(scene.objects)} objects, {len(scene.lights)} lights, "
          f"{len(scene.materials) - 1} materials", file=sys.stderr)
    return 0
