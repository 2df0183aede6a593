"""``scanray``: the command line, a thin face over the Python API.

Errors in input (scene files, meshes, options) print one line and exit with code 2;
Ctrl-C exits with 130.
"""

from __future__ import annotations

import argparse
import atexit
import gc
import importlib
import importlib.util
import os
import sys
import types
import warnings

from scanray import __version__
from scanray.errors import SceneError, SceneWarning

COMMANDS = ("render", "compare", "explain", "info", "bench", "view", "convert")


class _Parser(argparse.ArgumentParser):
    def error(self, message: str):  # argparse's own usage errors: exit code 2, one line
        self.print_usage(sys.stderr)
        self.exit(2, f"scanray: error: {message}\n")


def build_parser(command: str | None = None) -> argparse.ArgumentParser:
    """The command line's parser, with every command's sub-parser, or with only
    ``command``'s when it is one of :data:`COMMANDS` (what :func:`main` parses: the other
    commands' modules and arguments, ~10 ms, are not needed to run one command)."""
    p = _Parser(prog="scanray", description="Whitted ray tracer and z-buffer rasteriser.")
    p.add_argument("--version", action="version", version=f"scanray {__version__}")
    sub = p.add_subparsers(dest="command", metavar="COMMAND", parser_class=_Parser)
    if command in COMMANDS and _add_command(sub, command):
        return p
    for name in COMMANDS:
        _add_command(sub, name)
    return p


def _add_command(sub, name: str) -> bool:
    """Add command ``name``'s sub-parser; False when its module is not there."""
    try:
        mod = importlib.import_module(f"scanray.commands.{name}")
    except ModuleNotFoundError as e:
        if e.name != f"scanray.commands.{name}":
            raise
        return False
    mod.add_parser(sub)
    return True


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
#: True once :func:`entry` runs: this process is the scanray program, not a Python caller's
_as_program = False
#: set by a command whose outputs are all written and closed when it returns (see console)
_exit_when_done = False


def console() -> int:
    """The ``scanray`` program (the console script and ``python -m scanray``): :func:`entry`,
    then the end of the process.

    A command that has written and closed all its outputs says so (:func:`done_with_outputs`;
    ``render`` of a still image does), and its process then ends with the command's exit
    code without the interpreter's teardown (:func:`_exit_now`): freeing every module,
    Numba's types and LLVM's JIT one object at a time, ~20-30 ms of a warm render, for
    memory the process hands back anyway."""
    global _exit_when_done
    _exit_when_done = False
    code = entry()
    if _exit_when_done:
        _exit_now(code)
    return code


def done_with_outputs() -> None:
    """Called by a command: everything it writes is written and closed (see :func:`console`)."""
    global _exit_when_done
    _exit_when_done = True


def _exit_now(code: int) -> None:
    """End the process with ``code`` as the interpreter's exit would, less its teardown:
    the ``atexit`` handlers run, then stdout and stderr are flushed. Returns instead (the
    interpreter then exits as usual) while another non-daemon thread runs, which the
    interpreter would wait for, when a flush fails, which it would report, and under a
    profiler, tracer or debugger (``python -m cProfile -m scanray ...`` writes its
    statistics after the program returns)."""
    import threading

    if sys.getprofile() is not None or sys.gettrace() is not None:
        return
    main_thread = threading.main_thread()
    if any(t is not main_thread and not t.daemon and t.is_alive()
           for t in threading.enumerate()):
        return
    atexit._run_exitfuncs()  # they run once: the interpreter's exit would find none left
    try:
        for f in (sys.stdout, sys.stderr):
            if f is not None:
                f.flush()
    except Exception:
        return
    os._exit(code)


def threads_start_unforked() -> None:
    """Say that this process forks no child while Numba starts its threads (the first
    parallel kernel's call), so Numba starts them under its lock for processes that do not
    fork (a no-op), not a ``multiprocessing`` RLock shared with forked children.

    Where processes start by fork (Linux before Python 3.14), Numba guards the start of its
    threading layer with such a lock, against a child forked by another thread meanwhile
    starting its own threads from a half-made state; making it imports ``multiprocessing``
    and ``subprocess`` and creates a semaphore, ~10 ms of a warm render. A ``render``
    without a cluster starts the threads on its main thread and forks nothing meanwhile.
    Does nothing outside the scanray program (:func:`entry`: a Python caller's other
    threads may fork), or once the lock is made or the threads have started."""
    if not _as_program:
        return
    from numba.np.ufunc import parallel

    if parallel._backend_init_process_lock is None and not parallel._is_initialized:
        parallel._backend_init_process_lock = parallel._nop()


class _OnFirstUse(types.ModuleType):
    """Stands in for a module (``numba.core.config``'s ``yaml``, ...) until one of its
    attributes is read, which imports the module and reads it there."""

    def __getattr__(self, name):
        return getattr(importlib.import_module(self.__name__), name)


#: modules ``import numba`` imports that only rare cases use: PyYAML for a
#: ``.numba_config.yaml`` in the working folder, importlib.metadata for the scan of
#: installed packages' extensions (before a first compile, see _jit)
NUMBA_DEFERS = ("yaml", "importlib.metadata")


def import_numba() -> None:
    """Import Numba with the modules of :data:`NUMBA_DEFERS` imported when Numba first uses
    them (~10 ms of a warm render's start-up): while Numba imports, each is a stand-in
    (:class:`_OnFirstUse`), which only Numba keeps; later imports get the module itself."""
    if "numba" in sys.modules:
        return
    stand_ins = {}
    for name in NUMBA_DEFERS:
        if name not in sys.modules and importlib.util.find_spec(name) is not None:
            stand_ins[name] = sys.modules[name] = _OnFirstUse(name)
    try:
        import numba  # noqa: F401
    finally:
        for name, m in stand_ins.items():
            if sys.modules.get(name) is m:
                del sys.modules[name]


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
    global _collector_held, _as_program
    _as_program = True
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
    argv = sys.argv[1:] if argv is None else argv
    # the command comes first (the parser's own options are -h and --version): only its
    # sub-parser is built, unless argv starts otherwise (then all, for help and errors)
    parser = build_parser(argv[0] if argv else None)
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
    sys.exit(console())
