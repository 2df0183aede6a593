"""The one place Numba options live.

``cache=True`` so a second process loads compiled kernels from disk instead of compiling;
``error_model="numpy"`` so that ``1/0`` in the slab test gives inf instead of raising;
``fastmath`` stays off: the accelerators must reproduce brute force bit for bit, and
reassociation would let the same intersection give different t on different code paths.

Kernels are compiled WITHOUT Numba's reference-counting runtime (``_nrt=False``) unless
they ask for it with ``@jit(nrt=True)``: with it, every call that passes the scene tuple
increfs and decrefs each of its ~20 arrays (measured: 350 ns a call instead of 10 ns,
which was most of a ray's cost). The price: such kernels cannot allocate arrays, so
scratch memory (ray stacks, traversal stacks) is allocated in NumPy by the caller and
passed in. Only build kernels and one-off entry points use ``nrt=True``.

Even without NRT, a call that LLVM does not inline and that passes the scene tuple costs
~65 ns (the tuple's array structs are copied); the few functions called once per
primitive test or per ray with it (``intersect_prim``, the accelerator dispatch) are
inlined by Numba itself with ``@jit(inline="always")`` (measured: 13 ns a sphere test
through ``intersect_prim`` instead of 77 ns).

The on-disk cache lives in a folder named by a hash of the kernels' source files
(``~/.cache/scanray/numba-<hash>``, or under ``$SCANRAY_CACHE_DIR``): Numba only checks
the file of the function itself, so after an edit (or an upgrade) that changes a function
a cached kernel inlines, the kernel would otherwise load stale code. Which files count is
found, not listed (:func:`kernel_sources`): every module that defines a jitted function,
and every package module those import at module level, transitively (a kernel can read
only globals its module imported). A new jitted file anywhere is therefore in the hash by
default, while editing a front end (CLI, loaders, writers) does not recompile. Counting a
file too many only costs a recompile, never a stale kernel. Folders unused for a week are
removed. ``NUMBA_CACHE_DIR``, when set, is respected as it is.

Loading a kernel from that cache does not need Numba's typing and lowering registries:
Numba's ``FunctionCache.load_overload`` nevertheless refreshes the target context first,
which imports and installs every registry (``numba.cpython.*``, ``numba.np.*``, typed
containers, ...): ~0.16 s of CPU, a quarter of a warm ``scanray render``. Our dispatchers
load without it (:func:`_load_without_refresh`), after initialising only Numba's runtime
(NRT), which the loaded code links against. A cache miss still compiles as before: Numba's
compiler refreshes the context itself before typing anything.
"""

import hashlib
import os
import re
import shutil
import time
import types
from pathlib import Path

import numba
import numba.core.event
from numba import njit as _njit

from scanray import _inlining

#: a decorator or call that makes a Numba kernel
_JITTED = re.compile(rb"^\s*@(?:\w+\.)?(?:jit|njit|vectorize|guvectorize|stencil)\b", re.M)
#: module-level ``from scanray.x import y`` / ``import scanray.x`` (and ``from scanray import x``)
_IMPORT = re.compile(rb"^(?:from\s+scanray((?:\.\w+)*)\s+import\s+(?:\(([^)]*)\)|([\w ,]+))"
                     rb"|import\s+scanray((?:\.\w+)+))", re.M)
#: cache folders not used for this long are removed
STALE_SECONDS = 7 * 24 * 3600


def kernel_sources(root: Path | None = None) -> list[Path]:
    """The package's files a compiled kernel can depend on, sorted (see the module doc)."""
    root = root or Path(__file__).resolve().parent
    files = {p.relative_to(root).with_suffix("").as_posix(): p for p in root.rglob("*.py")}
    text = {k: p.read_bytes() for k, p in files.items()}

    def module(dotted: str) -> str | None:  # "scene.layout" -> its key in files
        k = dotted.strip(".").replace(".", "/")
        return k if k in files else (f"{k}/__init__" if f"{k}/__init__" in files else None)

    todo = [k for k, t in text.items() if _JITTED.search(t)]
    seen = set(todo)
    while todo:
        k = todo.pop()
        for pkg, wrapped, names, plain in _IMPORT.findall(text[k]):
            if plain:
                found = [module(plain.decode())]
            else:  # ``from scanray.pkg import name`` where a name may be a module
                pkg = pkg.decode()
                found = [module(pkg)] + [module(f"{pkg}.{n.split()[0]}")
                                         for n in (wrapped or names).decode().split(",")
                                         if n.split()]
            for dep in found:
                if dep is not None and dep not in seen:
                    seen.add(dep)
                    todo.append(dep)
    return sorted(files[k] for k in seen)


