"""``scanray``: the command line, a thin face over the Python API.

Errors in input (scene files, meshes, options) print one line and exit with code 2;
Ctrl-C exits with 130.
"""

from __future__ import annotations

import argparse
import gc
import importlib
import os
import sys
import warnings

from scanray import __version__
from scanray.errors import SceneError, SceneWarning

COMMANDS = ("render", "compare", "explain", "info", "bench", "view", "convert")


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


def _one_line(show):
    """A ``warnings.showwarning`` that prints the input warnings (a scene with nothing in
    it, a mesh file's skipped parts) as one line each, and leaves the others to ``show``."""
    from scanray.scene.meshfiles.base import MeshWarning

    def showwarning(message, category, filename, lineno, file=None, line=None):
        if issubclass(category, (SceneWarning, MeshWarning)):
            print(f"scanray: warning: {message}", file=sys.stderr)
        else:
            show(message, category, filename, lineno, file, line)

    return showwarning


#: True while :func:`entry` holds the cyclic garbage collector back (see there)
_collector_held = False


def entry() -> int:
    """The ``scanray`` command (console script and ``python -m scanray``): :func:`main`
    with the cyclic garbage collector held back during the command's start-up.

    A render's start-up makes ~90,000 objects the collector tracks that live until the
    process ends (modules, functions, classes, Numba's types); each collection while they
    are made walks them and frees nothing, and the last one, at exit, walks them all
    again: ~0.15 s of CPU of a warm render on the 2-core machine (before: 0.9 s). So the
    collector stays off until the command calls :func:`started` (the ``render`` command:
    once its modules are imported), which freezes what exists by then (``gc.freeze``:
    kept for good, never walked again) and turns the collector back on for the rest, a
    long animation or server included.
    Commands that do not call it get it before they run."""
    global _collector_held
    _collector_held = gc.isenabled()
    gc.disable()
    try:
        _import_numpy_single_blas()
        return main()
    finally:
        started()
        # The interpreter's last collection, at exit, would walk all the command made since
        # (the kernels it loaded, its arrays) to free memory the process hands back anyway:
        # ~20 ms after a render. The outputs are written and closed by now, and what needs
        # a finaliser at exit (weakref.finalize, atexit) still gets it.
        gc.freeze()


def _import_numpy_single_blas() -> None:
    """Import NumPy with its OpenBLAS on one thread, unless OPENBLAS_NUM_THREADS is set.

    OpenBLAS starts a thread per core as NumPy loads (~45 ms of CPU on this 2-core
    machine, more with more cores) for matrix products scanray does not make: its largest
    are (n, 3) @ (3, 3) vertex transforms, memory-bound and no faster on more threads
    (3M vertices: 59 ms on 1 thread, 62 ms on 2); the render's threads are Numba's. The
    variable is removed again at once, so child processes (``scanray bench``, Dask
    workers) see the environment as it was."""
    if "OPENBLAS_NUM_THREADS" in os.environ or "numpy" in sys.modules:
        return
    os.environ["OPENBLAS_NUM_THREADS"] = "1"
    try:
        import numpy  # noqa: F401
    finally:
        del os.environ["OPENBLAS_NUM_THREADS"]


def started() -> None:
    """End of a command's start-up (see :func:`entry`); does nothing when the collector is
    not held back (``main`` called from Python, started again)."""
    global _collector_held
    if _collector_held:
        _collector_held = False
        gc.freeze()
        gc.enable()


def main(argv: list[str] | None = None) -> int:
    parser = build_parser()
    args = parser.parse_args(argv)
    if not getattr(args, "command", None):
        parser.print_help(sys.stderr)
        return 2
    if not getattr(args, "starts_later", False):
        started()
    try:
        with warnings.catch_warnings():  # restores showwarning when the command is done
            warnings.showwarning = _one_line(warnings.showwarning)
            return int(args.run(args) or 0)
    except SceneError as e:
        print(f"scanray: error: {e}", file=sys.stderr)
        return 2
    except KeyboardInterrupt:
        print("scanray: interrupted", file=sys.stderr)
        return 130


if __name__ == "__main__":
    sys.exit(entry())
