"""``scanray``: the command line, a thin face over the Python API.

Errors in input (scene files, meshes, options) print one line and exit with code 2;
Ctrl-C exits with 130.
"""

from __future__ import annotations

import argparse
import importlib
import sys

from scanray import __version__
from scanray.errors import SceneError

COMMANDS = ("render", "compare", "explain", "info", "bench", "view")


class _Parser(argparse.ArgumentParser):
    def error(self, message: str):  # argparse's own usage errors: exit code 2, one line
        self.print_usage(sys.stderr)
        self.exit(2, f"scanray: error: {message}\n")


def build_parser() -> argparse.ArgumentParser:
    p = _Parser(prog="scanray", description="Whitted ray tracer and z-buffer rasteriser.")
    p.add_argument("--version", action="version", version=f"scanray {__version__}")
    sub = p.add_subparsers(dest="command", metavar="COMMAND", parser_class=_Parser)
    for name in COMMANDS:
        try:
            mod = importlib.import_module(f"scanray.commands.{name}")
        except ModuleNotFoundError as e:
            if e.name != f"scanray.commands.{name}":
                raise
            continue
        mod.add_parser(sub)
    return p


def main(argv: list[str] | None = None) -> int:
    parser = build_parser()
    args = parser.parse_args(argv)
    if not getattr(args, "command", None):
        parser.print_help(sys.stderr)
        return 2
    try:
        return int(args.run(args) or 0)
    except SceneError as e:
        print(f"scanray: error: {e}", file=sys.stderr)
        return 2
    except KeyboardInterrupt:
        print("scanray: interrupted", file=sys.stderr)
        return 130


if __name__ == "__main__":
    sys.exit(main())