def _source_hash() -> str:
    """sha1 over the kernel sources (names and contents) and the Numba version."""
    root = Path(__file__).resolve().parent
    h = hashlib.sha1(numba.__version__.encode())
    for p in kernel_sources(root):
        h.update(p.relative_to(root).as_posix().encode())
        h.update(p.read_bytes())
    return h.hexdigest()[:16]


def _set_cache_dir() -> None:
    if os.environ.get("NUMBA_CACHE_DIR"):
        return
    base = Path(os.environ.get("SCANRAY_CACHE_DIR") or Path.home() / ".cache" / "scanray")
    folder = base / f"numba-{_source_hash()}"
    try:
        folder.mkdir(parents=True, exist_ok=True)
        os.utime(folder)  # mark as used
        now = time.time()
        for old in base.glob("numba-*"):
            if old != folder and now - old.stat().st_mtime > STALE_SECONDS:
                shutil.rmtree(old, ignore_errors=True)
    except OSError:
        return  # unwritable home: Numba's default (beside the sources) still works
    numba.config.CACHE_DIR = str(folder)


_set_cache_dir()

class _OnFirstCompile(numba.core.event.Listener):
    """Installs :func:`scanray._inlining.install` when Numba first compiles something: a
    process that only loads cached kernels never imports the inliner."""

    def on_start(self, event) -> None:
        _inlining.install()  # a no-op once installed

    def on_end(self, event) -> None:
        pass


numba.core.event.register("numba:compile", _OnFirstCompile())

OPTIONS = {"cache": True, "error_model": "numpy", "fastmath": False, "nogil": True}


def _load_without_refresh(dispatcher):
    """Make ``dispatcher`` load its cached code without refreshing the target context (see
    the module doc). Uses ``FunctionCache`` internals of Numba 0.59-0.68 (pyproject bounds
    the version); where they are missing, Numba's own loading is kept."""
    cache = getattr(dispatcher, "_cache", None)
    load = getattr(cache, "_load_overload", None)
    guard = getattr(cache, "_guard_against_spurious_io_errors", None)
    if load is None or guard is None:
        return dispatcher

    def load_overload(sig, target_context):
        from numba.core.runtime import rtsys

        rtsys.initialize(target_context)  # NRT symbols the loaded object code may call
        with guard():
            return load(sig, target_context)

    cache.load_overload = load_overload
    return dispatcher


def with_globals(fn, replace: dict, suffix: str):
    """A new cached dispatcher compiling ``fn``'s Python function with some of the globals
    it reads replaced (the same source against other callees), with ``fn``'s options.

    The copy is named ``<name>__<suffix>``: Numba names a function's cache files by its
    qualified name, so the copy keeps entries of its own (same file, bytecode and argument
    types as ``fn``, other code) and shows under its own name in profiles.
    """
    py = fn.py_func
    g = dict(py.__globals__)
    g.update(replace)
    new = types.FunctionType(py.__code__, g, f"{py.__name__}__{suffix}", py.__defaults__,
                             py.__closure__)
    new.__qualname__ = f"{py.__qualname__}__{suffix}"
    new.__module__, new.__doc__ = py.__module__, py.__doc__
    opts = {k: v for k, v in fn.targetoptions.items() if k != "nopython"}
    return _load_without_refresh(_njit(cache=True, **opts)(new))


def jit(fn=None, *, nrt: bool = False, **extra):
    """``@jit`` / ``@jit(parallel=True)`` / ``@jit(nrt=True)``: numba.njit with the
    project's options; ``nrt=True`` for kernels that allocate arrays."""
    opts = dict(OPTIONS, _nrt=nrt, **extra)
    if fn is None:
        return lambda f: _load_without_refresh(_njit(**opts)(f))
    return _load_without_refresh(_njit(**opts)(fn))
